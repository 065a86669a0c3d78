// fires/render/pen_navigation.hpp — navigation by the pen (thesis §3.2): the virtual camera
// takes "the position and direction of the smart-pen as respectively the origin and the
// virtual camera direction".
//
// Rule (docs/rendering.md):
//  - forward f = −d, d = PenPose.direction (unit, from the tip toward the LEDs): the camera looks
//    where the tip points; eye = tip − behind · f (behind = 0 puts the eye at the tip, the
//    thesis's "origin"; a positive value backs it up along the pen so the tip stays in view);
//  - up-vector rule: u = the world up axis U made orthogonal to f, u = normalize(U − (U·f) f),
//    while |U·f| ≤ parallel_limit (0.95, about 18° from U); beyond that (the pen points nearly
//    straight up or down) the previous frame's up, made orthogonal to f the same way, so the
//    image does not spin; with no previous frame, the world axis least aligned with f;
//  - smoothing: first-order low-pass of the eye position and of f in time, gain
//    α = 1 − exp(−Δt / time_constant) per pose (Δt from the poses' CLOCK_MONOTONIC stamps;
//    time_constant 0 disables it); the first pose after reset() is taken as it is.
// The view matrix is look_along(eye, f, u) (camera.hpp): screen-right r = f × u, screen-up u,
// eye space looking along −z = f.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>

namespace fires::render {

struct PenNavigationOptions {
  Eigen::Vector3d world_up{0, -1, 0};  ///< U; the tracking world is the OpenCV camera frame (y down)
  double time_constant = 0.15;         ///< s
  double behind = 0;                   ///< m the eye sits behind the tip along the pen
  double parallel_limit = 0.95;        ///< |U·f| above which U is not used
};

/// The up-vector rule alone: `forward` unit; `previous` the last up (may be empty).
Eigen::Vector3d navigation_up(const Eigen::Vector3d& forward, const Eigen::Vector3d& world_up,
                              const std::optional<Eigen::Vector3d>& previous, double parallel_limit = 0.95);

class PenNavigator {
 public:
  explicit PenNavigator(const PenNavigationOptions& options = {}) : options_(options) {}

  /// Forgets the smoothing state (the next pose is taken as it is).
  void reset() { has_state_ = false; }
  /// Feeds one pose: tip position (m), pen direction tip → LEDs (any non-zero length), time
  /// stamp (ns). Returns the view matrix. A zero or non-finite direction keeps the last view.
  Eigen::Matrix4d update(const Eigen::Vector3d& tip, const Eigen::Vector3d& direction, std::int64_t stamp_ns);

  bool has_view() const { return has_state_; }
  Eigen::Matrix4d view() const;
  const Eigen::Vector3d& eye() const { return eye_; }
  const Eigen::Vector3d& forward() const { return forward_; }
  const Eigen::Vector3d& up() const { return up_; }
  const PenNavigationOptions& options() const { return options_; }

 private:
  PenNavigationOptions options_;
  bool has_state_ = false;
  std::int64_t stamp_ns_ = 0;
  Eigen::Vector3d tip_ = Eigen::Vector3d::Zero();  // smoothed tip
  Eigen::Vector3d eye_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d forward_ = -Eigen::Vector3d::UnitZ();
  Eigen::Vector3d up_ = Eigen::Vector3d::UnitY();
};

}  // namespace fires::render
