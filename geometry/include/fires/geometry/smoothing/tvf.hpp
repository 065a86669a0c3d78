// fires/geometry/smoothing/tvf.hpp — total variation flow by the dual (projection) iteration
// (§2.1.4).
//
// Solves the surface ROF problem (eq. 2.16) for the coordinate functions,
// min_X ∫|∇_M X| + μ/2 ∫|X − f|² with f = the input positions, by Chambolle's projection
// iteration exactly as written after eq. 2.18 ("Set V⁰ = 0 ... iterate"):
//   V^{k+1} = (V^k + τ_d ∇(div V^k − μ f)) / (1 + τ_d |∇(div V^k − μ f)|),   X = f − div V / μ,
// with the vector (Frobenius) norm coupling x, y, z. Discretisation: per-triangle gradients
// (eq. 1.8) on the input mesh and the divergence defined as their exact negative adjoint,
// div V = −M⁻¹ Gᵀ A V (M: barycentric vertex areas, A: face areas) — the vertex-averaged pair
// of eqs. 1.5/1.11 is not adjoint, and Chambolle's iteration only converges for an adjoint
// pair. τ_d = 0.9/‖div‖² with ‖div‖² estimated by power iteration ("τ < 1/‖div‖", squared as
// Chambolle proves). `outer_iterations` > 1 re-solves around the result on its own metric
// (iterated ROF, a TV flow); that shrinks and can fold the mesh, so the default is one solve.
#pragma once

#include "fires/geometry/smoothing/common.hpp"

namespace fires::geometry {

struct TvfOptions {
  int iterations = 300;      ///< Chambolle (dual) iterations
  int outer_iterations = 1;  ///< ROF solves, each on the previous result's metric
  /// Fidelity as a dimensionless time step: μ = 1/(τ ē²), so a larger τ smooths more and the
  /// motion is at most about τ·ē²·|div V|. 0: 1.
  double tau = 0;
  bool fix_boundary = true;
  ProgressCallback progress;
};

/// Throws std::invalid_argument for iterations < 1, outer_iterations < 1 or τ < 0.
SmoothingReport total_variation_flow(TriMesh& mesh, const TvfOptions& options = {});

}  // namespace fires::geometry
