#include "interim_curvature.hpp"

#include <algorithm>
#include <cmath>

namespace fires::simplify_cli {

std::vector<double> interim_mean_curvature(const fires::geometry::TriMesh& m) {
  using fires::geometry::Vec3;
  const int n = static_cast<int>(m.n_vertices());
  std::vector<Vec3> lap(n, Vec3(0, 0, 0));
  std::vector<double> area(n, 0.0);
  for (auto f : m.faces()) {
    int id[3];
    Vec3 p[3];
    int k = 0;
    for (auto v : m.fv_range(f)) {
      id[k] = v.idx();
      p[k] = m.point(v);
      if (++k == 3) break;
    }
    const double a = 0.5 * ((p[1] - p[0]) % (p[2] - p[0])).norm();
    for (int i = 0; i < 3; ++i) {
      area[id[i]] += a / 3.0;
      const int j = (i + 1) % 3, o = (i + 2) % 3;
      const Vec3 u = p[i] - p[o], w = p[j] - p[o];
      const double s = (u % w).norm();
      const double cot = s > 1e-30 ? std::clamp(OpenMesh::dot(u, w) / s, -1e3, 1e3) : 0.0;
      lap[id[i]] += cot * (p[i] - p[j]);
      lap[id[j]] += cot * (p[j] - p[i]);
    }
  }
  std::vector<double> h(n, 0.0);
  for (int i = 0; i < n; ++i)
    if (area[i] > 0) h[i] = lap[i].norm() / (4.0 * area[i]);
  return h;
}

}  // namespace fires::simplify_cli
