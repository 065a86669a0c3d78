#include "fires/geometry/mesh_measures.hpp"

#include <algorithm>
#include <limits>

namespace fires::geometry {

double volume(const TriMesh& mesh) {
  double v = 0;
  for (const auto fh : mesh.faces()) {
    auto h = mesh.halfedge_handle(fh);
    const Vec3& x1 = mesh.point(mesh.from_vertex_handle(h));
    const Vec3& x2 = mesh.point(mesh.to_vertex_handle(h));
    const Vec3& x3 = mesh.point(mesh.to_vertex_handle(mesh.next_halfedge_handle(h)));
    // eq. 1.30: γ_k · N_k / 6 with γ_k = centroid, N_k = (x2 − x1) × (x3 − x1).
    v += OpenMesh::dot((x1 + x2 + x3) / 3.0, OpenMesh::cross(x2 - x1, x3 - x1));
  }
  return v / 6.0;
}

double surface_area(const TriMesh& mesh) {
  double a = 0;
  for (const auto fh : mesh.faces()) {
    auto h = mesh.halfedge_handle(fh);
    const Vec3& x1 = mesh.point(mesh.from_vertex_handle(h));
    const Vec3& x2 = mesh.point(mesh.to_vertex_handle(h));
    const Vec3& x3 = mesh.point(mesh.to_vertex_handle(mesh.next_halfedge_handle(h)));
    a += 0.5 * OpenMesh::cross(x2 - x1, x3 - x1).norm();
  }
  return a;
}

EdgeLengthStats edge_lengths(const TriMesh& mesh) {
  EdgeLengthStats s;
  if (mesh.n_edges() == 0) return s;
  s.min = std::numeric_limits<double>::infinity();
  double sum = 0;
  std::size_t n = 0;
  for (const auto eh : mesh.edges()) {
    if (mesh.has_edge_status() && mesh.status(eh).deleted()) continue;
    const double l = mesh.calc_edge_length(eh);
    sum += l;
    ++n;
    s.min = std::min(s.min, l);
    s.max = std::max(s.max, l);
  }
  s.mean = n ? sum / static_cast<double>(n) : 0;
  if (!n) s.min = 0;
  return s;
}

double bounding_box_diagonal(const TriMesh& mesh) {
  if (mesh.n_vertices() == 0) return 0;
  Vec3 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
  for (const auto vh : mesh.vertices()) {
    lo.minimize(mesh.point(vh));
    hi.maximize(mesh.point(vh));
  }
  return (hi - lo).norm();
}

}  // namespace fires::geometry
