// Curves for the ISS tests: circles, segments, corner paths, seeded noise; network checks.
#pragma once

#include <doctest/doctest.h>

#include <cmath>
#include <random>

#include "fires/geometry/iss/curve_geometry.hpp"
#include "fires/geometry/polyline_mesh.hpp"

namespace iss_test {

using Eigen::Vector3d;
using fires::geometry::PolylineMesh;
using fires::geometry::iss::Points;

/// Circle of radius r about c in the plane spanned by unit vectors a, b; n points, not closed
/// (the last point is one step before the first); starts at angle `start`.
inline Points circle(const Vector3d& c, double r, const Vector3d& a, const Vector3d& b, int n = 400,
                     double start = 0.0) {
  Points p;
  for (int i = 0; i < n; ++i) {
    const double t = start + 2 * M_PI * i / n;
    p.push_back(c + r * (std::cos(t) * a + std::sin(t) * b));
  }
  return p;
}

/// Closed circle: the first point repeated at the end.
inline Points closed_circle(const Vector3d& c, double r, const Vector3d& a, const Vector3d& b, int n = 400,
                            double start = 0.0) {
  Points p = circle(c, r, a, b, n, start);
  p.push_back(p.front());
  return p;
}

/// Straight segment sampled every `step`.
inline Points segment(const Vector3d& a, const Vector3d& b, double step = 0.001) {
  const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / step)));
  Points p;
  for (int i = 0; i <= n; ++i) p.push_back(a + (b - a) * (static_cast<double>(i) / n));
  return p;
}

/// Path through corners (straight between them).
inline Points path(const std::vector<Vector3d>& corners, double step = 0.001) {
  Points p;
  for (std::size_t i = 0; i + 1 < corners.size(); ++i) {
    auto s = segment(corners[i], corners[i + 1], step);
    p.insert(p.end(), s.begin() + (i == 0 ? 0 : 1), s.end());
  }
  return p;
}

/// Adds isotropic Gaussian noise of `rms` (RMS of the 3D offset) to every point.
inline Points noisy(Points p, double rms, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> N(0.0, rms / std::sqrt(3.0));
  for (auto& q : p) q += Vector3d(N(rng), N(rng), N(rng));
  return p;
}

/// validate() after an operation, with the message on failure.
inline void require_valid(const PolylineMesh& m) {
  const auto v = m.validate();
  REQUIRE_MESSAGE(v.ok, v.message);
}

struct Counts {
  std::size_t v, e, f;
};
inline Counts counts(const PolylineMesh& m) { return {m.n_vertices(), m.n_edges(), m.n_faces()}; }

}  // namespace iss_test
