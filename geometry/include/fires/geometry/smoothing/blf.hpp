// fires/geometry/smoothing/blf.hpp — bi-Laplacian flow in the symmetric form (§2.1.2).
//
// Eq. 2.8: (D⁻¹ + τ L̄ D L̄) X^{n+1} = D⁻¹ X^n, SPD for every τ > 0 (L̄ D L̄ is positive
// semi-definite); D = I by default (common.hpp), where the system is τ(L̄² + I/τ). Auto solver:
// one CHOLMOD factorisation of it when CHOLMOD is built in, otherwise (closed meshes)
// SquaredLaplacianSolver (solvers.hpp) without forming L̄² — whichever measured faster. Mean-value
// weights are not symmetric; their symmetric part ½(L̄ + L̄ᵀ) is used (noted in the report).
#pragma once

#include "fires/geometry/smoothing/common.hpp"

namespace fires::geometry {

struct BlfOptions {
  int iterations = 10;
  double tau = 0;  ///< 0: eq. 1.45 on the unit Laplacian
  LaplacianWeights weights = LaplacianWeights::Cotangent;
  /// D of the implicit flow's L = D·L̄ (laplacian.hpp).
  LaplacianNormalization normalization = LaplacianNormalization::Identity;
  bool update_laplacian = false;
  bool fix_boundary = true;
  SolverOptions solver;
  ProgressCallback progress;
};

/// Throws std::invalid_argument for iterations < 1 or τ < 0, SolverError on solver failure.
SmoothingReport bilaplacian_flow(TriMesh& mesh, const BlfOptions& options = {});

}  // namespace fires::geometry
