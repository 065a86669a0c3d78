#include "fires/render/pen_navigation.hpp"

#include <cmath>

#include "fires/render/camera.hpp"

namespace fires::render {

namespace {
std::optional<Eigen::Vector3d> orthogonal_to(const Eigen::Vector3d& v, const Eigen::Vector3d& f) {
  const Eigen::Vector3d p = v - v.dot(f) * f;
  const double n = p.norm();
  if (!(n > 1e-6 * std::max(1.0, v.norm()))) return std::nullopt;
  return Eigen::Vector3d(p / n);
}
}  // namespace

Eigen::Vector3d navigation_up(const Eigen::Vector3d& f, const Eigen::Vector3d& world_up,
                              const std::optional<Eigen::Vector3d>& previous, double limit) {
  const Eigen::Vector3d u = world_up.normalized();
  if (std::abs(u.dot(f)) <= limit)
    if (auto p = orthogonal_to(u, f)) return *p;
  if (previous)
    if (auto p = orthogonal_to(*previous, f)) return *p;
  int axis = 0;
  f.cwiseAbs().minCoeff(&axis);
  return *orthogonal_to(Eigen::Vector3d::Unit(axis), f);
}

Eigen::Matrix4d PenNavigator::update(const Eigen::Vector3d& tip, const Eigen::Vector3d& direction,
                                     std::int64_t stamp_ns) {
  const double n = direction.norm();
  if (!(n > 0) || !std::isfinite(n) || !tip.allFinite()) return view();
  const Eigen::Vector3d f = -direction / n;
  if (!has_state_ || options_.time_constant <= 0) {
    tip_ = tip;
    forward_ = f;
    up_ = navigation_up(forward_, options_.world_up, has_state_ ? std::optional(up_) : std::nullopt,
                        options_.parallel_limit);
  } else {
    const double dt = 1e-9 * static_cast<double>(stamp_ns - stamp_ns_);
    const double alpha = dt > 0 ? 1 - std::exp(-dt / options_.time_constant) : 0;
    tip_ += alpha * (tip - tip_);
    const Eigen::Vector3d mixed = forward_ + alpha * (f - forward_);
    // Exactly opposite directions cancel: take the new one.
    forward_ = mixed.norm() > 1e-9 ? Eigen::Vector3d(mixed.normalized()) : f;
    up_ = navigation_up(forward_, options_.world_up, up_, options_.parallel_limit);
  }
  stamp_ns_ = stamp_ns;
  has_state_ = true;
  eye_ = tip_ - options_.behind * forward_;
  return view();
}

Eigen::Matrix4d PenNavigator::view() const { return look_along(eye_, forward_, up_); }

}  // namespace fires::render
