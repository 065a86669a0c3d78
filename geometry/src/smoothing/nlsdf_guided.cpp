#include "nlsdf_guided.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "fires/geometry/solvers.hpp"

namespace fires::geometry::detail {
namespace {
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Points = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;  // one xyz row per vertex
}  // namespace

VertexRings vertex_rings(const TriMesh& mesh) {
  VertexRings r;
  const int n = static_cast<int>(mesh.n_vertices());
  r.start.assign(n + 1, 0);
  for (const auto vh : mesh.vertices()) r.start[vh.idx() + 1] = static_cast<int>(mesh.valence(vh));
  for (int i = 0; i < n; ++i) r.start[i + 1] += r.start[i];
  r.nbr.resize(r.start[n]);
  for (const auto vh : mesh.vertices()) {
    int k = r.start[vh.idx()];
    for (const auto wh : mesh.vv_range(vh)) r.nbr[k++] = wh.idx();
  }
  return r;
}

Eigen::MatrixXd taubin_smoothed(const VertexRings& rings, const Eigen::MatrixXd& x, const std::vector<char>& is_fixed,
                                int steps, double lambda, double mu) {
  const int n = static_cast<int>(x.rows());
  Points p = x, q(n, 3);
  auto umbrella_step = [&](double factor) {
    for (int i = 0; i < n; ++i) {
      const int deg = rings.degree(i);
      if (is_fixed[i] || deg == 0) {
        q.row(i) = p.row(i);
        continue;
      }
      Eigen::RowVector3d mean = Eigen::RowVector3d::Zero();
      for (int k = rings.start[i]; k < rings.start[i + 1]; ++k) mean += p.row(rings.nbr[k]);
      q.row(i) = p.row(i) + factor * (mean / deg - p.row(i));
    }
    p.swap(q);
  };
  for (int s = 0; s < steps; ++s) {
    umbrella_step(lambda);
    umbrella_step(mu);
  }
  return p;
}

Eigen::MatrixXd vertex_normals_at(const TriMesh& mesh, const Eigen::MatrixXd& x) {
  Points acc = Points::Zero(x.rows(), 3);
  for (const auto fh : mesh.faces()) {
    int idx[3], k = 0;
    for (const auto vh : mesh.fv_range(fh)) idx[k++] = vh.idx();
    const Eigen::RowVector3d p0 = x.row(idx[0]), p1 = x.row(idx[1]), p2 = x.row(idx[2]);
    const Eigen::RowVector3d c = (p1 - p0).cross(p2 - p0);  // 2A·n̂: area weighting
    for (int j = 0; j < 3; ++j) acc.row(idx[j]) += c;
  }
  for (Eigen::Index i = 0; i < acc.rows(); ++i) {
    const double l = acc.row(i).norm();
    if (l > 0 && std::isfinite(l))
      acc.row(i) /= l;
    else
      acc.row(i) << 0, 0, 1;
  }
  return acc;
}

GuidedStep1::GuidedStep1(const VertexRings& rings, const Eigen::MatrixXd& normals, const std::vector<char>& is_fixed,
                         double sigma, double tau_scaled, const Eigen::VectorXd& D)
    : rings_(rings), coupling_(rings.nbr.size(), 0.0) {
  const int n = static_cast<int>(normals.rows());
  mass_.resize(n);
  diag_.resize(n);
  const Points nr = normals;
  for (int i = 0; i < n; ++i) {
    double ksum = 0;
    int count = 0;
    for (int k = rings.start[i]; k < rings.start[i + 1]; ++k) {
      const int j = rings.nbr[k];
      if (is_fixed[i] || is_fixed[j]) continue;  // no flux across the fixed rim (see the header)
      const double K = std::exp(-(nr.row(i) - nr.row(j)).squaredNorm() / sigma);
      coupling_[k] = tau_scaled * K;
      ksum += K;
      ++count;
    }
    // s_i = count_i / Σ_j K_ij; a vertex without a similar neighbour (every K_ij = 0) keeps s_i = 1.
    const double s = ksum > 0 ? count / ksum : 1.0;
    mass_[i] = 1.0 / (s * D[i]);
    diag_[i] = mass_[i] + tau_scaled * ksum;
  }
}

SparseMatrix GuidedStep1::matrix() const {
  const int n = static_cast<int>(mass_.size());
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(coupling_.size() + n);
  for (int i = 0; i < n; ++i) {
    t.emplace_back(i, i, diag_[i]);
    for (int k = rings_.start[i]; k < rings_.start[i + 1]; ++k) t.emplace_back(i, rings_.nbr[k], -coupling_[k]);
  }
  SparseMatrix a(n, n);
  a.setFromTriplets(t.begin(), t.end());
  return a;
}

namespace {

// Conjugate gradient with the Jacobi preconditioner on a system restricted to the free rows,
// on row-major arrays with K columns (3 for H⃗ or positions, 1 for the scalar variant) so that
// each product streams the rings once for all columns. `apply(v, y, dot)` writes y = A_ff v
// (v's fixed rows are 0, y's must be set to 0) and, when dot is given, adds Σ_i v_i·y_i per
// column. b: the reduced right-hand side (fixed rows 0). x: free rows warm-start and receive
// the solution; fixed rows are left alone. Stops when every column's Jacobi-scaled residual
// ‖r‖_{diag⁻¹} ≤ tolerance·‖b‖_{diag⁻¹}.
template <int K, class Apply>
int jacobi_cg(int n, const double* d, const char* fixed, const Apply& apply, const double* b, double* x,
              double tolerance, int max_iterations) {
  const std::size_t size = static_cast<std::size_t>(K) * n;
  std::vector<double> xf(size), r(size), p(size), q(size);
  double ref[K] = {}, rz[K] = {};
  for (int i = 0; i < n; ++i)
    for (int c = 0; c < K; ++c) {
      const std::size_t e = static_cast<std::size_t>(K) * i + c;
      xf[e] = fixed[i] ? 0.0 : x[e];
      ref[c] += fixed[i] ? 0.0 : b[e] * b[e] / d[i];
    }
  for (int c = 0; c < K; ++c)  // a zero right-hand side has the solution 0
    if (!(ref[c] > 0))
      for (int i = 0; i < n; ++i) xf[static_cast<std::size_t>(K) * i + c] = 0;
  apply(xf.data(), q.data(), nullptr);
  for (int i = 0; i < n; ++i)
    for (int c = 0; c < K; ++c) {
      const std::size_t e = static_cast<std::size_t>(K) * i + c;
      r[e] = fixed[i] ? 0.0 : b[e] - q[e];
      p[e] = r[e] / d[i];  // z = diag⁻¹ r is not stored: it is r/d wherever it is needed
      rz[c] += r[e] * p[e];
    }
  const double tol2 = tolerance * tolerance;
  auto converged = [&] {
    for (int c = 0; c < K; ++c)
      if (rz[c] > tol2 * ref[c]) return false;
    return true;
  };
  int it = 0;
  while (!converged()) {
    if (it >= max_iterations)
      throw SolverError("conjugate gradient did not converge to " + std::to_string(tolerance) + " in " +
                        std::to_string(max_iterations) + " iterations");
    ++it;
    double pq[K] = {}, alpha[K], beta[K], rz_new[K] = {};
    apply(p.data(), q.data(), pq);
    for (int c = 0; c < K; ++c) alpha[c] = pq[c] > 0 ? rz[c] / pq[c] : 0.0;
    for (int i = 0; i < n; ++i) {
      const double inv = 1.0 / d[i];
      for (int c = 0; c < K; ++c) {
        const std::size_t e = static_cast<std::size_t>(K) * i + c;
        xf[e] += alpha[c] * p[e];
        r[e] -= alpha[c] * q[e];
        rz_new[c] += r[e] * r[e] * inv;
      }
    }
    for (int c = 0; c < K; ++c) beta[c] = rz[c] > 0 ? rz_new[c] / rz[c] : 0.0;
    for (int i = 0; i < n; ++i) {
      const double inv = 1.0 / d[i];
      for (int c = 0; c < K; ++c) {
        const std::size_t e = static_cast<std::size_t>(K) * i + c;
        p[e] = r[e] * inv + beta[c] * p[e];
      }
    }
    for (int c = 0; c < K; ++c) rz[c] = rz_new[c];
  }
  for (int i = 0; i < n; ++i)
    if (!fixed[i])
      for (int c = 0; c < K; ++c) {
        const std::size_t e = static_cast<std::size_t>(K) * i + c;
        if (!std::isfinite(xf[e])) throw SolverError("conjugate gradient produced non-finite values");
        x[e] = xf[e];
      }
  return it;
}

// y = (d_i v_i − Σ_k c_ik v_k) on the free rows, y = 0 on the fixed ones; Σ v·y per column into dot.
template <int K>
void ring_product(const VertexRings& rings, const double* coupling, const double* diag, const char* fixed,
                  const double* v, double* y, double* dot) {
  const int n = static_cast<int>(rings.start.size()) - 1;
  const int* start = rings.start.data();
  const int* nbr = rings.nbr.data();
  for (int i = 0; i < n; ++i) {
    if (fixed[i]) {
      for (int c = 0; c < K; ++c) y[K * i + c] = 0;
      continue;
    }
    double acc[K];
    for (int c = 0; c < K; ++c) acc[c] = diag[i] * v[K * i + c];
    for (int k = start[i]; k < start[i + 1]; ++k)
      for (int c = 0; c < K; ++c) acc[c] -= (coupling ? coupling[k] : 1.0) * v[K * nbr[k] + c];
    for (int c = 0; c < K; ++c) {
      y[K * i + c] = acc[c];
      if (dot) dot[c] += v[K * i + c] * acc[c];
    }
  }
}

template <int K>
int solve_step1(const VertexRings& rings, const std::vector<double>& coupling, const Eigen::VectorXd& diag,
                const std::vector<char>& is_fixed, const double* b, double* x, double tolerance, int max_iterations) {
  const int n = static_cast<int>(diag.size());
  const char* fixed = is_fixed.data();
  // The reduced right-hand side b_f − A_fc x_c: the fixed rows' values enter through the couplings.
  const std::size_t size = static_cast<std::size_t>(K) * n;
  std::vector<double> xc(size, 0.0), axc(size), bf(size);
  for (int i = 0; i < n; ++i)
    if (fixed[i])
      for (int c = 0; c < K; ++c) xc[K * i + c] = x[K * i + c];
  ring_product<K>(rings, coupling.data(), diag.data(), fixed, xc.data(), axc.data(), nullptr);
  for (std::size_t e = 0; e < size; ++e) bf[e] = b[e] - axc[e];
  for (int i = 0; i < n; ++i)
    if (fixed[i])
      for (int c = 0; c < K; ++c) bf[K * i + c] = 0;
  auto apply = [&](const double* v, double* y, double* dot) {
    ring_product<K>(rings, coupling.data(), diag.data(), fixed, v, y, dot);
  };
  return jacobi_cg<K>(n, diag.data(), fixed, apply, bf.data(), x, tolerance, max_iterations);
}

}  // namespace

int GuidedStep1::solve(const Eigen::MatrixXd& B, Eigen::MatrixXd& X, const std::vector<char>& is_fixed,
                       double tolerance, int max_iterations) const {
  RowMatrix b = B, x = X;
  int it = 0;
  if (B.cols() == 3)
    it = solve_step1<3>(rings_, coupling_, diag_, is_fixed, b.data(), x.data(), tolerance, max_iterations);
  else if (B.cols() == 1)
    it = solve_step1<1>(rings_, coupling_, diag_, is_fixed, b.data(), x.data(), tolerance, max_iterations);
  else
    throw std::invalid_argument("GuidedStep1::solve: one or three columns expected");
  X = x;
  return it;
}

int solve_squared_graph_laplacian(const VertexRings& rings, const std::vector<char>& is_fixed, double lambda,
                                  const Eigen::MatrixXd& B, Eigen::MatrixXd& X, double tolerance, int max_iterations) {
  if (B.cols() != 3 || X.cols() != 3 || B.rows() != X.rows())
    throw std::invalid_argument("solve_squared_graph_laplacian: n x 3 right-hand side and solution expected");
  const int n = static_cast<int>(B.rows());
  const char* fixed = is_fixed.data();
  // U_ff has −d_i on the diagonal (every neighbour counted) and 1 for each free neighbour, so
  // diag(U_ff² + λI)_i = d_i² + (free neighbours of i) + λ.
  Eigen::VectorXd deg(n), diag(n);
  for (int i = 0; i < n; ++i) {
    int free_nbrs = 0;
    for (int k = rings.start[i]; k < rings.start[i + 1]; ++k) free_nbrs += fixed[rings.nbr[k]] ? 0 : 1;
    deg[i] = rings.degree(i);
    diag[i] = deg[i] * deg[i] + free_nbrs + lambda;
  }
  std::vector<double> w(static_cast<std::size_t>(3) * n);
  // ring_product with diag = −… gives y = d_i v_i − Σ_free v_k = −U_ff v; twice gives U_ff² v.
  auto apply = [&](const double* v, double* y, double* dot) {
    ring_product<3>(rings, nullptr, deg.data(), fixed, v, w.data(), nullptr);
    ring_product<3>(rings, nullptr, deg.data(), fixed, w.data(), y, nullptr);
    for (int i = 0; i < n; ++i)
      if (!fixed[i])
        for (int c = 0; c < 3; ++c) {
          const std::size_t e = static_cast<std::size_t>(3) * i + c;
          y[e] += lambda * v[e];
          if (dot) dot[c] += v[e] * y[e];
        }
  };
  RowMatrix b = B, x = X;
  for (int i = 0; i < n; ++i)
    if (fixed[i]) b.row(i).setZero();
  const int it = jacobi_cg<3>(n, diag.data(), fixed, apply, b.data(), x.data(), tolerance, max_iterations);
  X = x;
  return it;
}

}  // namespace fires::geometry::detail
