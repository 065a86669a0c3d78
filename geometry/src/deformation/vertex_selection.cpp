#include "fires/geometry/deformation/vertex_selection.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace fires::geometry {

std::vector<int> vertices_in_sphere(const TriMesh& mesh, const Vec3& c, double r) {
  if (!(r >= 0) || !std::isfinite(r)) throw std::invalid_argument("the sphere radius must be a non-negative number");
  std::vector<int> out;
  for (const auto v : mesh.vertices())
    if ((mesh.point(v) - c).sqrnorm() <= r * r) out.push_back(v.idx());
  return out;
}

std::vector<int> vertices_in_box(const TriMesh& mesh, const Vec3& a, const Vec3& b) {
  Vec3 lo, hi;
  for (int k = 0; k < 3; ++k) {
    lo[k] = std::min(a[k], b[k]);
    hi[k] = std::max(a[k], b[k]);
  }
  std::vector<int> out;
  for (const auto v : mesh.vertices()) {
    const Vec3& p = mesh.point(v);
    if (p[0] >= lo[0] && p[0] <= hi[0] && p[1] >= lo[1] && p[1] <= hi[1] && p[2] >= lo[2] && p[2] <= hi[2])
      out.push_back(v.idx());
  }
  return out;
}

std::vector<int> vertices_in_slab(const TriMesh& mesh, int axis, double lo, double hi) {
  if (axis < 0 || axis > 2) throw std::invalid_argument("the slab axis must be 0, 1 or 2");
  if (!(lo <= hi)) throw std::invalid_argument("the slab range must satisfy lo <= hi");
  double mn = std::numeric_limits<double>::infinity(), mx = -mn;
  for (const auto v : mesh.vertices()) {
    mn = std::min(mn, mesh.point(v)[axis]);
    mx = std::max(mx, mesh.point(v)[axis]);
  }
  std::vector<int> out;
  const double ext = mx - mn;
  for (const auto v : mesh.vertices()) {
    const double t = ext > 0 ? (mesh.point(v)[axis] - mn) / ext : 0.0;
    if (t >= lo && t <= hi) out.push_back(v.idx());
  }
  return out;
}

}  // namespace fires::geometry
