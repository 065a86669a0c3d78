// fires/tracking/msg_eigen.hpp — conversions between the message value types (common.fbs) and
// Eigen, shared by the tracking nodes' wiring code and the experiments.
#pragma once

#include <cmath>
#include <cstdint>

#include <Eigen/Core>

#include "fires/msgs/messages.hpp"

namespace fires::tracking {

inline Eigen::Vector2d to_eigen(const msgs::Vec2& v) { return {v.x(), v.y()}; }
inline Eigen::Vector3d to_eigen(const msgs::Vec3& v) { return {v.x(), v.y(), v.z()}; }
inline Eigen::Matrix2d to_eigen(const msgs::Cov2& c) {
  Eigen::Matrix2d m;
  m << c.xx(), c.xy(), c.xy(), c.yy();
  return m;
}
inline Eigen::Matrix3d to_eigen(const msgs::Cov3& c) {
  Eigen::Matrix3d m;
  m << c.xx(), c.xy(), c.xz(), c.xy(), c.yy(), c.yz(), c.xz(), c.yz(), c.zz();
  return m;
}
inline msgs::Vec2 to_msg(const Eigen::Vector2d& v) { return {v.x(), v.y()}; }
inline msgs::Vec3 to_msg(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
inline msgs::Cov2 to_cov2(const Eigen::Matrix2d& m) { return {m(0, 0), 0.5 * (m(0, 1) + m(1, 0)), m(1, 1)}; }
inline msgs::Cov3 to_cov3(const Eigen::Matrix3d& m) {
  return {m(0, 0), 0.5 * (m(0, 1) + m(1, 0)), 0.5 * (m(0, 2) + m(2, 0)), m(1, 1), 0.5 * (m(1, 2) + m(2, 1)), m(2, 2)};
}
inline bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }

/// Exposure mid-point of a blob list (its own exposure fields when present, else source_ns).
inline std::int64_t exposure_mid_ns(const msgs::BlobList& b, std::int64_t source_ns) {
  const std::int64_t start = b.exposure_start_ns() != 0 ? b.exposure_start_ns() : source_ns;
  const double e = std::isfinite(b.exposure_s()) && b.exposure_s() > 0 ? b.exposure_s() : 0.0;
  return start + static_cast<std::int64_t>(std::llround(e * 0.5e9));
}

}  // namespace fires::tracking
