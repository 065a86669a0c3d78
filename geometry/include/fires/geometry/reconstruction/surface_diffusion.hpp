// fires/geometry/reconstruction/surface_diffusion.hpp — the surface-diffusion flow of FIRES V2
// (thesis §6.4, eqs. 6.1–6.8) on a quad mesh with constrained vertices.
//
// Model Δ_M H = 0 (6.1), split into two second-order problems solved alternately (§6.4.1):
//   STEP 1 (eq. 6.3, implicit Euler, symmetric form of §6.4.1):
//       (D⁻¹ − τ L_w^s) H^{n+1} = D⁻¹ H^n,  n_MAX solves,
//     diffusing the SCALAR mean curvature H (the vector H⃗ of a sphere is not harmonic, Δ H⃗ =
//     −(2/R²) H⃗, so diffusing it would shrink spheres: docs/thesis-readings.md). L_w^s has the
//     cotangent weights of eq. 1.18 (negative ones dropped, so it stays a graph Laplacian) times
//     the symmetric kernel K_ij = exp(−|S(X_i) − S(X_j)|/σ²) of eq. 6.5 (the row normalisation
//     Z(i) would break the symmetry the thesis needs for an SPD system; S = vertex sharpness of
//     sharpness.hpp: crease vertices exchange H only along their crease, smooth regions see sharp
//     curves as walls). D⁻¹ = diag(Σ_j w_ij) — eq. 1.16's normalisation Σ_j w_ij = 1 — so τ is
//     dimensionless (StepOneScaling::Geometric uses D⁻¹ = 2A_i instead, τ then in length²).
//   STEP 2 (eqs. 6.4, 6.7, 6.8 as min ‖L X − H⃗‖² + λ‖S X − X̄₀‖²):
//       (L̄ᵀ L̄ + λ SᵀS) X = L̄ᵀ b + λ Sᵀ X̄₀,   b_i = −2A_i H_i N_i(X),
//     with L = L̄ (D = I, as the library's flows; L̄X = −2A H⃗ at vertex i) so that λ weighs
//     positions against curvature on comparable scales; S selects the constrained vertices (those
//     on user-drawn curves — never the straight generated polylines of §6.4.2) and the fidelity
//     term pulls X toward X̄₀ (the thesis prints λ(X − X̄₀)). With hard_constraints the constrained
//     vertices are set to X̄₀ and eliminated instead.
//   Boundary vertices (one-sided rows: no curvature) take no part in STEP 1 and have no
//   curvature row in STEP 2; they move through the constraints and their neighbours' rows.
// Outer iteration k recomputes L̄(X^k), A, N and H⁰ = −(L X^k)·N, runs STEP 1 then STEP 2 (solved
// for the update X^{k+1} − X^k, so a fixed point is reproduced to rounding). The sparsity patterns
// are fixed by the faces: both systems are analysed once (CHOLMOD ordering + symbolic
// factorisation) and refactorised numerically per outer iteration.
//
// Units: λ, σ, τ (thesis §7.3: λ = 1, σ = 0.2, τ ∈ [0.1, 1], n_MAX = 5, 5–10 iterations) are meant
// for a mesh scaled to unit bounding-box diagonal; scale_to_unit_diagonal (default) runs the flow
// on such a copy and maps the result back, so a network in metres and one in millimetres give the
// same shape.
#pragma once

#include <string>
#include <vector>

#include "fires/geometry/reconstruction/control_mesh.hpp"
#include "fires/geometry/solvers.hpp"

namespace fires::geometry {

enum class StepOneScaling {
  Unit,       ///< D⁻¹ = diag(Σ_j w_ij): τ dimensionless
  Geometric,  ///< D⁻¹ = diag(2 A_i): τ in (unit-diagonal length)²
};

struct SurfaceDiffusionOptions {
  double lambda = 1.0;       ///< fidelity λ (eqs. 6.2, 6.8)
  double sigma = 0.2;        ///< σ of eq. 6.5
  double tau = 1.0;          ///< STEP 1 time step τ (thesis range 0.1–1)
  int n_max = 5;             ///< STEP 1 implicit steps per outer iteration
  int outer_iterations = 5;  ///< STEP 1 + STEP 2 rounds (thesis 5–10)
  /// Stop early when the largest vertex move of an outer iteration is below this fraction of the
  /// bounding-box diagonal (0: always run outer_iterations).
  double stop_displacement = 0;
  bool hard_constraints = false;
  bool scale_to_unit_diagonal = true;
  StepOneScaling step_one_scaling = StepOneScaling::Unit;
  SolverKind solver = SolverKind::Auto;
};

struct SurfaceDiffusionReport {
  int outer_iterations = 0;
  std::vector<double> displacement;    ///< largest vertex move per outer iteration / bbox diagonal
  double max_constraint_residual = 0;  ///< max ‖X_c − X̄₀_c‖ at the end, in the mesh's units
  double mean_abs_curvature = 0;       ///< mean |H| at the end (unit-diagonal units)
  int pattern_reuses = 0;              ///< numeric-only refactorisations (symbolic analysis reused)
  double seconds = 0;
};

/// Runs the flow on `mesh` (faces with 3 or 4 corners; creases give S(X_i)), moving its points in
/// place. `constrained` lists the vertices of X̄₀ and `targets` their positions (same length).
/// Throws std::invalid_argument for bad parameters (λ ≤ 0 without hard constraints, σ ≤ 0, τ ≤ 0,
/// n_max < 0, outer_iterations < 0, mismatched or out-of-range constraints, no constraint at all,
/// other face sizes) and SolverError when a system cannot be solved; the mesh is then unchanged.
SurfaceDiffusionReport surface_diffusion(ControlMesh& mesh, const std::vector<int>& constrained,
                                         const std::vector<Vec3>& targets, const SurfaceDiffusionOptions& options = {});

}  // namespace fires::geometry
