// fires/msgs/eigen.hpp — conversions between the message value types (common.fbs) and Eigen, for
// the nodes' message ↔ struct wiring and the tools. Header only; the including target links Eigen.
//
//   Eigen::Vector3d p = msgs::to_eigen(point->position());
//   pts.emplace_back(msgs::to_msg(p), msgs::to_cov3(covariance), ...);
#pragma once

#include <vector>

#include <Eigen/Core>

#include "fires/msgs/messages.hpp"

namespace fires::msgs {

inline Eigen::Vector2d to_eigen(const Vec2& v) { return {v.x(), v.y()}; }
inline Eigen::Vector3d to_eigen(const Vec3& v) { return {v.x(), v.y(), v.z()}; }
inline Eigen::Matrix2d to_eigen(const Cov2& c) {
  Eigen::Matrix2d m;
  m << c.xx(), c.xy(), c.xy(), c.yy();
  return m;
}
inline Eigen::Matrix3d to_eigen(const Cov3& c) {
  Eigen::Matrix3d m;
  m << c.xx(), c.xy(), c.xz(), c.xy(), c.yy(), c.yz(), c.xz(), c.yz(), c.zz();
  return m;
}
inline Vec2 to_msg(const Eigen::Vector2d& v) { return {v.x(), v.y()}; }
inline Vec3 to_msg(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
/// A range of Eigen::Vector3d as message points.
template <class Range>
std::vector<Vec3> to_msgs(const Range& points) {
  std::vector<Vec3> v;
  for (const auto& p : points) v.push_back(to_msg(p));
  return v;
}
/// Symmetric part of m as a Cov2 / Cov3.
inline Cov2 to_cov2(const Eigen::Matrix2d& m) { return {m(0, 0), 0.5 * (m(0, 1) + m(1, 0)), m(1, 1)}; }
inline Cov3 to_cov3(const Eigen::Matrix3d& m) {
  return {m(0, 0), 0.5 * (m(0, 1) + m(1, 0)), 0.5 * (m(0, 2) + m(2, 0)), m(1, 1), 0.5 * (m(1, 2) + m(2, 1)), m(2, 2)};
}

}  // namespace fires::msgs
