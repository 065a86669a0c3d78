#include "fires/geometry/smoothing/nlsdf.hpp"

#include <array>
#include <cmath>
#include <functional>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>

#include "fires/geometry/curvature.hpp"
#include "fires/geometry/mesh_measures.hpp"
#include "flow_system.hpp"
#include "nlsdf_guided.hpp"

namespace fires::geometry {
namespace {

using Triangles = std::vector<std::array<int, 3>>;

Triangles triangles_of(const TriMesh& mesh) {
  Triangles t;
  t.reserve(mesh.n_faces());
  for (const auto fh : mesh.faces()) {
    std::array<int, 3> f{};
    int k = 0;
    for (const auto vh : mesh.fv_range(fh)) f[k++] = vh.idx();
    t.push_back(f);
  }
  return t;
}

// ∂V/∂x_i = 1/6 Σ_{faces (i,j,k)} x_j × x_k (eq. 1.30 differentiated).
Eigen::MatrixXd volume_gradient(const Triangles& faces, const Eigen::MatrixXd& x) {
  Eigen::MatrixXd g = Eigen::MatrixXd::Zero(x.rows(), 3);
  for (const auto& idx : faces) {
    const Eigen::Vector3d p[3] = {x.row(idx[0]).transpose(), x.row(idx[1]).transpose(), x.row(idx[2]).transpose()};
    for (int c = 0; c < 3; ++c) g.row(idx[c]) += p[(c + 1) % 3].cross(p[(c + 2) % 3]).transpose() / 6.0;
  }
  return g;
}

double volume_of(const Triangles& faces, const Eigen::MatrixXd& x) {
  double v = 0;
  for (const auto& idx : faces) {
    const Eigen::Vector3d a = x.row(idx[0]).transpose(), b = x.row(idx[1]).transpose(), c = x.row(idx[2]).transpose();
    v += a.dot(b.cross(c));
  }
  return v / 6.0;
}

// K∘L̄ with K_ij = exp(−‖Ĥ_i − Ĥ_j‖²/σ) (eq. 2.30) on the off-diagonal, rows summing to zero;
// also returns the row scale s_i = d_i / Σ_j K_ij (mean weight 1 over the ring).
SparseMatrix weighted_lbar(const SparseMatrix& Lbar, const Eigen::MatrixXd& hat, double sigma, bool nonlocal,
                           Eigen::VectorXd& row_scale) {
  const Eigen::Index n = Lbar.rows();
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(Lbar.nonZeros());
  Eigen::VectorXd ksum = Eigen::VectorXd::Zero(n), count = Eigen::VectorXd::Zero(n), diag = Eigen::VectorXd::Zero(n);
  for (int k = 0; k < Lbar.outerSize(); ++k)
    for (SparseMatrix::InnerIterator it(Lbar, k); it; ++it) {
      const auto i = it.row(), j = it.col();
      if (i == j) continue;
      const double K = nonlocal ? std::exp(-(hat.row(i) - hat.row(j)).squaredNorm() / sigma) : 1.0;
      // Eq. 1.16 asks for positive weights; a negative cotangent weight (two obtuse opposite
      // angles) times a non-uniform K can make K∘L̄ indefinite, so it is dropped in L_w.
      const double w = nonlocal ? std::max(it.value(), 0.0) : it.value();
      t.emplace_back(static_cast<int>(i), static_cast<int>(j), K * w);
      diag[i] -= K * w;
      ksum[i] += K;
      count[i] += 1;
    }
  for (Eigen::Index i = 0; i < n; ++i) t.emplace_back(static_cast<int>(i), static_cast<int>(i), diag[i]);
  SparseMatrix w(n, n);
  w.setFromTriplets(t.begin(), t.end());
  row_scale.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) row_scale[i] = ksum[i] > 0 ? count[i] / ksum[i] : 1.0;
  return w;
}

// The guide of the default weights: Taubin's λ|μ filter with MeshLab's "Taubin Smooth" defaults
// (λ = 0.5, μ = −0.53, 10 steps) — mild enough to keep sharp edges visible in its normals,
// strong enough that noise of an edge length no longer dominates them.
constexpr int kGuideSteps = 10;
constexpr double kGuideLambda = 0.5, kGuideMu = -0.53;
// The guided rule's time step on the uniform Laplacian (D = I): the magnitude of Table 2.2's τ.
constexpr double kGuidedTau = 0.15;

}  // namespace

double default_sigma(NlsdfSimilarity similarity) {
  // Guided: exp(−‖n_i − n_j‖²/σ) = e⁻¹ where the guide's normals differ by 12° (2(1 − cos 12°)).
  return similarity == NlsdfSimilarity::Guided ? 2.0 * (1.0 - std::cos(12.0 * M_PI / 180.0)) : 0.6;
}

LaplacianWeights default_laplacian(const NlsdfOptions& options) {
  return options.nonlocal && options.similarity == NlsdfSimilarity::Guided ? LaplacianWeights::Uniform
                                                                           : LaplacianWeights::Cotangent;
}

NlsdfSimilarity parse_nlsdf_similarity(const std::string& name) {
  if (name == "guided") return NlsdfSimilarity::Guided;
  if (name == "thesis") return NlsdfSimilarity::Thesis;
  throw std::invalid_argument("unknown NL-SDF weights '" + name + "' (use guided or thesis)");
}

const char* to_string(NlsdfSimilarity similarity) {
  return similarity == NlsdfSimilarity::Guided ? "guided" : "thesis";
}

SmoothingReport nonlocal_surface_diffusion_flow(TriMesh& mesh, const NlsdfOptions& o) {
  const char* who = o.nonlocal ? "NL-SDF" : "SDF";
  detail::require_steps(who, o.iterations, o.tau.value_or(0));  // no tau: chosen by the flow
  if (!(o.sigma >= 0) || !std::isfinite(o.sigma))
    throw std::invalid_argument(std::string(who) + ": sigma must be positive (or 0 for the default)");
  const bool guided = o.nonlocal && o.similarity == NlsdfSimilarity::Guided;
  if (guided && o.update_weights)
    throw std::invalid_argument(std::string(who) +
                                ": update_weights re-computes the thesis's curvature weights; the guided weights come "
                                "from the input once");
  const double sigma = o.sigma > 0 ? o.sigma : default_sigma(o.similarity);
  if (!(o.lambda >= 0) || !std::isfinite(o.lambda))
    throw std::invalid_argument(std::string(who) + ": lambda must be non-negative");
  require_compact(mesh, who);
  detail::Stopwatch clock;
  SmoothingReport rep;
  rep.method = o.nonlocal ? "nlsdf" : "sdf";
  const std::size_t n = mesh.n_vertices();
  std::vector<int> fixed = detail::fixed_vertices(mesh, o.fix_boundary);
  const Eigen::MatrixXd x0 = vertex_positions(mesh);
  const Laplacian L = laplacian(mesh, {o.weights.value_or(default_laplacian(o)), o.normalization});
  double tau = o.tau.value_or(0);
  if (!o.tau && guided) {
    // Eq. 1.45's max‖δ_i‖ is set by the single most irregular vertex; on the uniform Laplacian
    // it gave the noisy horse τ = 0.031 (a third of the other meshes'), and 7.7° for 4.9°.
    tau = kGuidedTau;
    rep.tau_auto = true;
    rep.notes.push_back("tau 0.15: the guided rule's time step (eq. 1.45: tau 0, or --tau auto)");
  } else if (tau == 0) {
    tau = geometric_time_step(mesh, L, fixed);
    rep.tau_auto = true;
  }

  // STEP 1: diffuse the curvature normals (or their normal components).
  const Coordinates normals = vertex_normals(mesh);
  Eigen::MatrixXd h = L.apply(x0);  // H⃗⁰ (δ-coordinates of eq. 1.16)
  if (o.scalar) h = h.cwiseProduct(normals).rowwise().sum().eval();
  // Similarity field of eq. 2.30: the scalar mean curvature H_i = H⃗_i·N_i (2.30 writes the
  // scalar H(X_i)), "normalised to one" by its largest magnitude.
  auto normalised = [&](const Eigen::MatrixXd& field) {
    Eigen::VectorXd hs = field.cols() == 3 ? Eigen::VectorXd(field.cwiseProduct(normals).rowwise().sum())
                                           : Eigen::VectorXd(field.col(0));
    const double m = hs.cwiseAbs().maxCoeff();
    if (m > 0) hs /= m;
    return Eigen::MatrixXd(hs);
  };
  LinearSolver step1_solver;                 // thesis weights: its ordering and symbolic analysis are reused by step 2
  std::optional<detail::VertexRings> rings;  // guided weights: the one-rings, used by both steps
  if (guided) {
    // The default rule (nlsdf.hpp; docs/thesis-readings.md, "Smoothing"): W_ij from the normals
    // of a Taubin-smoothed guide, on graph weights w_ij = ρ in L_w (eq. 2.27), ρ = mean diagonal
    // of L̄ / mean degree: 1 for the rule's uniform L̄, and for another L̄ τ keeps its meaning.
    std::vector<char> fixed_mask(n, 0);
    for (int i : fixed) fixed_mask[i] = 1;
    rings = detail::vertex_rings(mesh);
    const Eigen::MatrixXd guide = detail::taubin_smoothed(*rings, x0, fixed_mask, kGuideSteps, kGuideLambda, kGuideMu);
    const double rho = -L.Lbar.diagonal().sum() / std::max<double>(1.0, static_cast<double>(rings->nbr.size()));
    const Eigen::MatrixXd gnormals = detail::vertex_normals_at(mesh, guide);
    const detail::GuidedStep1 step1(*rings, gnormals, fixed_mask, sigma, tau * rho, L.D);
    int step1_iterations = 0;
    try {
      std::unique_ptr<detail::ConstrainedSystem> asked;  // a solver kind the caller chose
      if (o.step1_solver.kind != SolverKind::Auto)
        asked = std::make_unique<detail::ConstrainedSystem>(step1.matrix(), fixed, true, o.step1_solver);
      const int max_it = o.step1_solver.max_iterations > 0 ? o.step1_solver.max_iterations : 1000;
      for (int it = 0; it < o.iterations; ++it) {
        const Eigen::MatrixXd b = step1.mass().asDiagonal() * h;  // eq. 2.29, symmetric form
        int used = 0;
        if (asked) {
          h = asked->solve(b, h);
          used = asked->solver().last_iterations();
          rep.solver = asked->solver().kind();
        } else {
          used = step1.solve(b, h, fixed_mask, o.step1_solver.tolerance, max_it);
          rep.solver = SolverKind::JacobiCG;
        }
        rep.max_solver_iterations = std::max(rep.max_solver_iterations, used);
        step1_iterations = std::max(step1_iterations, used);
        if (o.progress) o.progress(it + 1, o.iterations + 1);
      }
      if (!asked)
        rep.notes.push_back("step 1: Jacobi-preconditioned CG, at most " + std::to_string(step1_iterations) +
                            " iterations per step");
    } catch (const SolverError& e) {
      throw SolverError(std::string(who) + " step 1: " + e.what());
    }
  } else {
    Eigen::VectorXd scale;
    SparseMatrix lw = weighted_lbar(L.symmetric ? L.Lbar : L.symmetric_part(), normalised(h), sigma, o.nonlocal, scale);
    if (!L.symmetric)
      rep.notes.push_back("mean-value weights are not symmetric: step 1 uses the symmetric part of L-bar");
    auto make_step1 = [&](const SparseMatrix& lwbar, const Eigen::VectorXd& s) {
      const Eigen::VectorXd dw = L.D.cwiseProduct(s);
      SparseMatrix A = -tau * lwbar;
      A += SparseMatrix(dw.cwiseInverse().asDiagonal());
      return std::make_pair(std::make_unique<detail::ConstrainedSystem>(A, fixed, true, o.step1_solver),
                            Eigen::VectorXd(dw.cwiseInverse()));
    };
    try {
      auto [system, dinv] = make_step1(lw, scale);
      for (int it = 0; it < o.iterations; ++it) {
        if (o.update_weights && it > 0 && o.nonlocal) {
          lw = weighted_lbar(L.symmetric ? L.Lbar : L.symmetric_part(), normalised(h), sigma, true, scale);
          std::tie(system, dinv) = make_step1(lw, scale);
        }
        h = system->solve(dinv.asDiagonal() * h, h);  // eq. 2.29
        rep.max_solver_iterations = std::max(rep.max_solver_iterations, system->solver().last_iterations());
        rep.solver = system->solver().kind();
        if (o.progress) o.progress(it + 1, o.iterations + 1);
      }
      step1_solver = std::move(system->solver());
    } catch (const SolverError& e) {
      throw SolverError(std::string(who) + " step 1: " + e.what());
    }
  }
  const double step1_seconds = clock.seconds();
  Eigen::MatrixXd target = h;
  if (o.scalar) {
    target.resize(n, 3);
    for (std::size_t i = 0; i < n; ++i) target.row(i) = h(i, 0) * normals.row(i);
  }

  // STEP 2: min ‖L_r X − H⃗_r‖² + λ‖X − X₀‖², rows r = the free vertices.
  if (o.lambda == 0 && fixed.empty()) {
    fixed.push_back(0);  // λ = 0: LᵀL is singular (constants); fix one vertex (§2.1.5)
    rep.notes.push_back("lambda = 0: vertex 0 fixed to make step 2 uniquely solvable");
  }
  std::vector<char> is_fixed(n, 0);
  for (int i : fixed) is_fixed[i] = 1;
  std::vector<int> free_idx, row_of(n, -1);
  for (std::size_t i = 0; i < n; ++i)
    if (!is_fixed[i]) {
      row_of[i] = static_cast<int>(free_idx.size());
      free_idx.push_back(static_cast<int>(i));
    }
  const Eigen::Index nf = static_cast<Eigen::Index>(free_idx.size());
  // With D = I and symmetric weights the rows of the free vertices restricted to them form a
  // symmetric negative definite L̄_ff, and the normal matrix is L̄_ff² + λI: solved without
  // forming it (SquaredLaplacianSolver). Otherwise the normal equations are assembled and
  // factorised.
  const bool squared_path = L.symmetric && L.D.isOnes() && o.step2_solver.kind == SolverKind::Auto;
  // The guided rule's uniform Laplacian (eq. 1.20) keeps L̄_ff² + λI well conditioned whatever
  // the triangles: conjugate gradient on the rings, no factorisation (nlsdf_guided.hpp).
  const bool graph_cg = squared_path && rings && L.weights == LaplacianWeights::Uniform && o.lambda > 0;
  std::function<Eigen::MatrixXd(const Eigen::MatrixXd&)> solve_homogeneous;  // A⁻¹ g, fixed rows 0
  std::unique_ptr<SquaredLaplacianSolver> squared;
  std::unique_ptr<detail::ConstrainedSystem> general;
  auto gather = [&](const Eigen::MatrixXd& full) {
    Eigen::MatrixXd out(nf, full.cols());
    for (Eigen::Index k = 0; k < nf; ++k) out.row(k) = full.row(free_idx[k]);
    return out;
  };
  auto scatter = [&](const Eigen::MatrixXd& part, const Eigen::MatrixXd& base) {
    Eigen::MatrixXd out = base;
    for (Eigen::Index k = 0; k < nf; ++k) out.row(free_idx[k]) = part.row(k);
    return out;
  };
  Eigen::MatrixXd x;
  try {
    if (graph_cg) {
      // c = H⃗ − L̄ x_c on the free rows (x_c: X₀ on the fixed rows, 0 elsewhere), then the
      // normal equations' right-hand side L̄_ff c + λX₀.
      Eigen::MatrixXd xc = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(n), 3);
      for (int i : fixed) xc.row(i) = x0.row(i);
      Eigen::MatrixXd c = target - L.Lbar * xc;
      for (int i : fixed) c.row(i).setZero();
      const Eigen::MatrixXd rhs = L.Lbar * c + o.lambda * x0;
      const int max_it = o.step2_solver.max_iterations > 0 ? o.step2_solver.max_iterations : 10000;
      x = x0;
      const int its =
          detail::solve_squared_graph_laplacian(*rings, is_fixed, o.lambda, rhs, x, o.step2_solver.tolerance, max_it);
      rep.max_solver_iterations = std::max(rep.max_solver_iterations, its);
      rep.notes.push_back("step 2: Jacobi-preconditioned CG on the squared uniform Laplacian, " + std::to_string(its) +
                          " iterations");
      // The volume correction needs a direction only (the constraint is then met exactly along
      // it); 1e-3 makes it A⁻¹∇V to three digits, the smallest correction in A's norm.
      solve_homogeneous = [&, max_it](const Eigen::MatrixXd& g) {
        Eigen::MatrixXd y = Eigen::MatrixXd::Zero(g.rows(), g.cols());
        detail::solve_squared_graph_laplacian(*rings, is_fixed, o.lambda, g, y, 1e-3, max_it);
        return y;
      };
    } else if (squared_path) {
      std::vector<Eigen::Triplet<double>> tff, tfc;
      for (int k = 0; k < L.Lbar.outerSize(); ++k)
        for (SparseMatrix::InnerIterator it(L.Lbar, k); it; ++it) {
          const int r = row_of[it.row()];
          if (r < 0) continue;
          const int c = row_of[it.col()];
          if (c >= 0)
            tff.emplace_back(r, c, it.value());
          else
            tfc.emplace_back(r, static_cast<int>(it.col()), it.value());
        }
      SparseMatrix Lff(nf, nf), Lfc(nf, static_cast<Eigen::Index>(n));
      Lff.setFromTriplets(tff.begin(), tff.end());
      Lfc.setFromTriplets(tfc.begin(), tfc.end());  // columns: full indices of the fixed vertices
      // √λI − L̄_ff has the sparsity pattern of the step-1 matrix whenever the same vertices are
      // free (always, unless λ = 0 fixed an extra vertex): step 1's Cholesky is refactorised
      // numerically, its ordering and symbolic analysis kept.
      squared = std::make_unique<SquaredLaplacianSolver>(Lff, o.lambda, std::move(step1_solver), o.step2_solver);
      if (squared->shifted_solver().pattern_reuses() > 0)
        rep.notes.push_back("step 2 reused the ordering and symbolic factorisation of step 1");
      const Eigen::MatrixXd c = gather(target) - Lfc * x0;
      const Eigen::MatrixXd rhs = Lff * c + o.lambda * gather(x0);
      const Eigen::MatrixXd guess = gather(x0);
      x = scatter(squared->solve(rhs, &guess), x0);
      rep.max_solver_iterations = std::max(rep.max_solver_iterations, squared->last_iterations());
      // The volume correction only needs a good direction (the constraint itself is then met
      // exactly along it): the preconditioner, within a factor 2 of A⁻¹, saves a full solve.
      solve_homogeneous = [&](const Eigen::MatrixXd& g) {
        return scatter(squared->approximate_solve(gather(g)),
                       Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(n), g.cols()));
      };
    } else {
      std::vector<Eigen::Triplet<double>> t;
      const SparseMatrix Lm = L.matrix();
      for (int k = 0; k < Lm.outerSize(); ++k)
        for (SparseMatrix::InnerIterator it(Lm, k); it; ++it)
          if (row_of[it.row()] >= 0) t.emplace_back(row_of[it.row()], static_cast<int>(it.col()), it.value());
      SparseMatrix Lr(nf, static_cast<Eigen::Index>(n));
      Lr.setFromTriplets(t.begin(), t.end());
      SparseMatrix A2 = SparseMatrix(Lr.transpose() * Lr);
      if (o.lambda > 0) {
        SparseMatrix I(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
        I.setIdentity();
        A2 += o.lambda * I;
      }
      const Eigen::MatrixXd b2 = Lr.transpose() * gather(target) + o.lambda * x0;
      general = std::make_unique<detail::ConstrainedSystem>(A2, fixed, true, o.step2_solver);
      x = general->solve(b2, x0);
      rep.max_solver_iterations = std::max(rep.max_solver_iterations, general->solver().last_iterations());
      solve_homogeneous = [&](const Eigen::MatrixXd& g) { return general->solve_homogeneous(g); };
    }
    const bool closed = boundary_vertices(mesh).empty();
    if (o.preserve_volume && closed) {
      // Lagrange multiplier on V(X) = V(X₀), Newton on the linearised constraint.
      const Triangles faces = triangles_of(mesh);
      const double v0 = volume_of(faces, x0);
      // The multiplier moves the unconstrained optimum x* along y = A⁻¹∇V(x*) (one solve with
      // the same solver); V(x* − μy) is a cubic in μ, solved by scalar Newton steps.
      const Eigen::MatrixXd x_free = x;
      const Eigen::MatrixXd y = solve_homogeneous(volume_gradient(faces, x_free));  // fixed rows stay 0
      double mu = 0;
      for (int newton = 0; newton < 20; ++newton) {
        const Eigen::MatrixXd xm = x_free - mu * y;
        const double phi = volume_of(faces, xm) - v0;
        if (std::abs(phi) <= 1e-14 * std::abs(v0)) break;
        const double dphi = -(volume_gradient(faces, xm).array() * y.array()).sum();
        if (!(std::abs(dphi) > 0)) break;
        mu -= phi / dphi;
      }
      x = x_free - mu * y;
      std::ostringstream s;
      s << "volume kept by a Lagrange multiplier: relative change " << (volume_of(faces, x) - v0) / std::abs(v0);
      rep.notes.push_back(s.str());
    }
  } catch (const SolverError& e) {
    throw SolverError(std::string(who) + " step 2: " + e.what());
  }
  if (o.progress) o.progress(o.iterations + 1, o.iterations + 1);
  {
    std::ostringstream s;
    s << "step 1 " << step1_seconds << " s, step 2 " << clock.seconds() - step1_seconds << " s";
    rep.notes.push_back(s.str());
  }
  set_vertex_positions(mesh, x);
  rep.tau = tau;
  rep.iterations = o.iterations;
  rep.seconds = clock.seconds();
  return rep;
}

}  // namespace fires::geometry
