// fires/geometry/remesh/regularization.hpp — mesh regularization on fixed connectivity (§2.2.1).
//
// Two tangential flows ∂X/∂t = γT⃗ (eq. 2.37), both explicit in time with n_MAX steps per
// iteration and the geometric time step of eq. 2.48 (the largest displacement of a step is
// `step_fraction` · Ē):
//
//   LF (the baseline, Botsch–Kobbelt 2004): X_i += τ (I − N_i N_iᵀ) L_w X_i with the
//      area-equalising L_w X_i = Σ_j A_j (X_j − X_i) / Σ_j A_j (eqs. 2.46, 2.47), A the mixed
//      Voronoi vertex areas.
//   AR (adaptive regularization), per iteration:
//      STEP 1: one implicit step (I − τ L_wH) A^d = A of the area diffusion 2.38 with the
//              operator 2.39 (cotangent w_ij, eq. 1.18) and the curvature-similarity weights
//              W_ij = exp(−(H_i − H_j)²/σ) / Σ_k exp(−(H_i − H_k)²/σ) of eq. 2.30 (H the signed
//              mean curvature divided by the `curvature_quantile` of |H|, by default its largest
//              magnitude, and clamped to [−1, 1]); τ = area_step · Ā / max|L_wH A|.
//      STEP 2: n_MAX steps X_i += τ (I − N_i N_iᵀ) g(|H_i|) L_wA X_i (eqs. 2.42, 2.45) with L_wA
//              the operator 2.39 with the sigmoid equalisation weights 2.43/2.44
//              W^A_ij = s_ij / Σ_k s_ik, s_ij = 1/(1 + exp(−f_ij/σ_A)),
//              f_ij = λ1 (ΔA_j − ΔA_i)/Ā + λ2 (E_ij − Ē_i)/Ē, ΔA = A − A^d,
//              and the diffusivity g of eq. 2.41 (as printed, or the rational reading; see
//              docs/thesis-readings.md "Remeshing"). L_wA, g, N and τ are computed once per
//              iteration from its starting positions, as in the algorithm box of §2.2.2.
//
// Guards (documented choices): negative cotangent weights are dropped (w_ij = max(0, cot α +
// cot β)); a row whose weights all vanish uses uniform weights; τ of eq. 2.48 is capped so that
// n_MAX·τ ≤ 1/(2 max|L_ii|) unless `limit_step` is off (on a nearly regular mesh the printed rule
// lets the n_MAX steps with the iteration's frozen weights overshoot, and the areas oscillate
// from iteration to iteration); STEP 1's τ is capped at 100/max|L_wH,ii|. After every explicit step, the
// vertices of any face whose normal turned by more than 90° or whose area fell below 1e-12 of its
// previous value are put back, so no step ever flips or collapses a face.
//
// Constraints (used by the remesher): per-vertex roles (features.hpp) — Free vertices move in
// their tangent plane, Slide vertices along the line through their two feature neighbours and
// never past them, Pinned vertices and Corners stay; an optional projection after every step.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <vector>

#include "fires/geometry/mesh.hpp"
#include "fires/geometry/remesh/features.hpp"

namespace fires::geometry {

enum class RegularizationMethod { LF, AR };
/// Eq. 2.41: Printed g(s) = 1/(1 + s^α)^α; Rational g(s) = 1/(1 + (s/α)²). s = |H|/max|H|.
enum class Diffusivity { Printed, Rational };
/// w_ij of the AR operators (2.39): Cotangent as printed (eq. 1.18, negative weights dropped) or
/// Uniform (the umbrella weights of eq. 1.20, w_ij = 1).
enum class ArWeights { Cotangent, Uniform };

const char* to_string(RegularizationMethod m);
const char* to_string(Diffusivity d);
const char* to_string(ArWeights w);

struct RegularizationOptions {
  RegularizationMethod method = RegularizationMethod::AR;
  int iterations = 20;              ///< outer iterations (Table 2.3's "its"), ≥ 1
  int steps = 10;                   ///< n_MAX explicit steps per iteration, ≥ 1
  double alpha = 0.05;              ///< α of eq. 2.41
  double sigma_curvature = 0.05;    ///< σ of eq. 2.30 (STEP 1)
  double sigma_equalization = 0.1;  ///< σ of eq. 2.43 (STEP 2)
  double lambda1 = 0.5;             ///< λ1 of eq. 2.44 (area gap)
  double lambda2 = 0.5;             ///< λ2 of eq. 2.44 (edge length), λ1 + λ2 = 1
  Diffusivity diffusivity = Diffusivity::Rational;
  ArWeights weights = ArWeights::Cotangent;
  /// H is "normalised to one" (eq. 2.30) by this quantile of |H| and clamped to [−1, 1]: 1 divides
  /// by the largest magnitude, as printed; a smaller value keeps a few noise spikes from
  /// deciding the scale (docs/thesis-readings.md "Remeshing").
  double curvature_quantile = 1.0;
  double step_fraction = 0.1;  ///< eq. 2.48: largest move per step / Ē
  /// Cap τ so that n_MAX·τ ≤ 1/(2 max|L_ii|) (see the guards above); false: eq. 2.48 alone, as
  /// printed (Table 2.3).
  bool limit_step = true;
  double area_step = 10.0;  ///< STEP 1 time step factor: τ = area_step · Ā / max|L_wH A|
  /// Stop when |Var(A)_i − Var(A)_{i−1}| / Var(A)_0 < tolerance (the §2.2.2 test, made relative
  /// so it does not depend on the mesh's scale); 0 runs every iteration (Table 2.3).
  double tolerance = 0.0;
  bool fix_boundary = true;  ///< boundary vertices stay (when no roles are given)
  std::function<void(int done, int total)> progress;
  /// Asked after every iteration; true stops the run there (the mesh is that iteration's, valid).
  std::function<bool()> cancel;
};

struct RegularizationConstraints {
  std::vector<FeatureRole> role;           ///< per vertex; empty: all Free (see fix_boundary)
  std::vector<std::uint8_t> feature_edge;  ///< per edge; needed when a role is Slide
  /// Called after every `project_every`-th explicit step and after the last one (e.g.
  /// re-projection onto the input surface).
  std::function<void(TriMesh&)> project;
  int project_every = 1;
  /// AR: when given (one per vertex), STEP 1 diffuses these areas, scaled to the mesh's total
  /// area, instead of the current ones (the initial condition A(0) of eq. 2.38) — the remesher
  /// passes the areas its target edge lengths ask for, so STEP 2 moves vertices towards them.
  Eigen::VectorXd desired_area;
};

struct RegularizationReport {
  int iterations = 0;
  bool converged = false;             ///< the tolerance test stopped the run
  bool cancelled = false;             ///< options.cancel stopped the run
  std::vector<double> area_variance;  ///< Var(A) (eq. 2.49) before iteration 1 and after each
  std::size_t reverted_vertices = 0;  ///< moves put back by the no-flip guard
  double seconds = 0;
};

/// Runs LF or AR on a compact triangle mesh in place. Throws std::invalid_argument for a
/// non-compact mesh, bad options (non-positive counts, σ, α, step factors; λ outside [0, 1]) or
/// constraints of the wrong size; a failed STEP 1 solve throws SolverError.
RegularizationReport regularize(TriMesh& mesh, const RegularizationOptions& options = {},
                                const RegularizationConstraints& constraints = {});

}  // namespace fires::geometry
