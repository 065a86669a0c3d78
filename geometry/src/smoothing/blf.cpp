#include "fires/geometry/smoothing/blf.hpp"

#include <cmath>
#include <stdexcept>

#include "flow_system.hpp"

namespace fires::geometry {

SmoothingReport bilaplacian_flow(TriMesh& mesh, const BlfOptions& o) {
  detail::require_steps("bi-Laplacian flow", o.iterations, o.tau);
  require_compact(mesh, "bi-Laplacian flow");
  detail::Stopwatch clock;
  SmoothingReport rep;
  rep.method = "blf";
  const TriMesh original = mesh;
  const std::vector<int> fixed = detail::fixed_vertices(mesh, o.fix_boundary);
  Eigen::MatrixXd x = vertex_positions(mesh);
  Laplacian L = laplacian(mesh, {o.weights, o.normalization});
  if (!L.symmetric)
    rep.notes.push_back("mean-value weights are not symmetric: eq. 2.8 uses the symmetric part of L-bar");
  double tau = o.tau;
  if (tau == 0) {
    tau = geometric_time_step(mesh, L, fixed);
    rep.tau_auto = true;
  }
  auto make_system = [&](const Laplacian& lap) {
    const SparseMatrix Ls = lap.symmetric_part();
    SparseMatrix A = tau * SparseMatrix(Ls * lap.D.asDiagonal() * Ls);  // eq. 2.8
    A += SparseMatrix(lap.D.cwiseInverse().asDiagonal());
    return detail::ConstrainedSystem(A, fixed, true, o.solver);
  };
  // D = I, symmetric weights, nothing fixed: (I + τ L̄²) X = X^n is τ(L̄² + I/τ) X = X^n.
  // With CHOLMOD, factorising the 2-ring matrix once beats the preconditioned CG over many
  // steps (tools/bench/solver_bench.sh); without it, Eigen's LDLT of L̄² is slower than CG.
  const bool squared_path = fixed.empty() && L.symmetric && L.D.isOnes() && !o.update_laplacian &&
                            o.solver.kind == SolverKind::Auto && !cholmod_available();
  if (squared_path) {
    try {
      SquaredLaplacianSolver sq(L.Lbar, 1.0 / tau, o.solver);
      for (int it = 0; it < o.iterations; ++it) {
        x = sq.solve(x / tau, &x);
        rep.max_solver_iterations = std::max(rep.max_solver_iterations, sq.last_iterations());
        if (o.progress) o.progress(it + 1, o.iterations);
      }
    } catch (...) {
      mesh = original;
      throw;
    }
    rep.solver = cholmod_available() ? SolverKind::Cholmod : SolverKind::SimplicialLDLT;
    rep.notes.push_back("solved as tau (L^2 + I/tau) X = X^n by CG preconditioned with (I/sqrt(tau) - L)^-2");
    set_vertex_positions(mesh, x);
    rep.tau = tau;
    rep.iterations = o.iterations;
    rep.seconds = clock.seconds();
    return rep;
  }
  try {
    auto system = std::make_unique<detail::ConstrainedSystem>(make_system(L));
    for (int it = 0; it < o.iterations; ++it) {
      if (o.update_laplacian && it > 0) {
        set_vertex_positions(mesh, x);
        L = laplacian(mesh, {o.weights, o.normalization});
        system = std::make_unique<detail::ConstrainedSystem>(make_system(L));
      }
      x = system->solve(L.D.cwiseInverse().asDiagonal() * x, x);
      rep.max_solver_iterations = std::max(rep.max_solver_iterations, system->solver().last_iterations());
      rep.solver = system->solver().kind();
      if (o.progress) o.progress(it + 1, o.iterations);
    }
  } catch (...) {
    mesh = original;
    throw;
  }
  set_vertex_positions(mesh, x);
  rep.tau = tau;
  rep.iterations = o.iterations;
  rep.seconds = clock.seconds();
  return rep;
}

}  // namespace fires::geometry
