// fires/geometry/smoothing/mcf.hpp — mean curvature flow (§2.1.1).
//
// Explicit (eq. 2.3): X^{n+1} = X^n + τ L X^n with the geometric Laplacian (cotangent: D =
// 1/(2A_i)), the scaling for which eq. 1.44's bound has its units. Implicit (eq. 2.4):
// (I − τL) X^{n+1} = X^n with L = D·L̄ (D = I by default, common.hpp), solved in the symmetric
// form (D⁻¹ − τ L̄) X^{n+1} = D⁻¹ X^n (SPD; Auto solver: Jacobi CG warm-started from X^n, faster
// than a factorisation here) for the symmetric weights, as the nonsymmetric system (LU) for
// mean-value weights. MCF shrinks volume; that is its known drift.
#pragma once

#include "fires/geometry/smoothing/common.hpp"

namespace fires::geometry {

struct McfOptions {
  int iterations = 10;
  /// 0: automatic — implicit: eq. 1.45; explicit: min(eq. 1.44, 1.8/ρ(L)) because 1.44 can
  /// exceed the true stability limit 2/ρ(L) (h²/3 on an equilateral mesh); for the uniform and
  /// mean-value weights, whose geometric L is not in 1/length², 1/ρ(L).
  double tau = 0;
  bool explicit_scheme = false;
  LaplacianWeights weights = LaplacianWeights::Cotangent;
  /// D of the implicit flow's L = D·L̄ (laplacian.hpp).
  LaplacianNormalization normalization = LaplacianNormalization::Identity;
  bool update_laplacian = false;  ///< re-assemble L every iteration
  bool fix_boundary = true;
  SolverOptions solver;
  ProgressCallback progress;
};

/// Smooths `mesh` in place. Throws std::invalid_argument for iterations < 1, τ < 0 or a
/// given explicit τ above 2/ρ(L) (unstable), SolverError on solver failure.
SmoothingReport mean_curvature_flow(TriMesh& mesh, const McfOptions& options = {});

}  // namespace fires::geometry
