#include "fires/geometry/reconstruction/surface_diffusion.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <memory>
#include <stdexcept>

#include "fires/geometry/reconstruction/quad_laplacian.hpp"
#include "fires/geometry/reconstruction/sharpness.hpp"

namespace fires::geometry {

namespace {

// CPU time of the calling thread: the phase profile stays meaningful on a loaded machine.
double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

void check_options(const SurfaceDiffusionOptions& o) {
  if (!(o.sigma > 0)) throw std::invalid_argument("surface diffusion: sigma must be positive");
  if (!(o.tau > 0)) throw std::invalid_argument("surface diffusion: tau must be positive");
  if (!o.hard_constraints && !(o.lambda > 0))
    throw std::invalid_argument("surface diffusion: lambda must be positive (or use hard constraints)");
  if (o.n_max < 0) throw std::invalid_argument("surface diffusion: n_max must be >= 0");
  if (o.outer_iterations < 0) throw std::invalid_argument("surface diffusion: outer_iterations must be >= 0");
  if (!(o.stop_displacement >= 0)) throw std::invalid_argument("surface diffusion: stop_displacement must be >= 0");
}

// The kernel of L_w^s per stored entry of L̄: K_ij = exp(−|S(X_i) − S(X_j)|/σ²) off the diagonal, 0
// on it and on the rows and columns of boundary vertices (which take no part in STEP 1). Fixed for
// a flow: the sharpness does not move.
std::vector<double> step_one_kernel(const SparseMatrix& lbar, const std::vector<double>& S,
                                    const std::vector<char>& boundary, double sigma) {
  std::vector<double> kernel(static_cast<std::size_t>(lbar.nonZeros()), 0.0);
  const double inv_s2 = 1.0 / (sigma * sigma);
  for (int c = 0; c < lbar.outerSize(); ++c)
    for (int e = lbar.outerIndexPtr()[c]; e < lbar.outerIndexPtr()[c + 1]; ++e) {
      const int r = lbar.innerIndexPtr()[e];
      if (r != c && !boundary[r] && !boundary[c]) kernel[e] = std::exp(-std::abs(S[r] - S[c]) * inv_s2);
    }
  return kernel;
}

// D⁻¹ − τ L_w^s into `out` (L̄'s pattern): L_w^s has the off-diagonal weights max(w_ij, 0)·K_ij and
// rows summing to zero; filled in place, so the matrix is never reallocated.
void fill_step_one(const SparseMatrix& lbar, const std::vector<double>& kernel, const Eigen::VectorXd& dinv, double tau,
                   SparseMatrix& out) {
  const double* lv = lbar.valuePtr();
  double* v = out.valuePtr();
  for (int c = 0; c < lbar.outerSize(); ++c) {
    double sum = 0;
    int diagonal = -1;
    for (int e = lbar.outerIndexPtr()[c]; e < lbar.outerIndexPtr()[c + 1]; ++e) {
      if (lbar.innerIndexPtr()[e] == c) {
        diagonal = e;
        continue;
      }
      const double w = std::max(lv[e], 0.0) * kernel[e];
      v[e] = -tau * w;
      sum += w;
    }
    v[diagonal] = dinv[c] + tau * sum;  // QuadLaplacian stores every diagonal entry
  }
}

// G = L̄ᵀ diag(w) L̄ on a fixed sparsity pattern (L̄ symmetric, as QuadLaplacian's is): the pattern
// and, per row r of L̄, the value slots of every product L̄_ra w_r L̄_rb are found once, so each
// outer iteration fills G in O(nnz(G)) instead of a general sparse product.
class WeightedGram {
 public:
  explicit WeightedGram(const SparseMatrix& lbar) {
    const int n = static_cast<int>(lbar.rows());
    // Column b of G holds every a two steps from b in L̄'s graph: gathered with a marker array
    // straight into compressed storage (a triplet list would hold nnz(L̄ row)² entries per row).
    std::vector<int> outer(n + 1, 0), inner, mark(n, -1);
    inner.reserve(static_cast<std::size_t>(3) * lbar.nonZeros());
    const int* lo = lbar.outerIndexPtr();
    const int* li = lbar.innerIndexPtr();
    for (int b = 0; b < n; ++b) {
      const std::size_t begin = inner.size();
      for (int e = lo[b]; e < lo[b + 1]; ++e) {
        const int r = li[e];
        for (int f = lo[r]; f < lo[r + 1]; ++f)
          if (mark[li[f]] != b) mark[li[f]] = b, inner.push_back(li[f]);
      }
      std::sort(inner.begin() + static_cast<std::ptrdiff_t>(begin), inner.end());
      outer[b + 1] = static_cast<int>(inner.size());
    }
    gram_.resize(n, n);
    gram_.resizeNonZeros(static_cast<Eigen::Index>(inner.size()));
    std::copy(outer.begin(), outer.end(), gram_.outerIndexPtr());
    std::copy(inner.begin(), inner.end(), gram_.innerIndexPtr());
    std::fill(gram_.valuePtr(), gram_.valuePtr() + inner.size(), 0.0);
    row_start_.push_back(0);
    for (int r = 0; r < n; ++r) {
      for (SparseMatrix::InnerIterator a(lbar, r); a; ++a)
        for (SparseMatrix::InnerIterator b(lbar, r); b; ++b) slots_.push_back(slot(a.row(), b.row()));
      row_start_.push_back(static_cast<int>(slots_.size()));
    }
    for (int i = 0; i < n; ++i) diagonal_.push_back(slot(i, i));
  }
  // G for the current values of L̄ (same pattern as at construction) plus diag(extra).
  const SparseMatrix& fill(const SparseMatrix& lbar, const Eigen::VectorXd& w, const Eigen::VectorXd& extra) {
    double* value = gram_.valuePtr();
    std::fill(value, value + gram_.nonZeros(), 0.0);
    const int n = static_cast<int>(lbar.rows());
    std::vector<double> column;
    for (int r = 0; r < n; ++r) {
      if (w[r] == 0) continue;
      column.assign(lbar.valuePtr() + lbar.outerIndexPtr()[r], lbar.valuePtr() + lbar.outerIndexPtr()[r + 1]);
      const int k = static_cast<int>(column.size());
      const int* slot = slots_.data() + row_start_[r];
      for (int a = 0; a < k; ++a) {
        const double wa = w[r] * column[a];
        for (int b = 0; b < k; ++b) value[*slot++] += wa * column[b];
      }
    }
    for (int i = 0; i < n; ++i) value[diagonal_[i]] += extra[i];
    return gram_;
  }

 private:
  int slot(Eigen::Index r, Eigen::Index c) const {
    const int* begin = gram_.innerIndexPtr() + gram_.outerIndexPtr()[c];
    const int* end = gram_.innerIndexPtr() + gram_.outerIndexPtr()[c + 1];
    return static_cast<int>(std::lower_bound(begin, end, static_cast<int>(r)) - gram_.innerIndexPtr());
  }
  SparseMatrix gram_;
  std::vector<int> slots_, row_start_, diagonal_;
};

}  // namespace

// What depends on the faces only: the Laplacian's and the normal matrix's patterns and the two
// solvers with their symbolic analyses.
struct SurfaceDiffusionWorkspace::State {
  std::vector<int> offsets, vertices;
  SolverKind kind = SolverKind::Auto;
  std::unique_ptr<QuadLaplacian> lap;
  std::unique_ptr<WeightedGram> gram;
  SparseMatrix step_one_matrix;  // L̄'s pattern, refilled per outer iteration
  LinearSolver step_one, step_two;
  State(const ControlMesh& mesh, const SolverOptions& solver)
      : offsets(mesh.face_offsets),
        vertices(mesh.face_vertices),
        kind(solver.kind),
        lap(std::make_unique<QuadLaplacian>(mesh)),
        gram(std::make_unique<WeightedGram>(lap->Lbar())),
        step_one_matrix(lap->Lbar()),
        step_one(solver),
        step_two(solver) {}
  bool fits(const ControlMesh& mesh, SolverKind k) const {
    return k == kind && mesh.face_offsets == offsets && mesh.face_vertices == vertices;
  }
};

SurfaceDiffusionWorkspace::SurfaceDiffusionWorkspace() = default;
SurfaceDiffusionWorkspace::~SurfaceDiffusionWorkspace() = default;
SurfaceDiffusionWorkspace::SurfaceDiffusionWorkspace(SurfaceDiffusionWorkspace&&) noexcept = default;
SurfaceDiffusionWorkspace& SurfaceDiffusionWorkspace::operator=(SurfaceDiffusionWorkspace&&) noexcept = default;

SurfaceDiffusionReport surface_diffusion(ControlMesh& mesh, const std::vector<int>& constrained,
                                         const std::vector<Vec3>& targets, const SurfaceDiffusionOptions& options) {
  SurfaceDiffusionWorkspace workspace;
  return surface_diffusion(mesh, constrained, targets, options, workspace);
}

SurfaceDiffusionReport surface_diffusion(ControlMesh& mesh, const std::vector<int>& constrained,
                                         const std::vector<Vec3>& targets, const SurfaceDiffusionOptions& options,
                                         SurfaceDiffusionWorkspace& workspace) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  auto lap_time = [last = thread_cpu_seconds()]() mutable {  // CPU seconds since the previous call
    const double now = thread_cpu_seconds();
    const double s = now - last;
    last = now;
    return s;
  };
  check_options(options);
  const int n = mesh.num_vertices();
  if (constrained.size() != targets.size())
    throw std::invalid_argument("surface diffusion: constrained vertices and targets differ in number");
  if (constrained.empty()) throw std::invalid_argument("surface diffusion: no constrained vertex (nothing to fit)");
  for (int c : constrained)
    if (c < 0 || c >= n) throw std::invalid_argument("surface diffusion: a constrained vertex does not exist");
  SolverOptions solver_options;
  solver_options.kind = options.solver;
  // Auto: Eigen's LDLᵀ with AMD below 20,000 vertices — measured on the 50-face network (3,300
  // vertices): AMD analyses the STEP 2 matrix in 5 ms where CHOLMOD's METIS takes 25 ms, for the same
  // factorisation time — and CHOLMOD (METIS) above, where nested dissection's lower fill wins.
  if (options.solver == SolverKind::Auto && n < 20000) solver_options.kind = SolverKind::SimplicialLDLT;
  if (workspace.state_ && workspace.state_->fits(mesh, solver_options.kind)) {
    ++workspace.reuses_;
  } else {
    workspace.state_ = std::make_unique<SurfaceDiffusionWorkspace::State>(mesh, solver_options);  // checks faces
  }
  QuadLaplacian& lap = *workspace.state_->lap;
  WeightedGram& gram = *workspace.state_->gram;
  LinearSolver& step_one = workspace.state_->step_one;
  LinearSolver& step_two = workspace.state_->step_two;
  const int reuses_before = step_one.pattern_reuses() + step_two.pattern_reuses();
  const std::vector<double> S = vertex_sharpness(mesh);

  // Work on a copy scaled to unit bounding-box diagonal (the units of λ, σ, τ).
  Coordinates X = to_coordinates(mesh.points);
  Coordinates target = to_coordinates(targets);
  Eigen::RowVector3d lo = X.colwise().minCoeff(), hi = X.colwise().maxCoeff();
  lo = lo.cwiseMin(target.colwise().minCoeff());
  hi = hi.cwiseMax(target.colwise().maxCoeff());
  const double diagonal = (hi - lo).norm();
  const Eigen::RowVector3d centre = 0.5 * (lo + hi);
  const double scale = options.scale_to_unit_diagonal && diagonal > 0 ? 1.0 / diagonal : 1.0;
  X = ((X.rowwise() - centre) * scale).eval();
  target = ((target.rowwise() - centre) * scale).eval();

  std::vector<char> is_constrained(n, 0);
  for (int c : constrained) is_constrained[c] = 1;
  // Selection S (|X̄₀| × n) as a diagonal mask plus the target rows scattered to vertex order.
  Eigen::VectorXd mask = Eigen::VectorXd::Zero(n);
  Coordinates target_full = Coordinates::Zero(n, 3);
  for (std::size_t k = 0; k < constrained.size(); ++k) {
    mask[constrained[k]] += 1;  // a vertex listed twice weighs twice (its targets average)
    target_full.row(constrained[k]) += target.row(k);
  }
  for (int i = 0; i < n; ++i)
    if (mask[i] > 0) target_full.row(i) /= mask[i];
  std::vector<int> free_index(n, -1), free_vertices;
  if (options.hard_constraints) {
    for (int i = 0; i < n; ++i)
      if (!is_constrained[i]) free_index[i] = static_cast<int>(free_vertices.size()), free_vertices.push_back(i);
    for (int i = 0; i < n; ++i)
      if (is_constrained[i]) X.row(i) = target_full.row(i);
  }

  SurfaceDiffusionReport report;
  const std::vector<char>& boundary = lap.boundary();
  const std::vector<double> kernel = step_one_kernel(lap.Lbar(), S, boundary, options.sigma);
  SparseMatrix& step_one_matrix = workspace.state_->step_one_matrix;
  report.cpu_seconds_setup = lap_time();

  for (int k = 0; k < options.outer_iterations; ++k) {
    lap.assemble(X);
    const SparseMatrix& lbar = lap.Lbar();
    const Eigen::VectorXd lbar_diagonal = lbar.diagonal();
    Eigen::VectorXd H = lap.mean_curvature(X);
    for (int i = 0; i < n; ++i)
      if (boundary[i]) H[i] = 0;
    report.cpu_seconds_assemble += lap_time();

    // STEP 1: n_MAX implicit diffusion steps of the scalar mean curvature.
    if (options.n_max > 0) {
      Eigen::VectorXd dinv(n);
      if (options.step_one_scaling == StepOneScaling::Geometric) {
        dinv = 2 * lap.areas();
      } else {
        dinv = -lbar_diagonal;
        const double mean = dinv.cwiseAbs().mean();
        for (int i = 0; i < n; ++i) dinv[i] = std::max(dinv[i], 1e-6 * (mean > 0 ? mean : 1.0));
      }
      fill_step_one(lbar, kernel, dinv, options.tau, step_one_matrix);
      step_one.compute_same_pattern(step_one_matrix, true);
      for (int s = 0; s < options.n_max; ++s) H = step_one.solve_factorised(Eigen::MatrixXd(dinv.cwiseProduct(H)));
    }
    report.cpu_seconds_step_one += lap_time();

    // STEP 2: least-squares fit of L̄ X = b (b = −2A H N) and the positional constraints.
    // b = −2A H N in the normal direction; the tangential part of L̄X is kept as it is (no
    // tangential force), so vertices do not drift along the surface between iterations.
    const Coordinates lx = lbar * X;
    Coordinates b(n, 3);
    for (int i = 0; i < n; ++i) {
      const Eigen::RowVector3d N = lap.normals().row(i);
      const Eigen::RowVector3d tangential = lx.row(i) - lx.row(i).dot(N) * N;
      b.row(i) = -2 * lap.areas()[i] * H[i] * N + tangential;
    }
    // Rows of the curvature term: L = D_u L̄ with eq. 1.16's normalisation D_u = 1/Σ_j w_ij, so
    // (L X)_i is a length (the δ-coordinate) like the positional term. None at boundary vertices
    // (one-sided) and at vertices on sharp curves (S > 0): there the surface has a tangent
    // discontinuity, its curvature normal is concentrated on the curve and no field value; fitting
    // it would couple the two sides of the crease (a face bounded by sharp curves then bends by 8 %
    // of its size instead of staying planar). Those vertices are held by their positional term.
    Eigen::VectorXd row_weight(n);
    for (int i = 0; i < n; ++i) {
      const double sum = -lbar_diagonal[i];
      row_weight[i] = boundary[i] || S[i] > 0 || !(sum > 0) ? 0.0 : 1.0 / (sum * sum);
    }
    // L̄ is symmetric: L̄ᵀ v = L̄ v.
    Eigen::MatrixXd rhs = lbar * Eigen::MatrixXd(row_weight.asDiagonal() * (b - lx));
    Coordinates delta = Coordinates::Zero(n, 3);
    if (!options.hard_constraints) {
      const SparseMatrix& A2 = gram.fill(lbar, row_weight, options.lambda * mask);
      rhs += options.lambda * Eigen::MatrixXd(mask.asDiagonal() * (target_full - X));
      report.cpu_seconds_step_two_assemble += lap_time();
      step_two.compute_same_pattern(A2, true);
      report.cpu_seconds_step_two_factorise += lap_time();
      delta = step_two.solve(rhs);
    } else if (!free_vertices.empty()) {
      const SparseMatrix& A2 = gram.fill(lbar, row_weight, Eigen::VectorXd::Zero(n));
      const int nf = static_cast<int>(free_vertices.size());
      SparseMatrix P(nf, n);
      std::vector<Eigen::Triplet<double>> t;
      for (int j = 0; j < nf; ++j) t.emplace_back(j, free_vertices[j], 1.0);
      P.setFromTriplets(t.begin(), t.end());
      SparseMatrix Aff = P * A2 * SparseMatrix(P.transpose());
      Aff.makeCompressed();
      report.cpu_seconds_step_two_assemble += lap_time();
      step_two.compute_same_pattern(Aff, true);
      report.cpu_seconds_step_two_factorise += lap_time();
      const Eigen::MatrixXd df = step_two.solve(P * rhs);
      for (int j = 0; j < nf; ++j) delta.row(free_vertices[j]) = df.row(j);
    }
    if (!delta.allFinite()) throw SolverError("surface diffusion: STEP 2 produced non-finite positions");
    X += delta;
    report.cpu_seconds_step_two_solve += lap_time();
    report.displacement.push_back(delta.rowwise().norm().maxCoeff() * (scale > 0 ? 1.0 : 1.0) /
                                  (options.scale_to_unit_diagonal || diagonal <= 0 ? 1.0 : diagonal));
    report.outer_iterations = k + 1;
    if (options.stop_displacement > 0 && report.displacement.back() < options.stop_displacement) break;
  }
  lap.assemble(X);
  report.mean_abs_curvature = lap.mean_curvature(X).cwiseAbs().mean();
  report.pattern_reuses = step_one.pattern_reuses() + step_two.pattern_reuses() - reuses_before;
  // Back to the mesh's units.
  X = ((X / scale).rowwise() + centre).eval();
  target = ((target / scale).rowwise() + centre).eval();
  for (std::size_t k = 0; k < constrained.size(); ++k)
    report.max_constraint_residual =
        std::max(report.max_constraint_residual, (X.row(constrained[k]) - target.row(k)).norm());
  mesh.points = to_points(X);
  report.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return report;
}

}  // namespace fires::geometry
