#include "fires/geometry/smoothing/mcf.hpp"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "flow_system.hpp"

namespace fires::geometry {

SmoothingReport mean_curvature_flow(TriMesh& mesh, const McfOptions& o) {
  detail::require_steps("mean curvature flow", o.iterations, o.tau);
  require_compact(mesh, "mean curvature flow");
  detail::Stopwatch clock;
  SmoothingReport rep;
  rep.method = o.explicit_scheme ? "mcf-explicit" : "mcf";
  const std::vector<int> fixed = detail::fixed_vertices(mesh, o.fix_boundary);
  std::vector<char> is_fixed(mesh.n_vertices(), 0);
  for (int i : fixed) is_fixed[i] = 1;
  Eigen::MatrixXd x = vertex_positions(mesh);

  if (o.explicit_scheme) {
    // eq. 2.3 with the geometric Laplacian.
    Laplacian L = laplacian(mesh, {o.weights, LaplacianNormalization::Geometric});
    const double rho = spectral_radius_estimate(L.matrix());
    const double stable = rho > 0 ? 2.0 / rho : std::numeric_limits<double>::infinity();
    double tau = o.tau;
    // Eq. 1.44 bounds τ for a Laplacian in 1/length² (cotangent or scaled umbrella with their
    // geometric D); the uniform (dimensionless) and mean-value (1/length) operators have no
    // such bound, so they use half the stability limit, 1/ρ(L).
    const bool inverse_area_units =
        o.weights == LaplacianWeights::Cotangent || o.weights == LaplacianWeights::ScaledUmbrella;
    if (tau == 0 && !inverse_area_units) {
      tau = 0.5 * stable;
      rep.tau_auto = true;
      rep.notes.push_back(std::string("eq. 1.44 does not apply to the ") + to_string(o.weights) +
                          " Laplacian (not in 1/length^2): tau = 1/rho(L), half the stability limit");
    } else if (tau == 0) {
      tau = std::min(explicit_time_step_bound(mesh), 0.9 * stable);
      rep.tau_auto = true;
      if (explicit_time_step_bound(mesh) > 0.9 * stable) {
        std::ostringstream s;
        s << "eq. 1.44 gives tau " << explicit_time_step_bound(mesh)
          << ", above the stability limit 2/rho(L) = " << stable << "; used 0.9 of the limit";
        rep.notes.push_back(s.str());
      }
    } else if (tau > stable) {
      std::ostringstream s;
      s << "mean curvature flow: explicit tau " << tau << " exceeds the stability limit 2/rho(L) = " << stable;
      throw std::invalid_argument(s.str());
    }
    if (!(tau > 0))
      throw std::invalid_argument(
          "mean curvature flow: the mesh has a zero-length edge, so eq. 1.44 gives tau = 0; give tau explicitly");
    for (int it = 0; it < o.iterations; ++it) {
      if (o.update_laplacian && it > 0) L = laplacian(mesh, {o.weights, LaplacianNormalization::Geometric});
      Eigen::MatrixXd step = tau * L.apply(x);
      for (int i : fixed) step.row(i).setZero();
      x += step;
      if (!x.allFinite()) throw SolverError("explicit mean curvature flow diverged (non-finite positions)");
      if (o.update_laplacian) set_vertex_positions(mesh, x);
      if (o.progress) o.progress(it + 1, o.iterations);
    }
    set_vertex_positions(mesh, x);
    rep.tau = tau;
    rep.iterations = o.iterations;
    rep.seconds = clock.seconds();
    return rep;
  }

  // eq. 2.4, implicit, unit-normalised L.
  const TriMesh original = mesh;
  Laplacian L = laplacian(mesh, {o.weights, o.normalization});
  double tau = o.tau;
  if (tau == 0) {
    tau = geometric_time_step(mesh, L, fixed);
    rep.tau_auto = true;
  }
  auto make_system = [&](const Laplacian& lap) {
    if (lap.symmetric) {
      // (D⁻¹ − τ L̄) X = D⁻¹ X^n. Auto: Jacobi CG, warm-started from X^n — measured faster than
      // a CHOLMOD factorisation on igea (tools/bench/solver_bench.sh).
      SparseMatrix A = -tau * lap.Lbar;
      A += SparseMatrix(lap.D.cwiseInverse().asDiagonal());
      SolverOptions so = o.solver;
      if (so.kind == SolverKind::Auto) so.kind = SolverKind::JacobiCG;
      return detail::ConstrainedSystem(A, fixed, true, so);
    }
    SparseMatrix A = -tau * lap.matrix();
    SparseMatrix I(A.rows(), A.cols());
    I.setIdentity();
    A += I;
    SolverOptions so = o.solver;
    if (so.kind == SolverKind::Auto) so.kind = SolverKind::SparseLU;
    return detail::ConstrainedSystem(A, fixed, false, so);
  };
  try {
    auto system = std::make_unique<detail::ConstrainedSystem>(make_system(L));
    for (int it = 0; it < o.iterations; ++it) {
      if (o.update_laplacian && it > 0) {
        set_vertex_positions(mesh, x);
        L = laplacian(mesh, {o.weights, o.normalization});
        system = std::make_unique<detail::ConstrainedSystem>(make_system(L));
      }
      const Eigen::MatrixXd rhs = L.symmetric ? Eigen::MatrixXd(L.D.cwiseInverse().asDiagonal() * x) : x;
      x = system->solve(rhs, x);
      rep.max_solver_iterations = std::max(rep.max_solver_iterations, system->solver().last_iterations());
      rep.solver = system->solver().kind();
      if (o.progress) o.progress(it + 1, o.iterations);
    }
  } catch (...) {
    mesh = original;
    throw;
  }
  if (!L.symmetric)
    rep.notes.push_back("mean-value weights are not symmetric: solved (I - tau L) X = X^n with sparse LU");
  set_vertex_positions(mesh, x);
  rep.tau = tau;
  rep.iterations = o.iterations;
  rep.seconds = clock.seconds();
  return rep;
}

}  // namespace fires::geometry
