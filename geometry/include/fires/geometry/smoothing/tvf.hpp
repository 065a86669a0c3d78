// fires/geometry/smoothing/tvf.hpp — total variation flow by the dual (projection) iteration
// (§2.1.4).
//
// Each outer iteration solves the surface ROF problem (eq. 2.16) for the coordinate functions,
// min_X ∫|∇_M X| + μ/2 ∫|X − f|² with f = the current positions, by Chambolle's projection
// iteration as written after eq. 2.18:
//   V^{k+1} = (V^k + τ_d ∇(div V^k − μ f)) / (1 + τ_d |∇(div V^k − μ f)|),   X = f − div V / μ,
// with the vector (Frobenius) norm coupling x, y, z. Discretisation: per-triangle gradients
// (eq. 1.8) and the divergence defined as their exact negative adjoint, div V = −M⁻¹ Gᵀ A V
// (M: barycentric vertex areas, A: face areas) — the vertex-averaged pair of eqs. 1.5/1.11 is
// not adjoint, and Chambolle's iteration only converges for an adjoint pair. τ_d = 0.9/‖div‖²
// with ‖div‖² estimated by power iteration ("τ < 1/‖div‖", squared as Chambolle proves).
// The metric is updated every outer iteration (TV flow = iterated ROF).
#pragma once

#include "fires/geometry/smoothing/common.hpp"

namespace fires::geometry {

struct TvfOptions {
  int iterations = 10;       ///< outer (ROF) iterations
  int dual_iterations = 40;  ///< Chambolle iterations per outer iteration (warm-started)
  /// Time step of the flow: the fidelity is μ = 1/(τ ē²), so τ is dimensionless like the
  /// other flows' and the largest motion per iteration is about τ·ē²·|div V|. 0: 1.
  double tau = 0;
  bool fix_boundary = true;
  ProgressCallback progress;
};

/// Throws std::invalid_argument for iterations < 1, dual_iterations < 1 or τ < 0.
SmoothingReport total_variation_flow(TriMesh& mesh, const TvfOptions& options = {});

}  // namespace fires::geometry
