#include "fires/geometry/curvature.hpp"

#include <Eigen/Eigenvalues>
#include <array>
#include <cmath>

#include "fires/geometry/differential_operators.hpp"
#include "fires/geometry/laplacian.hpp"

namespace fires::geometry {

namespace {
// A triangle's vertex indices and positions, in the face's order.
struct FaceCorners {
  std::array<int, 3> idx;
  std::array<Eigen::Vector3d, 3> p;
};
FaceCorners face_corners(const TriMesh& mesh, TriMesh::FaceHandle fh) {
  FaceCorners f;
  int k = 0;
  for (const auto vh : mesh.fv_range(fh)) {
    f.idx[k] = vh.idx();
    f.p[k++] = to_eigen(mesh.point(vh));
  }
  return f;
}
}  // namespace

Coordinates vertex_normals(const TriMesh& mesh) {
  require_compact(mesh, "vertex_normals");
  Coordinates n = Coordinates::Zero(mesh.n_vertices(), 3);
  for (const auto fh : mesh.faces()) {
    const auto [idx, p] = face_corners(mesh, fh);
    const Eigen::Vector3d c = (p[1] - p[0]).cross(p[2] - p[0]);  // 2A · n̂: area weighting
    for (int j = 0; j < 3; ++j) n.row(idx[j]) += c.transpose();
  }
  for (Eigen::Index i = 0; i < n.rows(); ++i) {
    const double l = n.row(i).norm();
    if (l > 0 && std::isfinite(l))
      n.row(i) /= l;
    else
      n.row(i) << 0, 0, 1;  // no defined normal (all faces degenerate): any unit vector
  }
  return n;
}

Coordinates mean_curvature_normal(const TriMesh& mesh, MeanCurvatureMethod method, VertexAreaKind area) {
  const Coordinates x = vertex_positions(mesh);
  if (method == MeanCurvatureMethod::Laplacian) {
    const Laplacian L = laplacian(mesh, {LaplacianWeights::Cotangent, LaplacianNormalization::Geometric, area});
    return -L.apply(x);  // eq. 1.28: H⃗ = −Δ X
  }
  const VertexGradient W = vertex_gradient(mesh);
  Coordinates h(x.rows(), 3);
  for (int c = 0; c < 3; ++c) {
    const Eigen::MatrixX3d g = gradient(W, x.col(c));
    h.col(c) = -divergence(W, g);  // eq. 1.29 with the sign of eq. 1.28
  }
  return h;
}

Eigen::VectorXd mean_curvature(const TriMesh& mesh, MeanCurvatureMethod method, VertexAreaKind area) {
  const Coordinates h = mean_curvature_normal(mesh, method, area);
  const Coordinates n = vertex_normals(mesh);
  Eigen::VectorXd out(h.rows());
  for (Eigen::Index i = 0; i < h.rows(); ++i) {
    const double m = h.row(i).norm();
    out[i] = h.row(i).dot(n.row(i)) >= 0 ? m : -m;
  }
  return out;
}

Eigen::VectorXd angle_deficits(const TriMesh& mesh) {
  require_compact(mesh, "angle_deficits");
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(mesh.n_vertices());
  for (const auto fh : mesh.faces()) {
    const auto [idx, p] = face_corners(mesh, fh);
    for (int c = 0; c < 3; ++c) {
      const Eigen::Vector3d a = p[(c + 1) % 3] - p[c], b = p[(c + 2) % 3] - p[c];
      // atan2 is exact for slivers and gives 0 (not NaN) for zero-length edges.
      sum[idx[c]] += std::atan2(a.cross(b).norm(), a.dot(b));
    }
  }
  Eigen::VectorXd deficit(mesh.n_vertices());
  for (const auto vh : mesh.vertices()) deficit[vh.idx()] = (mesh.is_boundary(vh) ? M_PI : 2 * M_PI) - sum[vh.idx()];
  return deficit;
}

Eigen::VectorXd gaussian_curvature(const TriMesh& mesh, VertexAreaKind area) {
  return angle_deficits(mesh).cwiseQuotient(vertex_areas(mesh, area));
}

PrincipalCurvatures principal_curvatures(const TriMesh& mesh, VertexAreaKind area) {
  const Eigen::VectorXd H = mean_curvature(mesh, MeanCurvatureMethod::Laplacian, area);
  const Eigen::VectorXd K = gaussian_curvature(mesh, area);
  PrincipalCurvatures pc;
  pc.k1.resize(H.size());
  pc.k2.resize(H.size());
  for (Eigen::Index i = 0; i < H.size(); ++i) {
    const double half = 0.5 * H[i];
    const double disc = std::sqrt(std::max(0.0, half * half - K[i]));
    pc.k1[i] = half + disc;
    pc.k2[i] = half - disc;
  }
  return pc;
}

namespace {

// Vertex normals with Max's (1999) weights (e1 × e2)/(|e1|²|e2|²), exact for vertices on a
// sphere: the per-face fit below differentiates normals over one edge, so their accuracy
// matters more than for shading.
Coordinates max_weighted_normals(const TriMesh& mesh) {
  Coordinates n = Coordinates::Zero(mesh.n_vertices(), 3);
  for (const auto fh : mesh.faces()) {
    const auto [idx, p] = face_corners(mesh, fh);
    for (int c = 0; c < 3; ++c) {
      const Eigen::Vector3d a = p[(c + 1) % 3] - p[c], b = p[(c + 2) % 3] - p[c];
      const double d = a.squaredNorm() * b.squaredNorm();
      if (d > 0 && std::isfinite(d)) n.row(idx[c]) += (a.cross(b) / d).transpose();
    }
  }
  const Coordinates fallback = vertex_normals(mesh);
  for (Eigen::Index i = 0; i < n.rows(); ++i) {
    const double l = n.row(i).norm();
    if (l > 0 && std::isfinite(l))
      n.row(i) /= l;
    else
      n.row(i) = fallback.row(i);
  }
  return n;
}

}  // namespace

FaceCurvature face_curvatures(const TriMesh& mesh) {
  require_compact(mesh, "face_curvatures");
  const Coordinates vn = max_weighted_normals(mesh);
  FaceCurvature fc;
  const auto nf = static_cast<Eigen::Index>(mesh.n_faces());
  fc.k1 = Eigen::VectorXd::Zero(nf);
  fc.k2 = Eigen::VectorXd::Zero(nf);
  fc.e1.assign(nf, Eigen::Vector3d::UnitX());
  fc.e2.assign(nf, Eigen::Vector3d::UnitY());
  for (const auto fh : mesh.faces()) {
    Eigen::Vector3d p[3], n[3];
    int k = 0;
    for (const auto vh : mesh.fv_range(fh)) {
      p[k] = to_eigen(mesh.point(vh));
      n[k++] = vn.row(vh.idx()).transpose();
    }
    const Eigen::Vector3d cross = (p[1] - p[0]).cross(p[2] - p[0]);
    const double scale = (p[1] - p[0]).squaredNorm() + (p[2] - p[0]).squaredNorm();
    if (!(cross.norm() > 1e-14 * scale)) continue;
    const Eigen::Vector3d w = cross.normalized();
    const Eigen::Vector3d u = (p[1] - p[0]).normalized();
    const Eigen::Vector3d v = w.cross(u);
    // Least squares for II = [[a, b], [b, c]]: II (e·u, e·v) = (Δn·u, Δn·v) along each edge.
    Eigen::Matrix<double, 6, 3> A = Eigen::Matrix<double, 6, 3>::Zero();
    Eigen::Matrix<double, 6, 1> rhs;
    for (int e = 0; e < 3; ++e) {
      const int from = (e + 1) % 3, to = (e + 2) % 3;
      const Eigen::Vector3d edge = p[to] - p[from];
      const Eigen::Vector3d dn = n[to] - n[from];
      const double eu = edge.dot(u), ev = edge.dot(v);
      A.row(2 * e) << eu, ev, 0;
      A.row(2 * e + 1) << 0, eu, ev;
      rhs[2 * e] = dn.dot(u);
      rhs[2 * e + 1] = dn.dot(v);
    }
    const Eigen::Vector3d abc = A.colPivHouseholderQr().solve(rhs);
    if (!abc.allFinite()) continue;
    Eigen::Matrix2d II;
    II << abc[0], abc[1], abc[1], abc[2];
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(II);
    const auto& ev = es.eigenvalues();  // ascending
    const auto& evec = es.eigenvectors();
    const auto f = fh.idx();
    fc.k1[f] = ev[1];
    fc.k2[f] = ev[0];
    fc.e1[f] = (evec(0, 1) * u + evec(1, 1) * v).normalized();
    fc.e2[f] = (evec(0, 0) * u + evec(1, 0) * v).normalized();
  }
  return fc;
}

}  // namespace fires::geometry
