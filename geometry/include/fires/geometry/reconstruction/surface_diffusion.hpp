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
//     curves as walls). D⁻¹ = diag(2A_i), the area (mass) matrix of L = D L̄ (eq. 1.19): the
//     implicit heat step of the Laplace–Beltrami operator, τ in (unit-diagonal length)², so
//     τ ∈ [0.1, 1] spreads H over the whole smooth region each step (StepOneScaling::Unit takes
//     eq. 1.16's normalisation D⁻¹ = diag(Σ_j w_ij) instead: τ dimensionless, H spreads a few
//     rings per step and open surfaces converge far more slowly — an open cylinder is 6 % of r off
//     after 5 outer iterations, against 0.07 % with the area matrix).
//   STEP 2 (eqs. 6.4, 6.7, 6.8 as min ‖L X − H⃗‖² + λ‖S X − X̄₀‖²):
//       (L̄ᵀ W L̄ + λ SᵀS) X = L̄ᵀ W b + λ Sᵀ X̄₀,   b_i = −2A_i H_i N_i(X),   W = D_u²,
//     i.e. L = D_u L̄ with eq. 1.16's normalisation D_u = diag(1/Σ_j w_ij): (L X)_i is the
//     δ-coordinate of vertex i, a length like the positional residual, so λ weighs two squared
//     lengths (with L̄ alone λ = 1 would barely hold the curves: the sphere's curves drifted 3 % of
//     R); S selects the constrained vertices (those on user-drawn curves — never the straight
//     generated polylines of §6.4.2) and the fidelity term pulls X toward X̄₀ (the thesis prints
//     λ(X − X̄₀)). With hard_constraints the constrained vertices are set to X̄₀ and eliminated.
//   Boundary vertices (one-sided rows: no curvature) take no part in STEP 1. Boundary vertices and
//   vertices on sharp curves (S > 0: a tangent discontinuity, whose curvature normal is
//   concentrated on the curve) have no curvature row in STEP 2, so the two sides of a crease are
//   fitted independently; they move through their constraints and their neighbours' rows. The
//   tangential part of L̄X is kept in b (only the normal part is prescribed), so vertices do not
//   drift along the surface.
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

#include <memory>
#include <string>
#include <vector>

#include "fires/geometry/reconstruction/control_mesh.hpp"
#include "fires/geometry/solvers.hpp"

namespace fires::geometry {

enum class StepOneScaling {
  Geometric,  ///< D⁻¹ = diag(2 A_i): τ in (unit-diagonal length)² (default)
  Unit,       ///< D⁻¹ = diag(Σ_j w_ij): τ dimensionless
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
  StepOneScaling step_one_scaling = StepOneScaling::Geometric;
  /// Auto: Eigen's LDLᵀ (AMD ordering) below 20,000 vertices, CHOLMOD (METIS) above.
  SolverKind solver = SolverKind::Auto;
};

struct SurfaceDiffusionReport {
  int outer_iterations = 0;
  std::vector<double> displacement;    ///< largest vertex move per outer iteration / bbox diagonal
  double max_constraint_residual = 0;  ///< max ‖X_c − X̄₀_c‖ at the end, in the mesh's units
  double mean_abs_curvature = 0;       ///< mean |H| at the end (unit-diagonal units)
  int pattern_reuses = 0;              ///< numeric-only refactorisations (symbolic analysis reused)
  double seconds = 0;
  // Where the time went, in CPU seconds of the calling thread summed over the outer iterations:
  // checks, scaling and the workspace (patterns, for a new topology); L̄, areas, normals and H;
  // STEP 1 (matrix, numeric factorisation — with the symbolic analysis the first time — and the
  // n_MAX solves); STEP 2's normal matrix and right-hand side, its factorisation, its solve and
  // the update.
  double cpu_seconds_setup = 0, cpu_seconds_assemble = 0, cpu_seconds_step_one = 0;
  double cpu_seconds_step_two_assemble = 0, cpu_seconds_step_two_factorise = 0, cpu_seconds_step_two_solve = 0;
};

/// What a flow keeps for the next one on the same faces: the sparsity patterns and the solvers'
/// symbolic analyses (fill-reducing ordering and symbolic factorisation). A reconstruction that is
/// run again after an edit that moved curves but kept the topology then only refactorises.
class SurfaceDiffusionWorkspace {
 public:
  SurfaceDiffusionWorkspace();
  ~SurfaceDiffusionWorkspace();
  SurfaceDiffusionWorkspace(SurfaceDiffusionWorkspace&&) noexcept;
  SurfaceDiffusionWorkspace& operator=(SurfaceDiffusionWorkspace&&) noexcept;
  /// Calls that found the same faces and reused the analysis.
  int reuses() const { return reuses_; }

 private:
  friend SurfaceDiffusionReport surface_diffusion(ControlMesh&, const std::vector<int>&, const std::vector<Vec3>&,
                                                  const SurfaceDiffusionOptions&, SurfaceDiffusionWorkspace&);
  struct State;
  std::unique_ptr<State> state_;
  int reuses_ = 0;
};

/// Runs the flow on `mesh` (faces with 3 or 4 corners; creases give S(X_i)), moving its points in
/// place. `constrained` lists the vertices of X̄₀ and `targets` their positions (same length).
/// Throws std::invalid_argument for bad parameters (λ ≤ 0 without hard constraints, σ ≤ 0, τ ≤ 0,
/// n_max < 0, outer_iterations < 0, mismatched or out-of-range constraints, no constraint at all,
/// other face sizes) and SolverError when a system cannot be solved; the mesh is then unchanged.
SurfaceDiffusionReport surface_diffusion(ControlMesh& mesh, const std::vector<int>& constrained,
                                         const std::vector<Vec3>& targets, const SurfaceDiffusionOptions& options = {});
/// The same, keeping (and reusing, when `mesh` has the faces of the previous call) the patterns and
/// symbolic analyses in `workspace`. The results are the same as without it.
SurfaceDiffusionReport surface_diffusion(ControlMesh& mesh, const std::vector<int>& constrained,
                                         const std::vector<Vec3>& targets, const SurfaceDiffusionOptions& options,
                                         SurfaceDiffusionWorkspace& workspace);

}  // namespace fires::geometry
