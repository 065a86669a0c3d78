// Linear solvers (§1.6): every kind agrees with a dense solve on the flow systems, shares one
// factorisation across x/y/z, and turns failure into SolverError. Also LSQR and the
// squared-Laplacian solver, the noise of eq. 2.36 and the comparison metrics.
#include <doctest/doctest.h>

#include <Eigen/Dense>
#include <cmath>

#include "fires/geometry/closest_point.hpp"
#include "fires/geometry/coordinates.hpp"
#include "fires/geometry/curvature.hpp"
#include "fires/geometry/laplacian.hpp"
#include "fires/geometry/mesh_measures.hpp"
#include "fires/geometry/metrics.hpp"
#include "fires/geometry/noise.hpp"
#include "fires/geometry/primitives.hpp"
#include "fires/geometry/solvers.hpp"

using namespace fires::geometry;

namespace {

SparseMatrix identity(Eigen::Index n) {
  SparseMatrix I(n, n);
  I.setIdentity();
  return I;
}

// (I − τ L̄): the implicit MCF system with D = I, SPD.
SparseMatrix mcf_system(const TriMesh& m, double tau) {
  const Laplacian L = laplacian(m, {LaplacianWeights::Cotangent, LaplacianNormalization::Identity});
  return SparseMatrix(identity(L.size()) - tau * L.Lbar);
}

}  // namespace

TEST_CASE("every solver kind solves the SPD flow system like a dense solve, three columns at once") {
  TriMesh sphere = make_icosphere(3);
  add_noise(sphere, {0.3, 0.3, 2});
  const SparseMatrix A = mcf_system(sphere, 0.2);
  const Eigen::MatrixXd B = vertex_positions(sphere);
  const Eigen::MatrixXd exact = Eigen::MatrixXd(A).ldlt().solve(B);
  std::vector<SolverKind> kinds = {SolverKind::Auto,     SolverKind::SimplicialLDLT, SolverKind::PCG,
                                   SolverKind::JacobiCG, SolverKind::BiCGSTAB,       SolverKind::SparseLU};
  if (cholmod_available()) kinds.push_back(SolverKind::Cholmod);
  for (SolverKind k : kinds) {
    const std::string name = to_string(k);
    CAPTURE(name);
    LinearSolver s({k});
    s.compute(A, true);
    const Eigen::MatrixXd X = s.solve(B);
    CHECK(s.last_residual() <= 1e-6);
    CHECK((X - exact).norm() <= 1e-5 * exact.norm());
    // A second right-hand side reuses the same factorisation / preconditioner.
    const Eigen::MatrixXd X2 = s.solve(2.0 * B);
    CHECK((X2 - 2.0 * exact).norm() <= 1e-5 * exact.norm());
  }
}

TEST_CASE("nonsymmetric systems (mean-value weights) by BiCGSTAB and LU") {
  TriMesh sphere = make_icosphere(3);
  add_noise(sphere, {0.3, 0.3, 2});
  const Laplacian L = laplacian(sphere, {LaplacianWeights::MeanValue, LaplacianNormalization::Unit});
  REQUIRE_FALSE(L.symmetric);
  const SparseMatrix A = SparseMatrix(identity(L.size()) - 0.5 * L.matrix());
  const Eigen::MatrixXd B = vertex_positions(sphere);
  const Eigen::MatrixXd exact = Eigen::MatrixXd(A).partialPivLu().solve(B);
  for (SolverKind k : {SolverKind::BiCGSTAB, SolverKind::SparseLU, SolverKind::Auto}) {
    LinearSolver s({k});
    s.compute(A, false);
    CHECK((s.solve(B) - exact).norm() <= 1e-5 * exact.norm());
  }
  LinearSolver cholesky({SolverKind::SimplicialLDLT});
  CHECK_THROWS_AS(cholesky.compute(A, false), std::invalid_argument);  // SPD-only kind
}

TEST_CASE("solver failures are errors, not garbage") {
  const TriMesh sphere = make_icosphere(2);
  const Laplacian L = laplacian(sphere, {LaplacianWeights::Cotangent, LaplacianNormalization::Identity});
  const SparseMatrix indefinite = SparseMatrix(L.Lbar + 0.5 * identity(L.size()));  // eigenvalues of both signs
  std::vector<SolverKind> cholesky = {SolverKind::SimplicialLDLT};
  if (cholmod_available()) cholesky.push_back(SolverKind::Cholmod);
  for (SolverKind k : cholesky) {  // Cholesky detects the missing definiteness
    const std::string name = to_string(k);
    CAPTURE(name);
    LinearSolver s({k});
    CHECK_THROWS_WITH_AS(s.compute(indefinite, true), doctest::Contains("positive definite"), SolverError);
  }
  for (SolverKind k : {SolverKind::PCG, SolverKind::JacobiCG}) {
    // CG may or may not converge on an indefinite matrix; it must either fail or really solve it.
    const std::string name = to_string(k);
    CAPTURE(name);
    LinearSolver s({k});
    try {
      s.compute(indefinite, true);
      const Eigen::MatrixXd B = Eigen::MatrixXd::Ones(L.size(), 3);
      const Eigen::MatrixXd X = s.solve(B);
      CHECK((indefinite * X - B).norm() <= 1e-5 * B.norm());
    } catch (const SolverError&) {
      CHECK(true);
    }
  }
  // The singular L̄ itself (constants in the kernel) cannot be LU-factorised.
  LinearSolver lu({SolverKind::SparseLU});
  bool lu_failed = false;
  try {
    lu.compute(L.Lbar, false);
    (void)lu.solve(Eigen::MatrixXd::Ones(L.size(), 1));  // constants are not in the range of L̄
  } catch (const SolverError&) {
    lu_failed = true;
  }
  CHECK(lu_failed);
  // An iteration budget too small for the tolerance.
  LinearSolver starved({SolverKind::JacobiCG, 1e-14, 2});
  starved.compute(mcf_system(sphere, 5.0), true);
  CHECK_THROWS_WITH_AS(starved.solve(vertex_positions(sphere)), doctest::Contains("did not converge"), SolverError);
  LinearSolver unused;
  CHECK_THROWS_AS(unused.solve(Eigen::MatrixXd::Ones(3, 1)), std::logic_error);
}

TEST_CASE("LSQR solves damped least squares like the normal equations") {
  TriMesh sphere = make_icosphere(2);
  add_noise(sphere, {0.2, 0.2, 4});
  const Laplacian L = laplacian(sphere, {LaplacianWeights::Cotangent, LaplacianNormalization::Unit});
  // A tall matrix: the Laplacian stacked on a few rows of the identity.
  SparseMatrix A(L.size() + 5, L.size());
  {
    std::vector<Eigen::Triplet<double>> t;
    const SparseMatrix M = L.matrix();
    for (int k = 0; k < M.outerSize(); ++k)
      for (SparseMatrix::InnerIterator it(M, k); it; ++it)
        t.emplace_back(static_cast<int>(it.row()), static_cast<int>(it.col()), it.value());
    for (int i = 0; i < 5; ++i) t.emplace_back(static_cast<int>(L.size()) + i, 7 * i, 1.0);
    A.setFromTriplets(t.begin(), t.end());
  }
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(A.rows(), 2);
  B.topRows(L.size()) = L.apply(vertex_positions(sphere)).leftCols(2);
  B.bottomRows(5).setOnes();
  for (double damp : {0.0, 0.7}) {
    CAPTURE(damp);
    const Eigen::MatrixXd dense = Eigen::MatrixXd(A);
    const Eigen::MatrixXd normal =
        dense.transpose() * dense + damp * damp * Eigen::MatrixXd::Identity(A.cols(), A.cols());
    const Eigen::MatrixXd exact = normal.ldlt().solve(dense.transpose() * B);
    const LsqrResult r = lsqr(A, B, damp, 1e-10);
    CHECK((r.x - exact).norm() <= 1e-6 * exact.norm());
    CHECK(r.iterations > 0);
  }
  CHECK_THROWS_AS(lsqr(A, B, 0.0, 1e-14, 2), SolverError);
}

TEST_CASE("the squared-Laplacian solver: (L̄² + λI) X = B in a few iterations") {
  TriMesh sphere = make_icosphere(3);
  add_noise(sphere, {0.4, 0.4, 9});
  const Laplacian L = laplacian(sphere, {LaplacianWeights::Cotangent, LaplacianNormalization::Identity});
  const Eigen::MatrixXd B = vertex_positions(sphere);
  for (double lambda : {0.5, 5.0, 0.01}) {
    CAPTURE(lambda);
    const SparseMatrix M = SparseMatrix(L.Lbar * L.Lbar) + lambda * identity(L.size());
    const Eigen::MatrixXd exact = Eigen::MatrixXd(M).ldlt().solve(B);
    SquaredLaplacianSolver s(L.Lbar, lambda);
    const Eigen::MatrixXd X = s.solve(B);
    CHECK((X - exact).norm() <= 1e-5 * exact.norm());
    CHECK(s.last_iterations() <= 15);  // preconditioned spectrum in [1/2, 1]
  }
  CHECK_THROWS_AS(SquaredLaplacianSolver(L.Lbar, -1.0), std::invalid_argument);
  CHECK_THROWS_AS(SquaredLaplacianSolver(L.Lbar, 0.0), SolverError);  // λ = 0 needs a definite L̄
}

TEST_CASE("compute_same_pattern refactorises a direct solver numerically and falls back otherwise") {
  TriMesh sphere = make_icosphere(3);
  add_noise(sphere, {0.3, 0.3, 5});
  const Laplacian L = laplacian(sphere, {LaplacianWeights::Cotangent, LaplacianNormalization::Identity});
  const Eigen::MatrixXd B = vertex_positions(sphere);
  const SparseMatrix A1 = mcf_system(sphere, 0.2);
  // Same pattern, other values: the shifted Laplacian of step 2 (√λI − L̄).
  const SparseMatrix A2 = SparseMatrix(std::sqrt(0.5) * identity(L.size()) - L.Lbar);
  const Eigen::MatrixXd exact2 = Eigen::MatrixXd(A2).ldlt().solve(B);
  std::vector<SolverKind> direct = {SolverKind::SimplicialLDLT};
  if (cholmod_available()) direct.push_back(SolverKind::Cholmod);
  for (SolverKind k : direct) {
    const std::string name = to_string(k);
    CAPTURE(name);
    LinearSolver s({k});
    s.compute(A1, true);
    s.compute_same_pattern(A2, true);
    CHECK(s.pattern_reuses() == 1);
    CHECK((s.solve(B) - exact2).norm() <= 1e-6 * exact2.norm());
    CHECK((s.solve_factorised(B) - exact2).norm() <= 1e-6 * exact2.norm());
    // A different pattern (the identity) is a full compute, not a reuse.
    s.compute_same_pattern(identity(L.size()), true);
    CHECK(s.pattern_reuses() == 1);
    CHECK((s.solve(B) - B).norm() <= 1e-12 * B.norm());
    // Refactorising to an indefinite matrix of the same pattern is an error.
    LinearSolver t({k});
    t.compute(A1, true);
    CHECK_THROWS_WITH_AS(t.compute_same_pattern(SparseMatrix(-1.0 * A1), true), doctest::Contains("positive definite"),
                         SolverError);
  }
  // Badly scaled is not singular: a diagonal spanning 30 orders of magnitude factorises.
  if (cholmod_available()) {
    Eigen::VectorXd d = Eigen::VectorXd::Ones(L.size());
    d[0] = 1e-30;
    const SparseMatrix scaled = SparseMatrix(d.asDiagonal()) + 1e-40 * A1;  // rows of very different size, still SPD
    LinearSolver c({SolverKind::Cholmod});
    CHECK_NOTHROW(c.compute(scaled, true));
  }
  // An iterative kind just recomputes.
  LinearSolver cg({SolverKind::JacobiCG});
  cg.compute(A1, true);
  cg.compute_same_pattern(A2, true);
  CHECK(cg.pattern_reuses() == 0);
  CHECK((cg.solve(B) - exact2).norm() <= 1e-5 * exact2.norm());
  // The squared-Laplacian solver built on a prepared Cholesky of A1 (same pattern as √λI − L̄).
  LinearSolver prepared;
  prepared.compute(A1, true);
  SquaredLaplacianSolver sq(L.Lbar, 0.5, std::move(prepared));
  CHECK(sq.shifted_solver().pattern_reuses() == 1);
  const SparseMatrix M = SparseMatrix(L.Lbar * L.Lbar) + 0.5 * identity(L.size());
  const Eigen::MatrixXd exact = Eigen::MatrixXd(M).ldlt().solve(B);
  CHECK((sq.solve(B) - exact).norm() <= 1e-5 * exact.norm());
  CHECK(sq.last_iterations() <= 15);
}

TEST_CASE("noise (eq. 2.36, docs/thesis-readings.md): seeded, bounded by c·ē, signed along the normal") {
  const TriMesh clean = make_icosphere(3, 2.0);
  const double e = edge_lengths(clean).mean;
  const Coordinates n = vertex_normals(clean);
  TriMesh a = clean, b = clean, c = clean;
  CHECK(add_noise(a, {-0.6, 0.0, 11}) == doctest::Approx(e));
  add_noise(b, {-0.6, 0.0, 11});
  add_noise(c, {-0.6, 0.0, 12});
  const Coordinates x0 = vertex_positions(clean), xa = vertex_positions(a), xb = vertex_positions(b),
                    xc = vertex_positions(c);
  CHECK((xa - xb).cwiseAbs().maxCoeff() == 0.0);  // same seed, same mesh
  CHECK((xa - xc).cwiseAbs().maxCoeff() > 0.0);
  double lo = 1e9, hi = -1e9;
  for (Eigen::Index i = 0; i < x0.rows(); ++i) {
    const Eigen::RowVector3d d = xa.row(i) - x0.row(i);
    const double along = d.dot(n.row(i));
    CHECK((d - along * n.row(i)).norm() < 1e-12);  // c2 = 0: normal component only
    lo = std::min(lo, along);
    hi = std::max(hi, along);
  }
  CHECK(hi <= 0.0);       // the sign of c1
  CHECK(lo >= -0.6 * e);  // |s1| ≤ |c1| ē
  CHECK(lo < -0.55 * e);  // and uniform over the range
  TriMesh r = clean;
  add_noise(r, {0.0, 0.8, 3});
  const Coordinates xr = vertex_positions(r);
  double longest = 0;
  for (Eigen::Index i = 0; i < x0.rows(); ++i) longest = std::max(longest, (xr.row(i) - x0.row(i)).norm());
  CHECK(longest <= 0.8 * e);
  CHECK(longest > 0.7 * e);
  CHECK_THROWS_AS(add_noise(r, {1.5, 0.0, 1}), std::invalid_argument);
}

TEST_CASE("metrics: distances, normal error, volume change") {
  const TriMesh s1 = make_icosphere(3, 1.0);
  TriMesh s2 = s1;
  for (const auto vh : s2.vertices()) s2.set_point(vh, s2.point(vh) * 1.01);
  const DistanceStats d = vertex_to_surface_distance(s2, s1);
  CHECK(d.mean == doctest::Approx(0.01).epsilon(0.05));
  CHECK(d.max <= 0.0101);
  CHECK(vertex_to_surface_distance(s1, s1).max < 1e-12);
  CHECK(face_normal_error(s1, s2).mean_deg < 1e-9);  // scaling keeps normals
  CHECK(face_normal_error(s1, s2).paired_by_index);
  CHECK(volume_change_percent(s1, s2) == doctest::Approx(100 * (1.01 * 1.01 * 1.01 - 1)));
  // A mesh with another connectivity is paired by closest points.
  const TriMesh coarse = make_icosphere(2, 1.0);
  const NormalError e = face_normal_error(s1, coarse);
  CHECK_FALSE(e.paired_by_index);
  CHECK(e.mean_deg < 10);
  const Comparison c = compare(s1, s2);
  CHECK(c.distance.mean == doctest::Approx(d.mean));
  CHECK(std::isfinite(c.volume_change_pct));
  // Closest point on a triangle: vertex, edge and face regions, and a degenerate triangle.
  const Vec3 a(0, 0, 0), b(1, 0, 0), t(0, 1, 0);
  CHECK((closest_point_on_triangle(Vec3(-1, -1, 0), a, b, t) - a).norm() < 1e-15);
  CHECK((closest_point_on_triangle(Vec3(0.5, -1, 0), a, b, t) - Vec3(0.5, 0, 0)).norm() < 1e-15);
  CHECK((closest_point_on_triangle(Vec3(0.2, 0.2, 3), a, b, t) - Vec3(0.2, 0.2, 0)).norm() < 1e-15);
  CHECK((closest_point_on_triangle(Vec3(0.5, 1, 0), a, b, Vec3(2, 0, 0)) - Vec3(0.5, 0, 0)).norm() < 1e-15);
}
