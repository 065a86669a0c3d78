// fires/geometry/smoothing/nlsdf.hpp — nonlocal surface diffusion flow, two-step (§2.1.5).
//
// STEP 1 smooths the mean-curvature normals H⃗ = L X₀ (L = D·L̄, D = I by default as for all
// flows, common.hpp) by n implicit steps (I − τ L_w) H⃗^{k+1} = H⃗^k (eq. 2.29) with the
// nonlocal operator L_w X_i = Σ_j (X_j − X_i) W_ij w_ij (eq. 2.27). Each row of W is scaled to
// a mean of 1 over the 1-ring (d_i/Σ_j W_ij: eq. 2.30's 1/Σ_j W_ij read so that W ≡ 1 is SDF
// exactly and τ means the same for SDF and NL-SDF, as Table 2.2's one τ for both asks). The
// similarity W_ij is one of two rules (`similarity`):
//
// GUIDED (the default; it departs from eq. 2.30 — docs/thesis-readings.md, "Smoothing"):
// - W_ij = e^{−‖ñ_i − ñ_j‖²/σ}, ñ the vertex normals of a guide: the input smoothed by Taubin's
//   λ|μ filter (λ = 0.5, μ = −0.53, 10 steps, MeshLab's defaults); σ = 2(1 − cos 12°) ≈ 0.044,
//   so W = e⁻¹ where the guide's normal turns by 12° from a vertex to its neighbour.
// - L is the uniform Laplacian of eq. 1.20 (w_ij = 1) in both steps, and τ = 0.15 (the
//   magnitude of Table 2.2's τ) instead of eq. 1.45.
// Why: eq. 2.30's curvature weights cannot tell noise from features — on the noisy fandisk the
// normalised |H| of flat and of feature vertices overlap and W ≈ 0.4 across its sharp edges,
// too weak to stop the diffusion — and weights on the noisy normals stop the diffusion of the
// noise as well; the guide's normals are denoised yet still turn sharply at features. The
// uniform Laplacian beat the cotangent one with these weights (fandisk 4.5° against 5.2°, igea
// 4.8° against 5.1°, bumpy-cube 1.31° against 1.36°) and keeps both steps well conditioned
// whatever the triangles (the noisy mesh's slivers make the cotangent system need a
// factorisation), so both are solved by Jacobi-preconditioned conjugate gradients on the
// one-rings (src/smoothing/nlsdf_guided.hpp; on igea 9 iterations per step-1 solve, 65 for step 2), no
// factorisation. τ = 0.15 because eq. 1.45's max‖δ_i‖ is set by the single most irregular
// vertex: with the uniform weights it gave the noisy horse τ = 0.031, a fifth of the others,
// and 7.7° where τ = 0.15 gives 4.9°. What it costs: 10 Taubin steps and a normal per vertex
// (a few % of the flow). Measured (tools/bench/smoothing/README.md): normal error below both
// MeshLab filters on fandisk, igea and bumpy-cube at about 0.45× TwoStep's CPU time on igea.
// Where it loses: on coarse meshes whose own detail is at the scale of an edge (armadillo,
// rocker-arm) NL-SDF removes detail that Taubin's milder filter keeps — with either rule.
//
// THESIS (eq. 2.30 as printed, what tools/experiments/fairing-table runs for Table 2.2):
// W_ij = e^{−(Ĥ_i − Ĥ_j)²/σ} on the scalar mean curvature Ĥ_i = H⃗_i·N_i (2.30 writes the scalar
// H(X_i)) normalised to one (divided by the largest |Ĥ_i|), σ = 0.6 (Table 2.2), the cotangent
// L (eq. 1.18) and τ by eq. 1.45. Negative cotangent weights are dropped inside L_w (eq. 1.16
// asks for positive weights; with a non-uniform W they could make L_w indefinite). Because the
// row scale is per row, L_w = diag(s_i D_i)·(K∘L̄) with K∘L̄ symmetric, and the step is solved in
// the symmetric form (diag(s_i D_i)⁻¹ − τ K∘L̄) H^{k+1} = diag(s_i D_i)⁻¹ H^k by sparse Cholesky,
// whose ordering and symbolic analysis step 2 reuses. Weights come from H⃗⁰ and are kept (linear
// nonlocal diffusion) unless `update_weights` re-computes them each step.
//
// `weights`, `tau` and `sigma` override either rule's choice (e.g. the guided weights on the
// cotangent L: step 1 then runs on graph weights scaled by ρ = mean cotangent diagonal / mean
// degree so that τ keeps its meaning, step 2 on the cotangent L by SquaredLaplacianSolver).
// STEP 2 refits the positions: min_X ‖L X − H⃗‖² + λ‖X − X₀‖² via the normal equations
// (LᵀL + λI) X = LᵀH⃗ + λX₀, SPD for λ > 0; with λ = 0 one vertex (or the boundary) is fixed
// as the thesis prescribes. With D = I this is (L̄_ff² + λI): for the uniform L̄ and λ > 0 solved
// by CG as above, otherwise by SquaredLaplacianSolver (a few CG iterations on one Cholesky of
// √λI − L̄_ff) when step2_solver is Auto. Rows of boundary vertices are left out of ‖LX − H⃗‖
// and the boundary is fixed (unless fix_boundary is false).
// SDF is this algorithm with W ≡ 1 (`nonlocal = false`: the thesis's SDF, cotangent L and
// eq. 1.45, whatever `similarity`). The scalar variant (normal-only noise) diffuses
// H_i = H⃗_i·N_i and refits to H_i N_i.
// Volume: the thesis states the flow preserves the enclosed volume; the discrete two-step
// scheme drifts (≈ 0.03–0.7 % here), so by default the refit also enforces V(X) = V(X₀) with a
// Lagrange multiplier: the unconstrained optimum X* moves along A⁻¹∇V(X*) (A the step-2
// normal matrix; one extra solve — on the squared-Laplacian path its preconditioner, within a
// factor 2 of A⁻¹, on the uniform path CG to 1e-3) by the μ that makes V(X* − μA⁻¹∇V) = V(X₀)
// — a cubic in μ solved to 1e-14 relative. Off with `preserve_volume = false`; ignored for open
// meshes (no enclosed volume).
#pragma once

#include <optional>
#include <string>

#include "fires/geometry/smoothing/common.hpp"

namespace fires::geometry {

/// How W_ij of eq. 2.27 measures the similarity of neighbours (see above).
enum class NlsdfSimilarity {
  Guided,  ///< default: normals of a Taubin-smoothed guide
  Thesis,  ///< eq. 2.30: the normalised scalar mean curvature of the input
};

/// "guided" | "thesis"; throws std::invalid_argument otherwise.
NlsdfSimilarity parse_nlsdf_similarity(const std::string& name);
const char* to_string(NlsdfSimilarity similarity);
/// σ used when NlsdfOptions::sigma is 0: 2(1 − cos 12°) ≈ 0.0437 for Guided, 0.6 for Thesis.
double default_sigma(NlsdfSimilarity similarity);

struct NlsdfOptions;
/// The Laplacian used when NlsdfOptions::weights is unset: Uniform (eq. 1.20) for Guided NL-SDF,
/// Cotangent (eq. 1.18) for Thesis NL-SDF and for SDF.
LaplacianWeights default_laplacian(const NlsdfOptions& options);

struct NlsdfOptions {
  int iterations = 10;  ///< n_MAX of step 1 (the thesis: ≤ 20)
  /// Time step; unset: 0.15 for Guided NL-SDF, eq. 1.45 otherwise; 0: eq. 1.45 on L.
  std::optional<double> tau;
  NlsdfSimilarity similarity = NlsdfSimilarity::Guided;
  double sigma = 0;             ///< σ of the similarity kernel; 0: default_sigma(similarity)
  double lambda = 0.5;          ///< fidelity λ of step 2 (the thesis: 0.5)
  bool nonlocal = true;         ///< false: SDF (W ≡ 1, cotangent w_ij: the thesis's SDF whatever `similarity`)
  bool scalar = false;          ///< scalar variant: diffuse H = H⃗·N instead of H⃗
  bool update_weights = false;  ///< Thesis only: recompute W from H⃗^k every step
  bool preserve_volume = true;
  bool fix_boundary = true;
  /// w_ij of L (§1.3); unset: default_laplacian(*this).
  std::optional<LaplacianWeights> weights;
  /// D of the implicit flow's L = D·L̄ (laplacian.hpp).
  LaplacianNormalization normalization = LaplacianNormalization::Identity;
  SolverOptions step1_solver;  ///< default Auto: Guided Jacobi-CG (built in), Thesis sparse Cholesky
  SolverOptions step2_solver;
  ProgressCallback progress;
};

/// Throws std::invalid_argument for iterations < 1, τ < 0, σ < 0, λ < 0, update_weights with
/// Guided similarity; SolverError when a system cannot be solved.
SmoothingReport nonlocal_surface_diffusion_flow(TriMesh& mesh, const NlsdfOptions& options = {});

}  // namespace fires::geometry
