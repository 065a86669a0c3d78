// fires/kalman_fuser/kalman_fuser.hpp — the Kalman fuser stage's parameters: the filters'
// (FuserParams, pen_fuser.hpp) plus which IMU time stamp to use. The stage itself is PenFuser
// (add_imu, add_vision over plain structs); the node converts PenPose / ImuSample to its inputs
// with times in seconds since its first message.
//
// Params is the only home of the stage's defaults: the node declares its parameters from it
// (visit), the experiments construct the filter from Params{}.filter with their settings applied.
#pragma once

#include <stdexcept>
#include <string>

#include "fires/kalman_fuser/pen_fuser.hpp"
#include "fires/kalman_fuser/vision_hold.hpp"

namespace fires::kalman_fuser {

struct Params {
  FuserParams filter;
  /// "device": the driver's device-clock estimate of the sample time; "host": its receive time.
  std::string imu_time = "device";
  /// The reorder window in front of the filter (vision_hold.hpp): longest wait for the IMU, s.
  double imu_wait = VisionHoldParams{}.max_wait_s;

  /// Calls v(name, field, doc) for every parameter, in the order the node declares them.
  template <class V>
  void visit(V&& v) {
    auto& f = filter;
    v("q_angle", f.orientation.q_angle, "pitch/roll filter: angle process noise density, rad²/s (Q_α)");
    v("q_rate", f.orientation.q_rate, "pitch/roll filter: rate random-walk density, (rad/s)²/s (Q_ω)");
    v("accel_noise", f.accel_noise, "accelerometer noise per sample, m/s² (R_a = (accel_noise/g)² + motion)");
    v("accel_dynamic_gain", f.accel_dynamic_gain, "tilt variance added per (m/s²)² of estimated motion acceleration");
    v("gyro_noise", f.gyro_noise, "gyroscope noise per sample, rad/s");
    v("accel_error_psd", f.accel_error_psd, "tip filter: acceleration error density, m²/s³");
    v("gyro_psd", f.gyro_psd, "tip filter: gyro angle random walk, rad²/s");
    v("gyro_bias_psd", f.gyro_bias_psd, "tip filter: gyro bias random walk, (rad/s)²/s");
    v("gyro_bias_sd", f.gyro_bias_sd, "initial gyro bias uncertainty, rad/s");
    v("vision_centroid_floor", f.vision_centroid_floor, "added to the LED centroid covariance (R_v), m²");
    v("vision_axis_floor", f.vision_axis_floor, "added to the LED axis covariance, rad²");
    v("vision_pitch_floor", f.vision_pitch_floor, "added to the vision pitch variance, rad²");
    v("vision_gate", f.vision_gate,
      "reject vision fixes whose normalised innovation (chi-square, 6 dof) exceeds this (0 = off)");
    v("vision_outlier", f.vision_outlier_m, "... and whose LED centroid is farther than this from the prediction, m");
    v("max_dead_reckoning", f.max_dead_reckoning_s, "longest dead-reckoned span after the last vision fix, s");
    v("imu_timeout", f.imu_timeout_s, "the IMU counts as present when its last sample is at most this old, s");
    v("imu_time", imu_time, "IMU sample time: device (the driver's device-clock estimate) | host (receive time)");
    v("imu_wait", imu_wait,
      "a vision pose waits at most this long for the IMU sample at or after its time (time-ordered fusion), s");
    v("imu_position", f.imu_position, "IMU position in the pen frame, m");
    v("world_up", f.up, "up in the world frame (gravity points the other way)");
    v("gravity", f.gravity, "gravity magnitude, m/s²");
  }
  /// Throws std::invalid_argument naming the first bad value.
  void validate() const {
    filter.validate();
    if (imu_time != "device" && imu_time != "host") throw std::invalid_argument("imu_time must be device or host");
    VisionHoldParams{imu_wait}.validate();
  }
};

}  // namespace fires::kalman_fuser
