#include "fires/geometry/deformation/laplacian_rotation.hpp"

#include "deformation_internal.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>

namespace fires::geometry {
namespace {

using deformation_detail::best_rotation;

// Minimum-norm solution of C x = rhs for a 3 × k matrix C: Cᵀ (C Cᵀ)⁺ rhs. Eigenvalues of C Cᵀ
// below `relative` × the largest are dropped (singular values below √relative), so nearly
// parallel normals do not produce huge alternating coefficients.
Eigen::VectorXd minimum_norm(const Eigen::Matrix3Xd& C, const Eigen::Vector3d& rhs, double relative) {
  const Eigen::Matrix3d CCt = C * C.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(CCt);
  const Eigen::Vector3d ev = es.eigenvalues();
  const double top = ev.maxCoeff();
  Eigen::Vector3d inv = Eigen::Vector3d::Zero();
  if (top > 0)
    for (int k = 0; k < 3; ++k) inv[k] = ev[k] > relative * top ? 1.0 / ev[k] : 0.0;
  const Eigen::Vector3d y = es.eigenvectors() * inv.asDiagonal() * es.eigenvectors().transpose() * rhs;
  return C.transpose() * y;
}

Eigen::Vector3d row3(const Eigen::MatrixXd& Y, int i) { return {Y(i, 0), Y(i, 1), Y(i, 2)}; }

}  // namespace

RotatedLaplacianCoordinates::RotatedLaplacianCoordinates(const TriMesh& mesh, const Coordinates& rest,
                                                         const Eigen::MatrixXd& beta) {
  require_compact(mesh, "RotatedLaplacianCoordinates");
  const auto n = static_cast<Eigen::Index>(mesh.n_vertices());
  if (rest.rows() != n || beta.rows() != n || beta.cols() != 3)
    throw std::invalid_argument("RotatedLaplacianCoordinates: positions and coordinates must have one row per vertex");
  beta_ = beta;
  beta_norm_ = beta.rowwise().norm();
  start_.assign(static_cast<std::size_t>(n) + 1, 0);
  double worst = 0;
  const Eigen::MatrixXd X = rest;
  for (const auto vh : mesh.vertices()) {
    const int i = vh.idx();
    start_[static_cast<std::size_t>(i)] = static_cast<int>(terms_.size());
    const Eigen::Vector3d xi = row3(X, i), bi = row3(beta, i);
    // face terms, (X_a − X_i) × (X_b − X_i) with (i, a, b) in the face's order (outward normal)
    std::vector<std::pair<int, int>> faces;
    for (const auto h : mesh.voh_range(vh)) {
      if (mesh.is_boundary(h)) continue;
      faces.emplace_back(mesh.to_vertex_handle(h).idx(), mesh.to_vertex_handle(mesh.next_halfedge_handle(h)).idx());
    }
    Eigen::Matrix3Xd C(3, static_cast<Eigen::Index>(faces.size()));
    for (std::size_t f = 0; f < faces.size(); ++f)
      C.col(static_cast<Eigen::Index>(f)) = (row3(X, faces[f].first) - xi).cross(row3(X, faces[f].second) - xi);
    Eigen::Vector3d represented = Eigen::Vector3d::Zero();
    if (!faces.empty() && bi.norm() > 0) {
      const Eigen::VectorXd mu = minimum_norm(C, bi, 1e-8);
      for (std::size_t f = 0; f < faces.size(); ++f)
        terms_.push_back({faces[f].first, faces[f].second, mu[static_cast<Eigen::Index>(f)]});
      represented = C * mu;
    }
    const Eigen::Vector3d rest_part = bi - represented;
    if (rest_part.norm() > 1e-12 * bi.norm() && bi.norm() > 0) {
      std::vector<int> ring;
      for (const auto w : mesh.vv_range(vh)) ring.push_back(w.idx());
      Eigen::Matrix3Xd E(3, static_cast<Eigen::Index>(ring.size()));
      for (std::size_t j = 0; j < ring.size(); ++j) E.col(static_cast<Eigen::Index>(j)) = row3(X, ring[j]) - xi;
      if (!ring.empty()) {
        const Eigen::VectorXd nu = minimum_norm(E, rest_part, 1e-12);
        for (std::size_t j = 0; j < ring.size(); ++j) terms_.push_back({ring[j], -1, nu[static_cast<Eigen::Index>(j)]});
        represented += E * nu;
      }
    }
    worst = std::max(worst, (represented - bi).norm());
  }
  start_[static_cast<std::size_t>(n)] = static_cast<int>(terms_.size());
  const double scale = beta_norm_.size() ? beta_norm_.maxCoeff() : 0.0;
  rest_error_ = scale > 0 ? worst / scale : 0.0;
}

Eigen::Vector3d RotatedLaplacianCoordinates::d(const Eigen::MatrixXd& Y, int i) const {
  const Eigen::Vector3d yi = row3(Y, i);
  Eigen::Vector3d s = Eigen::Vector3d::Zero();
  for (int t = start_[static_cast<std::size_t>(i)]; t < start_[static_cast<std::size_t>(i) + 1]; ++t) {
    const Term& term = terms_[static_cast<std::size_t>(t)];
    if (term.b >= 0)
      s += term.coefficient * (row3(Y, term.a) - yi).cross(row3(Y, term.b) - yi);
    else
      s += term.coefficient * (row3(Y, term.a) - yi);
  }
  return s;
}

Eigen::MatrixXd RotatedLaplacianCoordinates::evaluate(const Eigen::MatrixXd& Y) const {
  const Eigen::Index n = beta_.rows();
  Eigen::MatrixXd out(n, 3);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d di = d(Y, static_cast<int>(i));
    const double dn = di.norm();
    if (!(beta_norm_[i] > 0))
      out.row(i).setZero();
    else if (dn > 1e-12 * beta_norm_[i])
      out.row(i) = (beta_norm_[i] / dn) * di.transpose();  // eq. 2.77
    else
      out.row(i) = beta_.row(i);  // a collapsed one-ring has no direction: keep the rest one
  }
  return out;
}

Eigen::MatrixXd RotatedLaplacianCoordinates::linearize(const Eigen::MatrixXd& Y) {
  y_ = Y;
  const Eigen::Index n = beta_.rows();
  d_.resize(n, 3);
  for (Eigen::Index i = 0; i < n; ++i) d_.row(i) = d(Y, static_cast<int>(i)).transpose();
  return evaluate(Y);
}

Eigen::MatrixXd RotatedLaplacianCoordinates::jacobian_product(const Eigen::MatrixXd& V) const {
  const Eigen::Index n = beta_.rows();
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(n, 3);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double dn = d_.row(i).norm();
    if (!(beta_norm_[i] > 0) || !(dn > 1e-12 * beta_norm_[i])) continue;
    const Eigen::Vector3d yi = row3(y_, static_cast<int>(i)), vi = row3(V, static_cast<int>(i));
    Eigen::Vector3d dd = Eigen::Vector3d::Zero();
    for (int t = start_[static_cast<std::size_t>(i)]; t < start_[static_cast<std::size_t>(i) + 1]; ++t) {
      const Term& term = terms_[static_cast<std::size_t>(t)];
      const Eigen::Vector3d va = row3(V, term.a) - vi;
      if (term.b >= 0) {
        const Eigen::Vector3d vb = row3(V, term.b) - vi;
        dd += term.coefficient * (va.cross(row3(y_, term.b) - yi) + (row3(y_, term.a) - yi).cross(vb));
      } else {
        dd += term.coefficient * va;
      }
    }
    const Eigen::Vector3d u = d_.row(i).transpose() / dn;
    out.row(i) = ((beta_norm_[i] / dn) * (dd - u * u.dot(dd))).transpose();
  }
  return out;
}

LocalShapeMatching::LocalShapeMatching(const TriMesh& mesh, const Coordinates& rest, const SparseMatrix& Lbar,
                                       const Eigen::MatrixXd& beta, bool with_scale)
    : rest_(rest), beta_(beta), with_scale_(with_scale) {
  require_compact(mesh, "LocalShapeMatching");
  const auto n = static_cast<Eigen::Index>(mesh.n_vertices());
  if (rest.rows() != n || beta.rows() != n || Lbar.rows() != n)
    throw std::invalid_argument("LocalShapeMatching: sizes do not match the mesh");
  start_.assign(static_cast<std::size_t>(n) + 1, 0);
  rest_sq_.assign(static_cast<std::size_t>(n), 0.0);
  for (const auto vh : mesh.vertices()) {
    const int i = vh.idx();
    start_[static_cast<std::size_t>(i)] = static_cast<int>(neighbour_.size());
    double sum = 0;
    const std::size_t first = neighbour_.size();
    for (const auto w : mesh.vv_range(vh)) {
      neighbour_.push_back(w.idx());
      const double wij = std::max(0.0, Lbar.coeff(i, w.idx()));
      weight_.push_back(wij);
      sum += wij;
    }
    if (!(sum > 0))
      for (std::size_t k = first; k < weight_.size(); ++k) weight_[k] = 1.0;
    double sq = 0;
    for (std::size_t k = first; k < neighbour_.size(); ++k)
      sq += weight_[k] * (rest.row(neighbour_[k]) - rest.row(i)).squaredNorm();
    rest_sq_[static_cast<std::size_t>(i)] = sq;
  }
  start_[static_cast<std::size_t>(n)] = static_cast<int>(neighbour_.size());
}

Eigen::MatrixXd LocalShapeMatching::evaluate(const Eigen::MatrixXd& Y) const {
  const Eigen::Index n = beta_.rows();
  Eigen::MatrixXd out(n, 3);
  for (Eigen::Index i = 0; i < n; ++i) {
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    const Eigen::Vector3d xi = row3(rest_, static_cast<int>(i)), yi = row3(Y, static_cast<int>(i));
    for (int k = start_[static_cast<std::size_t>(i)]; k < start_[static_cast<std::size_t>(i) + 1]; ++k) {
      const int j = neighbour_[static_cast<std::size_t>(k)];
      cov += weight_[static_cast<std::size_t>(k)] * (row3(Y, j) - yi) * (row3(rest_, j) - xi).transpose();
    }
    const Eigen::Matrix3d R = best_rotation(cov);
    // s = Σ w e′·R e / Σ w |e|² = trace(Rᵀ cov) / Σ w |e|²
    const double sq = rest_sq_[static_cast<std::size_t>(i)];
    const double s = with_scale_ && sq > 0 ? std::max(0.0, (R.transpose() * cov).trace() / sq) : 1.0;
    out.row(i) = (s * R * row3(beta_, static_cast<int>(i))).transpose();
  }
  return out;
}

}  // namespace fires::geometry
