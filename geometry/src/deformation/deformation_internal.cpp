#include "deformation_internal.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "fires/geometry/solvers.hpp"

#ifdef FIRES_HAVE_CHOLMOD
#include <Eigen/CholmodSupport>
#endif

namespace fires::geometry::deformation_detail {

SparseMatrix weighted_bilaplacian(const SparseMatrix& Lbar, const Eigen::VectorXd& omega) {
  return SparseMatrix(SparseMatrix(Lbar.transpose()) * omega.asDiagonal() * Lbar);
}

Eigen::MatrixXd symmetric_times(const SparseMatrix& A, const Eigen::MatrixXd& X) {
  if (A.cols() != X.rows() || X.cols() != 3 || A.rows() != A.cols())
    throw std::invalid_argument("symmetric_times: sizes do not match");
  const Eigen::Index n = X.rows();
  Eigen::MatrixXd Y(n, 3);
  const int* outer = A.outerIndexPtr();
  const int* inner = A.innerIndexPtr();
  const double* val = A.valuePtr();
  const int* nnz = A.innerNonZeroPtr();  // null when compressed
  const double* x0 = X.data();
  const double* x1 = x0 + n;
  const double* x2 = x1 + n;
  double* y0 = Y.data();
  double* y1 = y0 + n;
  double* y2 = y1 + n;
  for (Eigen::Index k = 0; k < A.outerSize(); ++k) {
    double a = 0, b = 0, c = 0;
    const int end = nnz ? outer[k] + nnz[k] : outer[k + 1];
    for (int p = outer[k]; p < end; ++p) {
      const int j = inner[p];
      const double v = val[p];
      a += v * x0[j];
      b += v * x1[j];
      c += v * x2[j];
    }
    y0[k] = a;
    y1[k] = b;
    y2[k] = c;
  }
  return Y;
}

SparseMatrix weighted_cotan_stiffness(const TriMesh& mesh, const Eigen::VectorXd& g) {
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(mesh.n_faces() * 12);
  for (const auto f : mesh.faces()) {
    int v[3];
    Vec3 p[3];
    int k = 0;
    for (const auto fv : mesh.fv_range(f)) {
      v[k] = fv.idx();
      p[k] = mesh.point(fv);
      ++k;
    }
    const double gf = (g[v[0]] + g[v[1]] + g[v[2]]) / 3.0;
    if (!(gf > 0)) continue;
    const auto cot = triangle_cotangents(p[0], p[1], p[2]);
    for (int c = 0; c < 3; ++c) {
      // the edge opposite corner c, weight g_f cot_c (the same convention as L̄: w̄_ij = cot α + cot β)
      const int a = v[(c + 1) % 3], b = v[(c + 2) % 3];
      const double w = gf * cot[c];
      t.emplace_back(a, b, -w);
      t.emplace_back(b, a, -w);
      t.emplace_back(a, a, w);
      t.emplace_back(b, b, w);
    }
  }
  SparseMatrix S(mesh.n_vertices(), mesh.n_vertices());
  S.setFromTriplets(t.begin(), t.end());
  return S;
}

struct SpdFactorization::Impl {
#ifdef FIRES_HAVE_CHOLMOD
  std::optional<Eigen::CholmodSimplicialLLT<SparseMatrix>> cholmod;
#endif
  std::optional<Eigen::SimplicialLLT<SparseMatrix, Eigen::Lower, Eigen::AMDOrdering<int>>> eigen;
};

SpdFactorization::SpdFactorization() : impl_(std::make_unique<Impl>()) {}
SpdFactorization::~SpdFactorization() = default;
SpdFactorization::SpdFactorization(SpdFactorization&&) noexcept = default;
SpdFactorization& SpdFactorization::operator=(SpdFactorization&&) noexcept = default;

void SpdFactorization::compute(const SparseMatrix& A, bool few_solves) {
  if (A.rows() != A.cols()) throw std::invalid_argument("SpdFactorization: the matrix must be square");
  n_ = A.rows();
  impl_ = std::make_unique<Impl>();
  if (few_solves) {
    impl_->eigen.emplace();
    impl_->eigen->compute(A);
    if (impl_->eigen->info() != Eigen::Success)
      throw SolverError("sparse Cholesky factorisation failed: the deformation matrix is not positive definite");
    return;
  }
#ifdef FIRES_HAVE_CHOLMOD
  impl_->cholmod.emplace();
  cholmod_common& cc = impl_->cholmod->cholmod();
  cc.nmethods = 1;
  cc.method[0].ordering = CHOLMOD_AMD;
  cc.postorder = 1;
  impl_->cholmod->compute(A);
  if (impl_->cholmod->info() != Eigen::Success)
    throw SolverError("CHOLMOD factorisation failed: the deformation matrix is not positive definite");
#else
  impl_->eigen.emplace();
  impl_->eigen->compute(A);
  if (impl_->eigen->info() != Eigen::Success)
    throw SolverError("sparse Cholesky factorisation failed: the deformation matrix is not positive definite");
#endif
}

Eigen::MatrixXd SpdFactorization::solve(const Eigen::MatrixXd& B) const {
  if (B.rows() != n_) throw std::invalid_argument("SpdFactorization::solve: the right-hand side has the wrong size");
  Eigen::MatrixXd X;
#ifdef FIRES_HAVE_CHOLMOD
  if (impl_->cholmod) X = impl_->cholmod->solve(B);
#endif
  if (impl_->eigen) X = impl_->eigen->solve(B);
  if (X.rows() != n_) throw std::logic_error("SpdFactorization::solve before compute");
  if (!X.allFinite()) throw SolverError("the deformation solve produced non-finite values");
  return X;
}

FreeSet FreeSet::from_constrained(Eigen::Index n, const std::vector<char>& constrained) {
  FreeSet s;
  s.index.assign(static_cast<std::size_t>(n), -1);
  for (Eigen::Index i = 0; i < n; ++i) {
    if (constrained[static_cast<std::size_t>(i)]) continue;
    s.index[static_cast<std::size_t>(i)] = static_cast<int>(s.free.size());
    s.free.push_back(static_cast<int>(i));
  }
  return s;
}

SparseMatrix FreeSet::restrict(const SparseMatrix& A) const {
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(static_cast<std::size_t>(A.nonZeros()));
  for (int k = 0; k < A.outerSize(); ++k) {
    const int c = index[static_cast<std::size_t>(k)];
    if (c < 0) continue;
    for (SparseMatrix::InnerIterator it(A, k); it; ++it) {
      const int r = index[static_cast<std::size_t>(it.row())];
      if (r >= 0) t.emplace_back(r, c, it.value());
    }
  }
  const auto m = static_cast<Eigen::Index>(free.size());
  SparseMatrix R(m, m);
  R.setFromTriplets(t.begin(), t.end());
  return R;
}

SparseMatrix FreeSet::restricted_bilaplacian(const SparseMatrix& Lbar, const Eigen::VectorXd& omega) const {
  if (!Lbar.isCompressed()) throw std::invalid_argument("restricted_bilaplacian: L̄ must be compressed");
  const int* outer = Lbar.outerIndexPtr();
  const int* inner = Lbar.innerIndexPtr();
  const double* val = Lbar.valuePtr();
  const auto m = static_cast<int>(free.size());
  std::vector<int> col_start(static_cast<std::size_t>(m) + 1, 0), rows, mark(free.size(), -1), pattern;
  std::vector<double> values, acc(free.size(), 0.0);
  rows.reserve(static_cast<std::size_t>(m) * 20);
  values.reserve(static_cast<std::size_t>(m) * 20);
  for (int c = 0; c < m; ++c) {
    const int j = free[static_cast<std::size_t>(c)];
    pattern.clear();
    for (int p = outer[j]; p < outer[j + 1]; ++p) {
      const int k = inner[p];
      const double w = omega[k] * val[p];  // ω_k L̄_kj
      if (w == 0) continue;
      for (int q = outer[k]; q < outer[k + 1]; ++q) {  // column k of L̄ = row k (symmetric)
        const int r = index[static_cast<std::size_t>(inner[q])];
        if (r < 0) continue;
        if (mark[static_cast<std::size_t>(r)] != c) {
          mark[static_cast<std::size_t>(r)] = c;
          acc[static_cast<std::size_t>(r)] = 0;
          pattern.push_back(r);
        }
        acc[static_cast<std::size_t>(r)] += val[q] * w;
      }
    }
    std::sort(pattern.begin(), pattern.end());
    for (const int r : pattern) {
      rows.push_back(r);
      values.push_back(acc[static_cast<std::size_t>(r)]);
    }
    col_start[static_cast<std::size_t>(c) + 1] = static_cast<int>(rows.size());
  }
  return Eigen::Map<const SparseMatrix>(m, m, static_cast<Eigen::Index>(rows.size()), col_start.data(), rows.data(),
                                        values.data());
}

Eigen::MatrixXd FreeSet::gather(const Eigen::MatrixXd& full) const {
  Eigen::MatrixXd r(static_cast<Eigen::Index>(free.size()), full.cols());
  for (std::size_t k = 0; k < free.size(); ++k) r.row(static_cast<Eigen::Index>(k)) = full.row(free[k]);
  return r;
}

void FreeSet::scatter(const Eigen::MatrixXd& rows, Eigen::MatrixXd& full) const {
  for (std::size_t k = 0; k < free.size(); ++k) full.row(free[k]) = rows.row(static_cast<Eigen::Index>(k));
}

GmresResult gmres(const std::function<Eigen::MatrixXd(const Eigen::MatrixXd&)>& K,
                  const std::function<Eigen::MatrixXd(const Eigen::MatrixXd&)>& M_inverse, const Eigen::MatrixXd& r,
                  int max_iterations, double forcing, const std::function<bool()>& out_of_time) {
  GmresResult out;
  out.s = Eigen::MatrixXd::Zero(r.rows(), r.cols());
  out.Ks = Eigen::MatrixXd::Zero(r.rows(), r.cols());
  const double beta = r.norm();
  if (!(beta > 0) || max_iterations < 1) {
    out.relative_residual = 0;
    return out;
  }
  const int m = max_iterations;
  std::vector<Eigen::MatrixXd> V, Z, W;  // Krylov basis, preconditioned basis, K Z
  V.push_back(r / beta);
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(m + 1, m);
  Eigen::VectorXd cs = Eigen::VectorXd::Zero(m), sn = Eigen::VectorXd::Zero(m), g = Eigen::VectorXd::Zero(m + 1);
  g[0] = beta;
  int k = 0;
  for (; k < m; ++k) {
    Z.push_back(M_inverse(V[static_cast<std::size_t>(k)]));
    Eigen::MatrixXd w = K(Z.back());
    W.push_back(w);
    for (int i = 0; i <= k; ++i) {  // modified Gram–Schmidt
      H(i, k) = (w.array() * V[static_cast<std::size_t>(i)].array()).sum();
      w -= H(i, k) * V[static_cast<std::size_t>(i)];
    }
    H(k + 1, k) = w.norm();
    for (int i = 0; i < k; ++i) {  // earlier Givens rotations
      const double t = cs[i] * H(i, k) + sn[i] * H(i + 1, k);
      H(i + 1, k) = -sn[i] * H(i, k) + cs[i] * H(i + 1, k);
      H(i, k) = t;
    }
    const double den = std::hypot(H(k, k), H(k + 1, k));
    cs[k] = den > 0 ? H(k, k) / den : 1.0;
    sn[k] = den > 0 ? H(k + 1, k) / den : 0.0;
    H(k, k) = den;
    H(k + 1, k) = 0;
    g[k + 1] = -sn[k] * g[k];
    g[k] = cs[k] * g[k];
    const double breakdown = w.norm();
    if (std::abs(g[k + 1]) <= forcing * beta || !(breakdown > 1e-300 * beta) || (out_of_time && out_of_time())) {
      ++k;
      break;
    }
    V.push_back(w / breakdown);
  }
  // y from the triangular system, s = Σ y_i Z_i, K s = Σ y_i W_i
  Eigen::VectorXd y = H.topLeftCorner(k, k).triangularView<Eigen::Upper>().solve(g.head(k));
  for (int i = 0; i < k; ++i) {
    out.s += y[i] * Z[static_cast<std::size_t>(i)];
    out.Ks += y[i] * W[static_cast<std::size_t>(i)];
  }
  out.iterations = k;
  out.relative_residual = std::abs(g[k]) / beta;
  return out;
}

Eigen::Matrix3d best_rotation(const Eigen::Matrix3d& M) {
  // M = U Σ Vᵀ from the eigen-decomposition of MᵀM (closed form for 3 × 3): u_i = M v_i / σ_i for
  // the two largest σ, u_3 = u_1 × u_2, so R = U Vᵀ is proper and, when det M < 0, flips the
  // weakest direction — the optimum over rotations. A planar one-ring (rank 2) is handled alike.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(M.transpose() * M);
  const Eigen::Vector3d lambda = es.eigenvalues();  // ascending
  if (!(lambda[2] > 0) || !std::isfinite(lambda[2])) return Eigen::Matrix3d::Identity();
  const Eigen::Vector3d v1 = es.eigenvectors().col(2), v2 = es.eigenvectors().col(1);
  if (!(lambda[1] > 1e-24 * lambda[2])) return Eigen::Matrix3d::Identity();  // rank ≤ 1: no rotation fits
  Eigen::Vector3d u1 = M * v1, u2 = M * v2;
  u1.normalize();
  u2 -= u1 * u1.dot(u2);
  const double n2 = u2.norm();
  if (!(n2 > 0)) return Eigen::Matrix3d::Identity();
  u2 /= n2;
  Eigen::Matrix3d U, V;
  U << u1, u2, u1.cross(u2);
  V << v1, v2, v1.cross(v2);
  return U * V.transpose();
}

std::vector<int> vertex_components(const TriMesh& mesh, int* count) {
  std::vector<int> comp(mesh.n_vertices(), -1);
  int c = 0;
  std::vector<int> stack;
  for (const auto v0 : mesh.vertices()) {
    if (comp[static_cast<std::size_t>(v0.idx())] >= 0) continue;
    stack.assign(1, v0.idx());
    comp[static_cast<std::size_t>(v0.idx())] = c;
    while (!stack.empty()) {
      const int v = stack.back();
      stack.pop_back();
      for (const auto w : mesh.vv_range(mesh.vertex_handle(static_cast<unsigned>(v)))) {
        if (comp[static_cast<std::size_t>(w.idx())] < 0) {
          comp[static_cast<std::size_t>(w.idx())] = c;
          stack.push_back(w.idx());
        }
      }
    }
    ++c;
  }
  if (count) *count = c;
  return comp;
}

}  // namespace fires::geometry::deformation_detail
