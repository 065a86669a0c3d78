#include "fires/geometry/deformation/deformer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <time.h>

#include "deformation_internal.hpp"
#include "fires/geometry/curvature.hpp"
#include "fires/geometry/deformation/laplacian_rotation.hpp"
#include "fires/geometry/laplacian.hpp"
#include "fires/geometry/mesh_measures.hpp"
#include "fires/geometry/solvers.hpp"

namespace fires::geometry {
namespace {

using namespace deformation_detail;
using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

double thread_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

std::vector<int> sorted_unique(std::vector<int> v) {
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  return v;
}

}  // namespace

DeformMethod parse_deform_method(const std::string& name) {
  if (name == "stretch") return DeformMethod::Stretch;
  if (name == "bend") return DeformMethod::Bend;
  if (name == "combined") return DeformMethod::Combined;
  if (name == "total-alt") return DeformMethod::TotalAlternating;
  if (name == "total-gn") return DeformMethod::TotalGaussNewton;
  if (name == "laplacian") return DeformMethod::Laplacian;
  throw std::invalid_argument("unknown deformation method '" + name +
                              "' (use stretch, bend, combined, total-alt, total-gn or laplacian)");
}

const char* to_string(DeformMethod m) {
  switch (m) {
    case DeformMethod::Stretch: return "stretch";
    case DeformMethod::Bend: return "bend";
    case DeformMethod::Combined: return "combined";
    case DeformMethod::TotalAlternating: return "total-alt";
    case DeformMethod::TotalGaussNewton: return "total-gn";
    case DeformMethod::Laplacian: return "laplacian";
  }
  return "?";
}

bool is_linear(DeformMethod m) {
  return m == DeformMethod::Stretch || m == DeformMethod::Bend || m == DeformMethod::Combined;
}

void validate_deformation_sets(std::size_t n, const std::vector<int>& fixed, const std::vector<int>& handle) {
  if (handle.empty()) throw std::invalid_argument("the handle set H is empty (select at least one handle vertex)");
  auto check = [&](const std::vector<int>& s, const char* name) {
    for (const int v : s)
      if (v < 0 || static_cast<std::size_t>(v) >= n) {
        std::ostringstream m;
        m << "vertex id " << v << " in the " << name << " is out of range (the mesh has " << n << " vertices)";
        throw std::invalid_argument(m.str());
      }
  };
  check(fixed, "fixed set F");
  check(handle, "handle set H");
  std::vector<char> in_f(n, 0);
  for (const int v : fixed) in_f[static_cast<std::size_t>(v)] = 1;
  std::size_t both = 0;
  int first = -1;
  for (const int v : sorted_unique(handle))
    if (in_f[static_cast<std::size_t>(v)]) {
      if (first < 0) first = v;
      ++both;
    }
  if (both) {
    std::ostringstream m;
    m << both << " vertices (e.g. vertex " << first
      << ") are in both the fixed set F and the handle set H; the two must not overlap";
    throw std::invalid_argument(m.str());
  }
}

struct Deformer::Impl {
  DeformOptions o;
  Coordinates rest, current;
  std::vector<int> fixed, handle;
  double diagonal = 1;
  double setup_seconds = 0;
  DeformFrame frame;
  bool rigid = false;  // F empty
  std::vector<char> constrained;
  FreeSet fs;
  // linear
  Eigen::MatrixXd phi;
  double soft_lambda = 0;
  // nonlinear: g(Y) = L̄ (D ∘ (e (L̄Y − β) + λ (L̄Y − β̂))) + S2 (Y − X), r = −g_free
  SparseMatrix Lbar, S2;  // S2 = 2 S_G (total) or empty
  Eigen::VectorXd D;
  double e_weight = 0, detail_weight = 1;  // Laplacian: 0, 1; total: 1, λ2
  SpdFactorization solver;
  std::optional<RotatedLaplacianCoordinates> rot;
  std::optional<LocalShapeMatching> shape;
  NonlinearStep step = NonlinearStep::FixedPoint;
  double last_residual = 0, last_eta = 0.5;  // Eisenstat–Walker state, reset every frame
  bool full_step = true;                     // the last Gauss–Newton step needed no halving and GMRES reduced ‖r‖
  int anderson_depth = 0;                    // alternating method: Anderson acceleration history (0: off)
  std::vector<Eigen::MatrixXd> aa_g, aa_f, aa_dg, aa_df;

  Eigen::MatrixXd beta;  // rest integrated Laplacian coordinates L̄ X
  Eigen::Matrix3d handle_rotation = Eigen::Matrix3d::Identity();

  // β̂(Y): the rotated coordinates on the free vertices (the "nonlinear constraints on
  // X \ F ∪ H" of eq. 2.67); on the constrained vertices the constraint itself says how their
  // neighbourhood turned: not at all on F, by the handle's rotation on H.
  void constrain_rows(Eigen::MatrixXd& bh) const {
    for (std::size_t i = 0; i < constrained.size(); ++i)
      if (constrained[i]) bh.row(static_cast<Eigen::Index>(i)) = beta.row(static_cast<Eigen::Index>(i));
    for (const int h : handle) bh.row(h) = (handle_rotation * beta.row(h).transpose()).transpose();
  }
  Eigen::MatrixXd beta_hat(const Eigen::MatrixXd& Y) const {
    Eigen::MatrixXd bh = rot ? rot->evaluate(Y) : shape->evaluate(Y);
    constrain_rows(bh);
    return bh;
  }

  Eigen::MatrixXd residual(const Eigen::MatrixXd& Y, const Eigen::MatrixXd& bh) const {
    const Eigen::MatrixXd u = symmetric_times(Lbar, Y);
    Eigen::MatrixXd inner = detail_weight * (u - bh);
    if (e_weight != 0) inner += e_weight * (u - beta);
    Eigen::MatrixXd g = symmetric_times(Lbar, D.asDiagonal() * inner);
    if (S2.nonZeros()) g += symmetric_times(S2, Y - rest);
    return -fs.gather(g);
  }
  // K v = −J_r v for v on the free rows
  Eigen::MatrixXd jacobian_free(const Eigen::MatrixXd& v) const {
    Eigen::MatrixXd full = Eigen::MatrixXd::Zero(rest.rows(), 3);
    fs.scatter(v, full);
    Eigen::MatrixXd J = rot->jacobian_product(full);
    for (std::size_t i = 0; i < constrained.size(); ++i)
      if (constrained[i]) J.row(static_cast<Eigen::Index>(i)).setZero();  // fixed by the constraints
    const Eigen::MatrixXd w = symmetric_times(Lbar, full);
    Eigen::MatrixXd g = symmetric_times(Lbar, D.asDiagonal() * ((e_weight + detail_weight) * w - detail_weight * J));
    if (S2.nonZeros()) g += symmetric_times(S2, full);
    return fs.gather(g);
  }

  void set_constraints(const Eigen::Affine3d& T) {
    for (const int h : handle) current.row(h) = (T * rest.row(h).transpose()).transpose();
    handle_rotation = T.rotation();  // the rotation factor of T's polar decomposition
  }

  // Costs of the pieces of an iteration (exponential averages, seconds on the frame's clock),
  // so that a frame budget is kept: an iteration or an inner GMRES step starts only when it fits.
  struct Costs {
    double solve = 0, product = 0, evaluation = 0;
    static void add(double& avg, double x) { avg = avg > 0 ? 0.7 * avg + 0.3 * x : x; }
  } cost;
  std::function<double()> clock_now = [] { return 0.0; };

  Eigen::MatrixXd evaluate_residual(const Eigen::MatrixXd& Y) {
    const double t = clock_now();
    Eigen::MatrixXd r = residual(Y, beta_hat(Y));
    Costs::add(cost.evaluation, clock_now() - t);
    return r;
  }

  // One nonlinear iteration from Y with r = r(Y); updates both. Returns the largest vertex move /
  // diagonal.
  double iterate(Eigen::MatrixXd& Y, Eigen::MatrixXd& r, const std::function<bool()>& out_of_time) {
    if (step == NonlinearStep::GaussNewton) {
      rot->linearize(Y);
      const double f0 = 0.5 * r.squaredNorm();
      auto K = [&](const Eigen::MatrixXd& v) {
        const double t = clock_now();
        Eigen::MatrixXd w = jacobian_free(v);
        Costs::add(cost.product, clock_now() - t);
        return w;
      };
      auto Minv = [&](const Eigen::MatrixXd& z) {
        const double t = clock_now();
        Eigen::MatrixXd x = solver.solve(z);
        Costs::add(cost.solve, clock_now() - t);
        return x;
      };
      // forcing term: fixed, or Eisenstat & Walker's choice 2 (loose far from the solution, tight
      // near it, so the outer iteration converges superlinearly without oversolving)
      double eta = o.gmres_forcing;
      if (!(eta > 0)) {
        eta = 0.5;
        if (last_residual > 0) {
          const double ratio = std::sqrt(2 * f0) / last_residual;
          eta = std::min(0.5, 0.9 * ratio * ratio);
          const double safeguard = 0.9 * last_eta * last_eta;
          if (safeguard > 0.1) eta = std::max(eta, safeguard);
          eta = std::max(eta, 1e-6);
        }
      }
      last_eta = eta;
      last_residual = std::sqrt(2 * f0);
      const GmresResult g = gmres(K, Minv, r, o.gmres_iterations, eta, out_of_time);
      frame.inner_iterations += g.iterations;
      const double slope = -(r.array() * g.Ks.array()).sum();  // ∇(½‖r‖²)·s = rᵀ J_r s, J_r = −K
      if (!(slope < 0)) {
        frame.stalled = true;
        return 0;
      }
      double alpha = 1;
      for (int k = 0; k < 30; ++k, alpha *= 0.5) {
        Eigen::MatrixXd trial = Y;
        fs.scatter(fs.gather(Y) + alpha * g.s, trial);
        Eigen::MatrixXd rt = evaluate_residual(trial);
        const double ft = 0.5 * rt.squaredNorm();
        if (ft <= f0 + 1e-4 * alpha * slope) {
          Y = std::move(trial);
          r = std::move(rt);
          full_step = k == 0 && g.relative_residual <= 0.5;  // and the linear model was solvable
          return alpha * g.s.rowwise().norm().maxCoeff() / diagonal;
        }
        ++frame.line_search_halvings;
      }
      frame.stalled = true;
      return 0;
    }
    // fixed point (the thesis's J = 0 step) and the alternating method: Y ← G(Y) = Y + A⁻¹ r
    const double t = clock_now();
    const Eigen::MatrixXd s = solver.solve(r);
    Costs::add(cost.solve, clock_now() - t);
    const Eigen::MatrixXd y = fs.gather(Y);
    Eigen::MatrixXd g = y + s;
    if (anderson_depth > 0) {
      // Anderson acceleration (type II) of the alternating map: the combination of the last
      // iterates' images that best cancels their steps. Accepted only when it lowers ‖r‖;
      // otherwise the plain step is taken and the history restarts.
      if (!aa_g.empty()) {
        aa_dg.push_back(g - aa_g.back());
        aa_df.push_back(s - aa_f.back());
        if (static_cast<int>(aa_dg.size()) > anderson_depth) {
          aa_dg.erase(aa_dg.begin());
          aa_df.erase(aa_df.begin());
        }
      }
      aa_g.assign(1, g);
      aa_f.assign(1, s);
      if (!aa_df.empty()) {
        const auto k = static_cast<Eigen::Index>(aa_df.size());
        Eigen::MatrixXd M(k, k);
        Eigen::VectorXd rhs(k);
        for (Eigen::Index a = 0; a < k; ++a) {
          rhs[a] = (aa_df[static_cast<std::size_t>(a)].array() * s.array()).sum();
          for (Eigen::Index b = 0; b <= a; ++b)
            M(a, b) = M(b, a) =
                (aa_df[static_cast<std::size_t>(a)].array() * aa_df[static_cast<std::size_t>(b)].array()).sum();
        }
        M.diagonal() *= 1 + 1e-10;  // regularised normal equations of min ‖s − ΔF γ‖
        const Eigen::VectorXd gamma = M.ldlt().solve(rhs);
        Eigen::MatrixXd accelerated = g;
        for (Eigen::Index a = 0; a < k; ++a) accelerated -= gamma[a] * aa_dg[static_cast<std::size_t>(a)];
        Eigen::MatrixXd trial = Y;
        fs.scatter(accelerated, trial);
        Eigen::MatrixXd rt = evaluate_residual(trial);
        if (accelerated.allFinite() && rt.norm() < r.norm()) {
          const double move = (accelerated - y).rowwise().norm().maxCoeff() / diagonal;
          Y = std::move(trial);
          r = std::move(rt);
          return move;
        }
        aa_dg.clear();
        aa_df.clear();
      }
    }
    fs.scatter(g, Y);
    r = evaluate_residual(Y);
    return s.rowwise().norm().maxCoeff() / diagonal;
  }

  // the cost of one more iteration (GN: linearisation ≈ an evaluation, a solve and a product per
  // inner step, a line-search evaluation)
  double iteration_cost() const {
    return step == NonlinearStep::GaussNewton ? 2 * cost.evaluation + cost.solve + cost.product
                                              : cost.evaluation + cost.solve;
  }

  void run(const Eigen::Affine3d& T, int max_iterations, double seconds_budget) {
    const auto t0 = Clock::now();
    frame = DeformFrame{};
    if (rigid) {
      for (Eigen::Index i = 0; i < rest.rows(); ++i) current.row(i) = (T * rest.row(i).transpose()).transpose();
      frame.converged = true;
      frame.seconds = since(t0);
      return;
    }
    if (is_linear(o.method)) {
      Eigen::Matrix<double, 4, 3> M;
      M.topRows<3>() = (T.linear() - Eigen::Matrix3d::Identity()).transpose();
      M.row(3) = T.translation().transpose();
      current = rest + phi * M;
      frame.converged = true;
      frame.seconds = since(t0);
      return;
    }
    const double cpu0 = thread_cpu_seconds();
    clock_now = [this, cpu0, t0] { return o.frame_cpu_clock ? thread_cpu_seconds() - cpu0 : since(t0); };
    set_constraints(T);
    Eigen::MatrixXd Y = current;
    last_residual = 0;
    last_eta = 0.5;
    aa_g.clear();  // the map changed with the constraints
    aa_f.clear();
    aa_dg.clear();
    aa_df.clear();
    Eigen::MatrixXd r = evaluate_residual(Y);
    frame.residual_history.push_back(r.norm());
    full_step = true;
    std::function<bool()> out_of_time;
    if (seconds_budget > 0)  // another inner step needs a solve, a product and the line search
      out_of_time = [&] { return clock_now() + 1.25 * (cost.solve + cost.product + cost.evaluation) > seconds_budget; };
    for (int k = 0; k < max_iterations; ++k) {
      if (seconds_budget > 0 && k > 0 && clock_now() + 1.25 * iteration_cost() > seconds_budget) break;  // 25 % margin
      frame.step = iterate(Y, r, out_of_time);
      ++frame.iterations;
      frame.residual_history.push_back(r.norm());
      // converged: a small full step (a small damped step or a failed line search is a stall at
      // a local minimum of ½‖r‖² that is not a solution: reported, not called converged)
      if (frame.stalled) break;
      if (frame.step <= o.tolerance) {
        if (step == NonlinearStep::GaussNewton && !full_step) {
          frame.stalled = true;
          break;
        }
        frame.converged = true;
        break;
      }
    }
    current = Y;
    frame.residual = r.norm();
    frame.seconds = since(t0);
  }
};

Deformer::Deformer(const TriMesh& mesh, std::vector<int> fixed, std::vector<int> handle, DeformOptions options)
    : impl_(std::make_unique<Impl>()) {
  const auto t0 = Clock::now();
  require_compact(mesh, "Deformer");
  validate_deformation_sets(mesh.n_vertices(), fixed, handle);
  Impl& m = *impl_;
  m.o = options;
  if (!(options.tolerance > 0)) throw std::invalid_argument("the deformation tolerance must be positive");
  if (options.iterations_per_frame < 1) throw std::invalid_argument("iterations_per_frame must be at least 1");
  m.fixed = sorted_unique(std::move(fixed));
  m.handle = sorted_unique(std::move(handle));
  m.rest = vertex_positions(mesh);
  m.current = m.rest;
  m.diagonal = std::max(bounding_box_diagonal(mesh), 1e-300);
  const auto n = static_cast<Eigen::Index>(mesh.n_vertices());
  if (m.fixed.empty()) {
    m.rigid = true;
    m.setup_seconds = since(t0);
    return;
  }
  // constrained: F ∪ H, plus every component that holds neither (it stays where it is)
  m.constrained.assign(static_cast<std::size_t>(n), 0);
  for (const int v : m.fixed) m.constrained[static_cast<std::size_t>(v)] = 1;
  for (const int v : m.handle) m.constrained[static_cast<std::size_t>(v)] = 1;
  int ncomp = 0;
  const std::vector<int> comp = vertex_components(mesh, &ncomp);
  std::vector<char> touched(static_cast<std::size_t>(ncomp), 0);
  for (Eigen::Index i = 0; i < n; ++i)
    if (m.constrained[static_cast<std::size_t>(i)])
      touched[static_cast<std::size_t>(comp[static_cast<std::size_t>(i)])] = 1;
  std::vector<char> soft_mask = m.constrained;  // soft: only F ∪ H carry λ
  for (Eigen::Index i = 0; i < n; ++i)
    if (!touched[static_cast<std::size_t>(comp[static_cast<std::size_t>(i)])])
      m.constrained[static_cast<std::size_t>(i)] = 1;

  const Laplacian L = laplacian(mesh);  // cotangent, D = 1/(2A_i)
  const SparseMatrix& Lbar = L.Lbar;
  // The bi-Laplacian L̄DL̄ (= Lᵀ D⁻¹ L) is only ever formed restricted to the unknowns.

  if (is_linear(options.method)) {
    // A = −a L̄ + b L̄DL̄: stretch a = 1, b = 0; bend a = 0, b = 1; combined a = k_s/ℓ², b = k_b
    double a = 0, b = 0;
    if (options.method == DeformMethod::Stretch) {
      a = 1;
    } else if (options.method == DeformMethod::Bend) {
      b = 1;
    } else {
      const double ell = options.combined_length > 0 ? options.combined_length : 0.1 * m.diagonal;
      if (!(options.k_stretch >= 0) || !(options.k_bend >= 0) || !(options.k_stretch + options.k_bend > 0))
        throw std::invalid_argument("k_stretch and k_bend must be non-negative and not both zero");
      a = options.k_stretch / (ell * ell);
      b = options.k_bend;
    }
    auto restricted = [&](const FreeSet& fs) {
      SparseMatrix A(static_cast<Eigen::Index>(fs.free.size()), static_cast<Eigen::Index>(fs.free.size()));
      if (b != 0) A = fs.restricted_bilaplacian(Lbar, b * L.D);
      if (a != 0) A = SparseMatrix(A - a * fs.restrict(Lbar));
      return A;
    };
    auto apply = [&](const Eigen::MatrixXd& Z) {
      const Eigen::MatrixXd LZ = Lbar * Z;
      Eigen::MatrixXd out = -a * LZ;
      if (b != 0) out += b * (Lbar * (L.D.asDiagonal() * LZ));
      return out;
    };
    // E: the affine basis [X_h 1] on the handle rows
    Eigen::MatrixXd E = Eigen::MatrixXd::Zero(n, 4);
    for (const int h : m.handle) {
      E.block<1, 3>(h, 0) = m.rest.row(h);
      E(h, 3) = 1;
    }
    m.phi = Eigen::MatrixXd::Zero(n, 4);
    if (options.constraints == ConstraintMode::Hard) {
      m.fs = FreeSet::from_constrained(n, m.constrained);
      if (!m.fs.free.empty()) {
        m.solver.compute(restricted(m.fs), true);
        m.fs.scatter(m.solver.solve(-m.fs.gather(apply(E))), m.phi);
      }
      for (const int h : m.handle) m.phi.row(h) = E.row(h);  // H follows T exactly
    } else {
      if (!(options.soft_weight > 0)) throw std::invalid_argument("soft_weight must be positive");
      // the soft system lives on every vertex but the components that stay put
      std::vector<char> outside(static_cast<std::size_t>(n), 0);
      for (Eigen::Index i = 0; i < n; ++i)
        outside[static_cast<std::size_t>(i)] =
            m.constrained[static_cast<std::size_t>(i)] && !soft_mask[static_cast<std::size_t>(i)];
      m.fs = FreeSet::from_constrained(n, outside);
      // λ = soft_weight × mean diag(A) over every vertex; diag(L̄DL̄)_i = Σ_k D_k L̄_ki²
      Eigen::VectorXd diag = -a * Lbar.diagonal();
      if (b != 0)
        for (int k = 0; k < Lbar.outerSize(); ++k)
          for (SparseMatrix::InnerIterator it(Lbar, k); it; ++it)
            diag[it.row()] += b * L.D[k] * it.value() * it.value();
      m.soft_lambda = options.soft_weight * diag.mean();
      Eigen::VectorXd sel = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(m.fs.free.size()));
      for (std::size_t k = 0; k < m.fs.free.size(); ++k)
        if (soft_mask[static_cast<std::size_t>(m.fs.free[k])]) sel[static_cast<Eigen::Index>(k)] = m.soft_lambda;
      m.solver.compute(SparseMatrix(restricted(m.fs) + SparseMatrix(sel.asDiagonal())), true);
      // the handle rows of E are the rest positions of H; F rows are zero (they stay)
      m.fs.scatter(m.solver.solve(m.fs.gather(m.soft_lambda * E)), m.phi);
    }
    m.current = m.rest;
    m.setup_seconds = since(t0);
    return;
  }

  // nonlinear methods
  m.Lbar = Lbar;
  m.D = L.D;
  const Eigen::MatrixXd X = m.rest;
  m.beta = symmetric_times(Lbar, X);  // integrated rest Laplacian coordinates (D⁻¹ δ)
  const Eigen::MatrixXd& beta = m.beta;
  m.fs = FreeSet::from_constrained(n, m.constrained);
  double bend_weight = 1;  // Laplacian: eq. 2.83 over all rows, Σ A_i |L X′ − δ̂|² → L̄DL̄
  if (options.method != DeformMethod::Laplacian) {
    if (!(options.lambda2 > 0)) throw std::invalid_argument("lambda2 must be positive");
    const Eigen::VectorXd H = mean_curvature(mesh) / 2.0;  // H_mean (curvature.hpp returns κ1 + κ2)
    const Eigen::VectorXd K = gaussian_curvature(mesh);
    Eigen::VectorXd G = (H.array().square() - K.array()).max(0.0).matrix();
    for (const auto v : mesh.vertices())
      if (mesh.is_boundary(v)) G[v.idx()] = 0;  // no curvature estimate on the boundary
    m.S2 = SparseMatrix(2.0 * weighted_cotan_stiffness(mesh, G));
    m.e_weight = 1;
    m.detail_weight = options.lambda2;
    bend_weight = 1.0 + options.lambda2;  // Q + λ2 L̄DL̄ with Q = L̄DL̄ + 2 S_G
  }
  if (!m.fs.free.empty()) {
    SparseMatrix A = m.fs.restricted_bilaplacian(Lbar, bend_weight * L.D);
    if (m.S2.nonZeros()) A = SparseMatrix(A + m.fs.restrict(m.S2));
    m.solver.compute(A);
  }
  if (options.method == DeformMethod::TotalAlternating) {
    m.shape.emplace(mesh, m.rest, Lbar, beta, options.alternating_scale);
    m.step = NonlinearStep::FixedPoint;
    if (options.anderson_depth < 0) throw std::invalid_argument("anderson_depth must not be negative");
    m.anderson_depth = options.anderson_depth;
  } else {
    m.rot.emplace(mesh, m.rest, beta);
    m.step = options.step == NonlinearStep::Default ? NonlinearStep::GaussNewton : options.step;
  }
  m.setup_seconds = since(t0);
}

Deformer::~Deformer() = default;
Deformer::Deformer(Deformer&&) noexcept = default;
Deformer& Deformer::operator=(Deformer&&) noexcept = default;

const Coordinates& Deformer::drag(const Eigen::Affine3d& T) {
  impl_->run(T, impl_->o.frame_seconds > 0 ? 1000000 : impl_->o.iterations_per_frame, impl_->o.frame_seconds);
  return impl_->current;
}

const Coordinates& Deformer::solve(const Eigen::Affine3d& T, int max_iterations) {
  if (max_iterations < 1) throw std::invalid_argument("max_iterations must be at least 1");
  impl_->run(T, max_iterations, 0);
  return impl_->current;
}

const Coordinates& Deformer::positions() const { return impl_->current; }
const Coordinates& Deformer::rest_positions() const { return impl_->rest; }
const DeformFrame& Deformer::last_frame() const { return impl_->frame; }
double Deformer::setup_seconds() const { return impl_->setup_seconds; }
DeformMethod Deformer::method() const { return impl_->o.method; }
const std::vector<int>& Deformer::fixed() const { return impl_->fixed; }
const std::vector<int>& Deformer::handle() const { return impl_->handle; }
double Deformer::soft_lambda() const { return impl_->soft_lambda; }
const Eigen::MatrixXd& Deformer::handle_basis() const { return impl_->phi; }

double Deformer::residual_norm(const Coordinates& Y) const {
  if (impl_->rigid || is_linear(impl_->o.method)) return 0;
  const Eigen::MatrixXd y = Y;
  return impl_->residual(y, impl_->beta_hat(y)).norm();
}

}  // namespace fires::geometry
