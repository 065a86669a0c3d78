// fires/pen_driver/tilt.hpp — pen pitch and roll from the gravity direction: the inertial
// measurement α_a of the sensor-fusion model (thesis §4.1.4, eq. 4.19), and the same angles from
// a pen orientation, for the vision measurement α_v.
//
// With u = the unit "up" direction in the pen frame (pen frame: +x along the axis from the tip
// toward the LEDs):
//   pitch θ = asin(u_x)        elevation of the pen axis above the horizontal plane, [−π/2, π/2]
//   roll  γ = atan2(u_y, u_z)  rotation about the axis; 0 when the pen's +z axis lies in the
//                              vertical plane through the axis on the up side, (−π, π]
// At rest an accelerometer measures the specific force f = −g, which points up, so u = f/|f|.
// While the pen accelerates, f also contains the motion; the fuser weighs α_a accordingly.
// Roll is undefined for a vertical pen (u_y = u_z = 0); it is then reported as 0.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace fires::pen_driver {

struct PitchRoll {
  double pitch = 0;
  double roll = 0;
};

/// From a specific force in the pen frame (any unit). NaNs when |f| is zero or not finite.
inline PitchRoll pitch_roll_from_accel(const Eigen::Vector3d& f) {
  const double n = f.norm();
  if (!(n > 0) || !std::isfinite(n))
    return {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
  const Eigen::Vector3d u = f / n;
  return {std::asin(std::clamp(u.x(), -1.0, 1.0)), std::atan2(u.y(), u.z())};
}

/// From a pen orientation (pen frame → world) and the world's up direction (any length > 0).
inline PitchRoll pitch_roll_from_orientation(const Eigen::Quaterniond& pen_to_world, const Eigen::Vector3d& world_up) {
  return pitch_roll_from_accel(pen_to_world.conjugate() * world_up);
}

}  // namespace fires::pen_driver
