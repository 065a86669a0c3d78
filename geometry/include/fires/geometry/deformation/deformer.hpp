// fires/geometry/deformation/deformer.hpp — interactive surface deformation (§2.3): the drag API.
//
// A Deformer is built once per (mesh, fixed set F, handle set H, method). The construction does
// all the expensive work — the Laplacian, the system matrix, its sparse Cholesky factorisation
// and, for the linear methods, the handle basis functions — so that each drag(T) (one mouse move:
// the handle's rest positions mapped by the affine transform T) is cheap:
//
//   Stretch   −Δd = 0 on the free vertices (eq. 2.57)                    energy ∫|∇d|²
//   Bend      Δ²d = 0 (eq. 2.58)                                         energy ∫(Δd)²
//   Combined  −k_s Δd + k_b Δ²d = 0 (eq. 2.59), k_s scaled by 1/ℓ²       C¹ like Bend
//   TotalAlternating, TotalGaussNewton: the nonlinear total-curvature model (eqs. 2.60–2.61,
//             2.67, 2.78) by the alternating method (§2.3.3) or inexact Gauss–Newton (§2.3.4)
//   Laplacian Laplacian editing on the differential representation (§2.3.5, eqs. 2.80–2.84) with
//             the rotated Laplacian coordinates of eqs. 2.74–2.77
//
// Discretisation: L = D L̄ the cotangent Laplace–Beltrami operator (laplacian.hpp, Geometric), and
// every equation is used in its integrated (area-weighted) form, so the matrices are symmetric:
// stretch −L̄, bend L̄DL̄ (= Lᵀ D⁻¹ L of eqs. 2.66/2.84), combined −k_s L̄/ℓ² + k_b L̄DL̄ (ℓ = 0.1 ×
// the bounding-box diagonal unless given: k_s/k_b carries a length², the thesis gives neither).
// Open meshes: free boundary vertices keep the one-sided cotangent rows, i.e. the natural boundary
// conditions of the discrete energies (the bend energy is ∫(Δd)², not the Hessian energy of eq.
// 2.53; the two differ only in their natural boundary conditions).
//
// Linear methods (Stretch, Bend, Combined): the displacement is linear in the handle's affine
// map, d = Φ [(A − I)ᵀ; tᵀ] for T x = A x + t, with Φ (n × 4) computed at construction by four
// solves (one per affine basis function; the x, y, z columns share them) — Botsch & Kobbelt
// 2004. A drag is an n × 4 × 3 product. Constraints are Hard (F, H eliminated: exact) or Soft
// (eqs. 2.63–2.66: (A + λ SᵀS) d = λ Sᵀ(C − X), S selecting F ∪ H, λ = soft_weight × the mean
// diagonal of A — large enough for a handle error ~1e-3 of the displacement, small enough to keep
// the factorisation accurate; max_handle_error reports what it gives).
//
// Nonlinear methods (hard constraints only): positions Y solve r(Y) = 0 with
//   r = −[Q (Y − X) + L̄ Ω (L̄ Y − β̂(Y))]_free,  β = L̄ X,  β̂ the rotated coordinates,
// Laplacian: Q = 0, Ω = D on every row (eq. 2.83 with the D⁻¹ reading of eq. 2.84);
// Total:     Q = L̄DL̄ + 2 S_G (S_G the cotangent stiffness weighted by G = H_mean² − K_G ≥ 0 of
//            the rest mesh: eq. 2.61's 2H(H² − K) term as the PSD membrane term of the thesis's
//            "L²d − 2LGd"), Ω = λ2 D on the free rows only ("imposed on X \ F ∪ H", eq. 2.67).
// Every method factorises A = [Q + L̄ΩL̄]_ff once. A fixed-point step (the thesis's J = 0 step,
// eq. 2.73/2.79) is Y ← Y + A⁻¹ r; the alternating method uses β̂_i = s_i R_i β_i from local
// shape matching instead; Gauss–Newton minimises ½‖r‖² with the exact Jacobian of β̂: its
// linear model is solved by GMRES right-preconditioned with A⁻¹ (first inner iterate = the
// thesis's step, scaled optimally), and an Armijo backtracking line search makes every
// iteration decrease ½‖r‖². The alternating iteration is Anderson-accelerated (a step is taken only
// when it lowers ‖r‖), which halves the frames it needs to settle. See docs/thesis-readings.md,
// "Deformation".
//
// F may be empty: the whole mesh then follows the handle rigidly (T applied to every vertex —
// the minimiser of every rotation-invariant energy here). Connected components without any
// constrained vertex stay where they are. An empty H, an id out of range, or F ∩ H ≠ ∅ throws
// std::invalid_argument with one sentence; a singular or indefinite system throws SolverError.
#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

#include "fires/geometry/coordinates.hpp"
#include "fires/geometry/mesh.hpp"

namespace fires::geometry {

enum class DeformMethod { Stretch, Bend, Combined, TotalAlternating, TotalGaussNewton, Laplacian };

/// "stretch" | "bend" | "combined" | "total-alt" | "total-gn" | "laplacian"; throws
/// std::invalid_argument otherwise.
DeformMethod parse_deform_method(const std::string& name);
const char* to_string(DeformMethod method);
bool is_linear(DeformMethod method);

enum class ConstraintMode { Hard, Soft };

/// How the nonlinear iteration steps (Laplacian and the total-curvature methods).
enum class NonlinearStep {
  Default,      ///< TotalGaussNewton: GaussNewton; Laplacian: GaussNewton; TotalAlternating: its own
  FixedPoint,   ///< the thesis's J = 0 step (eq. 2.73/2.79), no line search: not a descent method
  GaussNewton,  ///< inexact Gauss–Newton with exact Jacobian, GMRES and backtracking (descent)
};

struct DeformOptions {
  DeformMethod method = DeformMethod::Bend;
  ConstraintMode constraints = ConstraintMode::Hard;  ///< linear methods; nonlinear ones are hard
  double soft_weight = 1e3;                           ///< λ = soft_weight × mean diag(A) (soft constraints)
  double k_stretch = 1.0;                             ///< k_s of eq. 2.59
  double k_bend = 1.0;                                ///< k_b of eq. 2.59
  double combined_length = 0;  ///< ℓ of the combined model (metres); 0: 0.1 × bounding-box diagonal
  double lambda2 = 100.0;      ///< total-curvature: weight of the detail term ‖LX′ − δ̂‖² (eq. 2.67)
  NonlinearStep step = NonlinearStep::Default;
  bool alternating_scale = false;  ///< total-alt: fit s_i R_i (true) or R_i alone (false)
  int anderson_depth = 5;  ///< total-alt: Anderson acceleration over this many past iterates (0: plain alternation)
  int iterations_per_frame = 3;  ///< nonlinear: the iteration budget of one drag()
  double frame_seconds = 0;      ///< > 0: iterate while this much time remains (≥ 1 iteration)
  bool frame_cpu_clock = false;  ///< frame_seconds counts this thread's CPU time, not wall time
                                 ///< (benchmarks on a shared machine)
  double tolerance = 1e-6;       ///< converged when no vertex moved more than tolerance × diagonal
  int gmres_iterations = 4;      ///< Gauss–Newton: inner GMRES iterations at most
  double gmres_forcing = 0;      ///< Gauss–Newton: inner relative residual target; 0: Eisenstat–
                                 ///< Walker (η = 0.9 (‖r_k‖/‖r_k−1‖)², at most 0.5, 0.5 at a frame's start)
};

/// What one drag() (or solve()) did.
struct DeformFrame {
  int iterations = 0;                    ///< nonlinear iterations run (0 for the linear methods)
  bool converged = false;                ///< last step below tolerance (Gauss–Newton: a full, undamped step;
                                         ///< linear methods: always)
  double seconds = 0;                    ///< wall time of the call
  double residual = 0;                   ///< ‖r‖ at the end (nonlinear; 0 for linear)
  double step = 0;                       ///< largest vertex move of the last iteration / bbox diagonal
  std::vector<double> residual_history;  ///< ‖r‖ before the first and after every iteration
  int line_search_halvings = 0;          ///< Gauss–Newton: step halvings over the call
  int inner_iterations = 0;              ///< Gauss–Newton: GMRES iterations over the call
  bool stalled = false;  ///< Gauss–Newton stopped at a local minimum of ½‖r‖² that is not a root
                         ///< (the line search found no decrease, or only vanishing damped steps)
};

class Deformer {
 public:
  /// Builds the deformer (all factorisations). `fixed` may be empty; `handle` may not. Throws
  /// std::invalid_argument on a bad selection or a non-compact mesh, SolverError when the system
  /// cannot be factorised.
  Deformer(const TriMesh& mesh, std::vector<int> fixed, std::vector<int> handle, DeformOptions options = {});
  ~Deformer();
  Deformer(Deformer&&) noexcept;
  Deformer& operator=(Deformer&&) noexcept;

  /// One interactive frame: the handle goes to T·X_H, the fixed set stays, the free vertices
  /// follow (linear: exactly; nonlinear: iterations_per_frame or frame_seconds of iterations,
  /// warm-started from the previous frame). Returns all positions (n × 3).
  const Coordinates& drag(const Eigen::Affine3d& T);
  /// Like drag() but iterates until converged or max_iterations (the command-line tool).
  const Coordinates& solve(const Eigen::Affine3d& T, int max_iterations);

  const Coordinates& positions() const;
  const Coordinates& rest_positions() const;
  const DeformFrame& last_frame() const;
  double setup_seconds() const;
  DeformMethod method() const;
  const std::vector<int>& fixed() const;
  const std::vector<int>& handle() const;
  /// Soft constraints: the λ used (0 for hard constraints).
  double soft_lambda() const;
  /// ‖r(Y)‖ of the nonlinear model at positions Y (whose constrained rows must hold the current
  /// constraints); 0 for the linear methods. For tests and reports.
  double residual_norm(const Coordinates& Y) const;
  /// The handle basis functions Φ (n × 4) of the linear methods (empty otherwise).
  const Eigen::MatrixXd& handle_basis() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Throws std::invalid_argument unless `handle` is non-empty, every id is in [0, n) and no vertex
/// is in both sets (duplicates within a set are allowed). Message: one sentence.
void validate_deformation_sets(std::size_t vertex_count, const std::vector<int>& fixed, const std::vector<int>& handle);

}  // namespace fires::geometry
