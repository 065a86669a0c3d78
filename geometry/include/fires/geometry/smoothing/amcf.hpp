// fires/geometry/smoothing/amcf.hpp — anisotropic mean curvature flow (§2.1.3).
//
// ∂X/∂t = (div_M(F ∇_M X)·N) N (eq. 2.10) with the diffusion tensor of eqs. 2.13–2.14,
// F = f(k1) e1 e1ᵀ + f(k2) e2 e2ᵀ per triangle in the principal frame (k1 ≥ k2, e1, e2 from the
// per-face shape operator, curvature.hpp), so diffusion across a crease (large |k1|) stops while
// diffusion along it continues. f(s) = 1/(1 + (s/v)²) — eq. 2.9 prints (v/s)², which would make
// f vanish on flat parts, against the text's own classification (smooth parts F = diag[1,1],
// corners diag[0,0]) and Clarenz et al. [25]; we use the Perona–Malik form that matches it.
// Discretisation: FEM stiffness S_ij = 2 Σ_T A_T ∇φ_iᵀ F_T ∇φ_j (equal to −L̄ of the cotangent
// weights when F is the tangent-plane identity), semi-implicit step (I + τS) X̃ = X^n with D = I
// like the other flows (common.hpp), so AMCF with f ≡ 1 is exactly implicit MCF with the same
// τ; then the displacement is projected on the vertex normal ("we projected the velocity in
// normal direction"). F is re-estimated from the current mesh every iteration (the flow is
// nonlinear), so each step assembles a new matrix, solved by Jacobi CG by default.
// Isotropic variant (eq. 2.11): F = f(s)·(I − N Nᵀ) with s the RMS principal curvature.
#pragma once

#include "fires/geometry/smoothing/common.hpp"

namespace fires::geometry {

struct AmcfOptions {
  int iterations = 10;
  double tau = 0;  ///< 0: eq. 1.45 on the unit cotangent Laplacian
  /// Threshold v of eq. 2.9 in units of 1/ē (curvature × mean edge length): principal
  /// curvatures well above v/ē stop the diffusion across them. 0: automatic — 1.5 × the median
  /// |k1|·ē of the input, so most of the surface diffuses and the strongest creases hold.
  double threshold = 0;
  bool anisotropic = true;  ///< false: the isotropic f of eq. 2.11
  bool project_on_normal = true;
  bool fix_boundary = true;
  SolverOptions solver;
  ProgressCallback progress;
};

/// Throws std::invalid_argument for iterations < 1, τ < 0, threshold < 0; SolverError.
SmoothingReport anisotropic_mean_curvature_flow(TriMesh& mesh, const AmcfOptions& options = {});

}  // namespace fires::geometry
