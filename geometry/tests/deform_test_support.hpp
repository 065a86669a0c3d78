// Meshes and measures shared by the deformation tests.
#pragma once

#include <Eigen/Eigenvalues>
#include <cmath>
#include <map>
#include <vector>

#include "fires/geometry/coordinates.hpp"
#include "fires/geometry/mesh.hpp"

namespace fires::geometry::test {

/// Planar disk of radius R: a centre vertex and K rings of 6k vertices at radius kR/K, rings
/// stitched by angle (counter-clockwise seen from +z).
inline TriMesh make_disk(int K, double R) {
  TriMesh m;
  std::vector<std::vector<TriMesh::VertexHandle>> rings;
  rings.push_back({m.add_vertex(Vec3(0, 0, 0))});
  for (int k = 1; k <= K; ++k) {
    std::vector<TriMesh::VertexHandle> r;
    const int nk = 6 * k;
    for (int j = 0; j < nk; ++j) {
      const double t = 2 * M_PI * j / nk;
      r.push_back(m.add_vertex(Vec3(R * k / K * std::cos(t), R * k / K * std::sin(t), 0)));
    }
    rings.push_back(r);
  }
  for (int j = 0; j < 6; ++j) m.add_face(rings[0][0], rings[1][j], rings[1][(j + 1) % 6]);
  for (int k = 2; k <= K; ++k) {
    const auto& a = rings[k - 1];
    const auto& b = rings[k];
    const int na = static_cast<int>(a.size()), nb = static_cast<int>(b.size());
    int i = 0, j = 0;
    while (i < na || j < nb) {
      const double ta = 2 * M_PI * (i + 1) / na, tb = 2 * M_PI * (j + 1) / nb;
      if (j < nb && (i >= na || tb <= ta)) {
        m.add_face(a[i % na], b[j], b[(j + 1) % nb]);
        ++j;
      } else {
        m.add_face(a[i], b[j % nb], a[(i + 1) % na]);
        ++i;
      }
    }
  }
  return m;
}

/// Worst relative deviation of the cross-section radius from `radius` over the side rings of a
/// cylinder made by make_cylinder (rings identified by their rest z; centre = ring centroid).
inline double worst_ring_radius_error(const Coordinates& rest, const Coordinates& Y, double radius) {
  std::map<long, std::vector<int>> rings;
  for (Eigen::Index i = 0; i < rest.rows(); ++i)
    if (std::hypot(rest(i, 0), rest(i, 1)) > radius * (1 - 1e-9)) rings[std::lround(rest(i, 2) * 1e6)].push_back(i);
  double worst = 0;
  for (const auto& [z, ids] : rings) {
    Eigen::RowVector3d c = Eigen::RowVector3d::Zero();
    for (const int i : ids) c += Y.row(i);
    c /= static_cast<double>(ids.size());
    double r = 0;
    for (const int i : ids) r += (Y.row(i) - c).norm();
    r /= static_cast<double>(ids.size());
    worst = std::max(worst, std::abs(r / radius - 1));
  }
  return worst;
}

/// Worst shear of the side rings of a make_cylinder tube, in degrees: the angle between a ring's
/// plane normal (least-squares plane of its deformed vertices) and the tube's axis there (the
/// direction between the neighbouring rings' centroids). 0 for a bend that keeps cross-sections
/// perpendicular to the axis.
inline double worst_ring_shear_deg(const Coordinates& rest, const Coordinates& Y, double radius) {
  std::map<long, std::vector<int>> rings;
  for (Eigen::Index i = 0; i < rest.rows(); ++i)
    if (std::hypot(rest(i, 0), rest(i, 1)) > radius * (1 - 1e-9)) rings[std::lround(rest(i, 2) * 1e6)].push_back(i);
  std::vector<Eigen::Vector3d> centres, normals;
  for (const auto& [z, ids] : rings) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const int i : ids) c += Y.row(i).transpose();
    c /= static_cast<double>(ids.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const int i : ids) cov += (Y.row(i).transpose() - c) * (Y.row(i).transpose() - c).transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
    centres.push_back(c);
    normals.push_back(es.eigenvectors().col(0));
  }
  double worst = 0;
  for (std::size_t k = 1; k + 1 < centres.size(); ++k) {
    const Eigen::Vector3d axis = (centres[k + 1] - centres[k - 1]).normalized();
    worst = std::max(worst, std::acos(std::min(1.0, std::abs(axis.dot(normals[k])))) * 180 / M_PI);
  }
  return worst;
}

}  // namespace fires::geometry::test
