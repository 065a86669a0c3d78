#include "fires/geometry/vertex_area.hpp"

#include <cmath>

#include "fires/geometry/coordinates.hpp"

namespace fires::geometry {

Eigen::VectorXd face_areas(const TriMesh& mesh) {
  require_compact(mesh, "face_areas");
  Eigen::VectorXd a(mesh.n_faces());
  for (const auto fh : mesh.faces()) {
    auto h = mesh.halfedge_handle(fh);
    const Vec3& p0 = mesh.point(mesh.from_vertex_handle(h));
    const Vec3& p1 = mesh.point(mesh.to_vertex_handle(h));
    const Vec3& p2 = mesh.point(mesh.to_vertex_handle(mesh.next_halfedge_handle(h)));
    a[fh.idx()] = 0.5 * OpenMesh::cross(p1 - p0, p2 - p0).norm();
  }
  return a;
}

Eigen::VectorXd vertex_areas(const TriMesh& mesh, VertexAreaKind kind) {
  require_compact(mesh, "vertex_areas");
  Eigen::VectorXd area = Eigen::VectorXd::Zero(mesh.n_vertices());
  double total = 0;
  for (const auto fh : mesh.faces()) {
    int idx[3];
    Vec3 p[3];
    int k = 0;
    for (const auto vh : mesh.fv_range(fh)) {
      idx[k] = vh.idx();
      p[k] = mesh.point(vh);
      ++k;
    }
    const double twice = OpenMesh::cross(p[1] - p[0], p[2] - p[0]).norm();
    const double a = 0.5 * twice;
    total += a;
    if (!(a > 0) || !std::isfinite(a)) continue;
    if (kind == VertexAreaKind::Barycentric) {
      for (int c = 0; c < 3; ++c) area[idx[c]] += a / 3.0;
      continue;
    }
    // Mixed Voronoi (Meyer et al. 2003, Fig. 4).
    double dots[3];
    int obtuse = -1;
    for (int c = 0; c < 3; ++c) {
      dots[c] = OpenMesh::dot(p[(c + 1) % 3] - p[c], p[(c + 2) % 3] - p[c]);
      if (dots[c] < 0) obtuse = c;
    }
    if (obtuse >= 0) {
      for (int c = 0; c < 3; ++c) area[idx[c]] += (c == obtuse ? 0.5 : 0.25) * a;
      continue;
    }
    // Non-obtuse: A_voronoi(i) = 1/8 (|ij|² cot k + |ik|² cot j), cot at corner c = dot_c/(2A).
    for (int c = 0; c < 3; ++c) {
      const int j = (c + 1) % 3, l = (c + 2) % 3;
      const double cot_j = dots[j] / twice, cot_l = dots[l] / twice;
      area[idx[c]] += 0.125 * ((p[j] - p[c]).sqrnorm() * cot_l + (p[l] - p[c]).sqrnorm() * cot_j);
    }
  }
  const double floor_area = mesh.n_faces() && total > 0 ? 1e-12 * total / static_cast<double>(mesh.n_faces()) : 1e-300;
  for (Eigen::Index i = 0; i < area.size(); ++i)
    if (!(area[i] > floor_area)) area[i] = floor_area;
  return area;
}

}  // namespace fires::geometry
