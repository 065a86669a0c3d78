#include "fires/geometry/deformation/deformation_measures.hpp"

#include <cmath>
#include <stdexcept>

#include "deformation_internal.hpp"
#include "fires/geometry/laplacian.hpp"

namespace fires::geometry {
namespace {

Eigen::Vector3d row3(const Coordinates& Y, int i) { return Y.row(i).transpose(); }

Eigen::Vector3d face_normal(const TriMesh& mesh, TriMesh::FaceHandle f, const Coordinates& Y) {
  int v[3], k = 0;
  for (const auto fv : mesh.fv_range(f)) v[k++] = fv.idx();
  return (row3(Y, v[1]) - row3(Y, v[0])).cross(row3(Y, v[2]) - row3(Y, v[0]));
}

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / M_PI;
}

// signed dihedral (bending) angle at an interior edge, radians
double dihedral(const TriMesh& mesh, TriMesh::EdgeHandle e, const Coordinates& Y) {
  const auto h = mesh.halfedge_handle(e, 0);
  const Eigen::Vector3d n1 = face_normal(mesh, mesh.face_handle(h), Y);
  const Eigen::Vector3d n2 = face_normal(mesh, mesh.face_handle(mesh.opposite_halfedge_handle(h)), Y);
  const Eigen::Vector3d ed = row3(Y, mesh.to_vertex_handle(h).idx()) - row3(Y, mesh.from_vertex_handle(h).idx());
  const double len = ed.norm();
  if (!(len > 0)) return 0;
  return std::atan2(n1.cross(n2).dot(ed / len), n1.dot(n2));
}

void check(const TriMesh& mesh, const Coordinates& X, const Coordinates& Y, const char* who) {
  require_compact(mesh, who);
  if (X.rows() != static_cast<Eigen::Index>(mesh.n_vertices()) || Y.rows() != X.rows())
    throw std::invalid_argument(std::string(who) + ": positions must have one row per vertex");
}

}  // namespace

DeformationDistortion deformation_distortion(const TriMesh& mesh, const Coordinates& X, const Coordinates& Y) {
  check(mesh, X, Y, "deformation_distortion");
  if (mesh.n_edges() == 0) throw std::invalid_argument("deformation_distortion: the mesh has no edges");
  DeformationDistortion d;
  double sq = 0;
  std::size_t ne = 0;
  for (const auto e : mesh.edges()) {
    const auto h = mesh.halfedge_handle(e, 0);
    const int a = mesh.from_vertex_handle(h).idx(), b = mesh.to_vertex_handle(h).idx();
    const double l0 = (row3(X, a) - row3(X, b)).norm(), l1 = (row3(Y, a) - row3(Y, b)).norm();
    if (!(l0 > 0)) continue;
    const double rel = (l1 - l0) / l0;
    sq += rel * rel;
    d.edge_length_change_max_pct = std::max(d.edge_length_change_max_pct, 100 * std::abs(rel));
    ++ne;
  }
  d.edge_length_change_rms_pct = ne ? 100 * std::sqrt(sq / static_cast<double>(ne)) : 0.0;
  double nsum = 0, a0 = 0, a1 = 0;
  std::size_t nf = 0;
  for (const auto f : mesh.faces()) {
    const Eigen::Vector3d n0 = face_normal(mesh, f, X), n1 = face_normal(mesh, f, Y);
    a0 += 0.5 * n0.norm();
    a1 += 0.5 * n1.norm();
    if (!(n0.norm() > 0) || !(n1.norm() > 0)) continue;
    nsum += angle_deg(n0, n1);
    ++nf;
  }
  d.normal_change_deg_mean = nf ? nsum / static_cast<double>(nf) : 0.0;
  d.area_change_pct = a0 > 0 ? 100 * (a1 - a0) / a0 : 0.0;
  double dsum = 0;
  std::size_t nd = 0;
  for (const auto e : mesh.edges()) {
    if (mesh.is_boundary(e)) continue;
    double diff = dihedral(mesh, e, Y) - dihedral(mesh, e, X);
    diff = std::remainder(diff, 2 * M_PI);
    dsum += std::abs(diff) * 180.0 / M_PI;
    ++nd;
  }
  d.dihedral_change_deg_mean = nd ? dsum / static_cast<double>(nd) : 0.0;
  return d;
}

double arap_energy(const TriMesh& mesh, const Coordinates& X, const Coordinates& Y) {
  check(mesh, X, Y, "arap_energy");
  const Laplacian L = laplacian(mesh);  // w̄_ij = cot α + cot β
  double energy = 0;
  for (const auto vh : mesh.vertices()) {
    const int i = vh.idx();
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    std::vector<std::pair<int, double>> ring;
    for (const auto w : mesh.vv_range(vh)) {
      const double wij = std::max(0.0, 0.5 * L.Lbar.coeff(i, w.idx()));  // clamped like CGAL's ARAP
      ring.emplace_back(w.idx(), wij);
      cov += wij * (row3(Y, w.idx()) - row3(Y, i)) * (row3(X, w.idx()) - row3(X, i)).transpose();
    }
    const Eigen::Matrix3d R = deformation_detail::best_rotation(cov);
    for (const auto& [j, wij] : ring)
      energy += wij * ((row3(Y, j) - row3(Y, i)) - R * (row3(X, j) - row3(X, i))).squaredNorm();
  }
  return energy;
}

double max_handle_error(const Coordinates& X, const Coordinates& Y, const std::vector<int>& handle,
                        const Eigen::Affine3d& T) {
  double worst = 0;
  for (const int h : handle) {
    if (h < 0 || h >= X.rows() || h >= Y.rows())
      throw std::invalid_argument("max_handle_error: handle id out of range");
    worst = std::max(worst, (Y.row(h).transpose() - T * X.row(h).transpose()).norm());
  }
  return worst;
}

}  // namespace fires::geometry
