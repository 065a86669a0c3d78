// sheet_network.hpp — the benchmark networks of tools/bench/reconstruction: an open quad sheet of
// nu × nv faces on a wavy surface, its curves sampled with `samples` points each (what the curve
// smoother hands the ISS editor), the middle row and column of curves sharp.
#pragma once

#include <cmath>
#include <vector>

#include "fires/geometry/reconstruction/control_mesh.hpp"
#include "fires/geometry/reconstruction/example_networks.hpp"

namespace fires::bench {

// The sheet network: (nu + 1) × (nv + 1) vertices on z = h(x, y).
inline geometry::PolylineMesh sheet_network(int nu, int nv, int samples) {
  geometry::ControlMesh cage;
  auto height = [](double x, double y) { return 0.15 * std::sin(2.1 * x) * std::cos(1.7 * y) + 0.05 * x * y; };
  const double size = 1.0;
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i <= nu; ++i) {
      const double x = size * i / nu, y = size * j / nv;
      cage.points.emplace_back(x, y, height(x, y));
    }
  auto id = [&](int i, int j) { return j * (nu + 1) + i; };
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) cage.add_face({id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
  std::vector<geometry::EdgePolyline> polylines;
  for (const auto& [a, b] : geometry::control_mesh_edges(cage)) {
    geometry::EdgePolyline p;
    p.a = a;
    p.b = b;
    const geometry::Vec3 pa = cage.points[a], pb = cage.points[b];
    for (int k = 0; k < samples; ++k) {
      const double t = double(k) / (samples - 1);
      const double x = (1 - t) * pa[0] + t * pb[0], y = (1 - t) * pa[1] + t * pb[1];
      p.points.emplace_back(x, y, height(x, y));
    }
    const bool sharp = (a / (nu + 1) == nv / 2 && b / (nu + 1) == nv / 2) ||  // the middle row of curves
                       (a % (nu + 1) == nu / 2 && b % (nu + 1) == nu / 2);    // and the middle column
    p.sharpness = sharp ? 1.0f : 0.0f;
    polylines.push_back(std::move(p));
  }
  return geometry::network_from_cage(cage, polylines);
}

/// The sheet's shape for a face count: 10 → 5 × 2, 50 → 10 × 5, 200 → 20 × 10, 1,000 → 40 × 25,
/// else n × 1.
inline std::pair<int, int> sheet_shape(int faces) {
  for (const auto& s : {std::pair{5, 2}, std::pair{10, 5}, std::pair{20, 10}, std::pair{40, 25}})
    if (s.first * s.second == faces) return s;
  return {faces, 1};
}

}  // namespace fires::bench
