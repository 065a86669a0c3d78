// fires/geometry/laplacian.hpp — discrete Laplace–Beltrami operators L = D·L̄ (§1.3).
//
// L̄ holds the weights w̄_ij of eq. 1.16 off the diagonal and −Σ_j w̄_ij on it, so every row of
// L̄ sums to zero and L is negative semi-definite where L̄ is symmetric (Δ convention: L X ≈
// Δ_M X = −H⃗, eq. 1.28). Weights:
//   Cotangent      w̄_ij = cot α_ij + cot β_ij            (eq. 1.18, Meyer et al.; symmetric)
//   Uniform        w̄_ij = 1                              (eq. 1.20; symmetric)
//   ScaledUmbrella w̄_ij = 1/‖X_i − X_j‖                  (eq. 1.21; symmetric)
//   MeanValue      w̄_ij = (tan γ_ij/2 + tan η_ij/2)/‖X_i − X_j‖ (eq. 1.22; not symmetric)
// Normalisations of D:
//   Geometric: the thesis's D per weight — 1/(2A_i) for cotangent (eq. 1.19, the convergent
//              Laplace–Beltrami: |L X| = mean curvature), 1/d_i uniform, 2/Σ‖e‖ scaled
//              umbrella, I for mean value.
//   Unit:      D_ii = 1/Σ_j w̄_ij, the normalisation condition Σ_j w_ij = 1 of eq. 1.16. L X is
//              then a length (the δ-coordinates of eq. 1.15/1.16), so τ of eq. 1.45 is
//              dimensionless and the same τ works at every mesh scale.
//   Identity:  D = I, L = L̄ itself (the "topological Laplacian" of eq. 1.17). Dimensionless
//              for the cotangent and uniform weights (cotangents carry no unit).
//
// Guards (so no NaN ever appears): a triangle's three cotangents are scaled down together when
// one exceeds ±cot(1°) ≈ ±57.3 (triangle_cotangents), so slivers and zero-area faces give
// bounded weights and L̄ stays negative semi-definite; tan(θ/2) is clamped to the same bound; edge lengths are
// floored at 1e-12·ē; a unit-normalised row whose weights sum to ≤ 0 (possible with many obtuse
// angles) uses 1/Σ|w̄_ij| instead.
//
// Boundary vertices (documented choice): their rows use the one-sided stencil (a boundary edge
// has a single opposite angle / a single γ). They are kept, so L stays square on the full
// vertex set; the flows fix boundary vertices through Dirichlet constraints (§1.3,
// dirichlet.hpp) unless told otherwise, because the one-sided rows do not approximate Δ.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>

#include "fires/geometry/coordinates.hpp"
#include "fires/geometry/mesh.hpp"
#include "fires/geometry/vertex_area.hpp"

namespace fires::geometry {

enum class LaplacianWeights { Cotangent, Uniform, ScaledUmbrella, MeanValue };
enum class LaplacianNormalization { Geometric, Unit, Identity };

/// "cotan" | "uniform" | "scaled" | "meanvalue"; throws std::invalid_argument otherwise.
LaplacianWeights parse_laplacian_weights(const std::string& name);
const char* to_string(LaplacianWeights weights);

struct LaplacianOptions {
  LaplacianWeights weights = LaplacianWeights::Cotangent;
  LaplacianNormalization normalization = LaplacianNormalization::Geometric;
  VertexAreaKind area = VertexAreaKind::MixedVoronoi;  ///< for Cotangent + Geometric
};

struct Laplacian {
  SparseMatrix Lbar;  ///< w̄_ij off the diagonal, −Σ_j w̄_ij on it
  Eigen::VectorXd D;  ///< the diagonal of D
  LaplacianWeights weights = LaplacianWeights::Cotangent;
  LaplacianNormalization normalization = LaplacianNormalization::Geometric;
  bool symmetric = true;  ///< L̄ symmetric (every weight but MeanValue)

  /// L = D·L̄.
  SparseMatrix matrix() const;
  /// ½(L̄ + L̄ᵀ), with the diagonal reset so rows still sum to zero; L̄ itself when symmetric.
  SparseMatrix symmetric_part() const;
  /// L X for an n×k right-hand side (one column per coordinate).
  Eigen::MatrixXd apply(const Eigen::MatrixXd& x) const;
  Eigen::Index size() const { return Lbar.rows(); }
};

/// Assembles L̄ and D. Precondition: compact triangle mesh. Throws std::invalid_argument on a
/// non-compact mesh. Never produces non-finite entries (see the guards above).
Laplacian laplacian(const TriMesh& mesh, const LaplacianOptions& options = {});

/// L^k (eq. 1.23: the k-th order Laplacian is the k-th power of L). k ≥ 1; throws
/// std::invalid_argument otherwise. The matrix fills in quickly: prefer apply_power for k > 2.
SparseMatrix laplacian_power(const Laplacian& L, int k);
/// L^k x by k applications (eq. 1.23's recursion). k ≥ 0.
Eigen::MatrixXd apply_power(const Laplacian& L, const Eigen::MatrixXd& x, int k);

/// Cotangent of the angle between a and b, clamped to ±cot(1°) (0 when a or b is zero).
double clamped_cotangent(const Vec3& a, const Vec3& b);

/// The cotangents of the angles at p0, p1, p2. When one would exceed cot(1°) in magnitude
/// (a sliver or a zero-area triangle) the three are scaled down together so the largest is
/// ±cot(1°): scaling the triple keeps the triangle's stiffness matrix positive semi-definite,
/// so the cotangent L̄ stays negative semi-definite on any mesh (clamping one angle alone would
/// not). All zero when the three points coincide.
std::array<double, 3> triangle_cotangents(const Vec3& p0, const Vec3& p1, const Vec3& p2);

}  // namespace fires::geometry
