// fires/pen_sim/messages.hpp — the pen simulator's ground truth as a message: the true pen state
// of one IMU packet (docs/architecture.md §2: for evaluation).
#pragma once

#include "fires/msgs/messages.hpp"
#include "fires/pen_sim/simulator.hpp"

namespace fires::pen_sim {

/// GroundTruth of IMU sample r: camera_id "imu", time_ns = the sample instant, frame_index = the
/// sample number; tip, orientation, velocities, LEDs and the draw button of its pen state.
msgs::GroundTruthT ground_truth(const ImuRecord& r);

}  // namespace fires::pen_sim
