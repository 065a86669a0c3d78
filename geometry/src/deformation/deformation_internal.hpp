// Internal pieces of the deformation methods (not installed): operator assembly, the SPD
// factorisation every method shares, index maps for hard constraints, and a small GMRES.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <memory>
#include <vector>

#include "fires/geometry/coordinates.hpp"
#include "fires/geometry/laplacian.hpp"
#include "fires/geometry/mesh.hpp"

namespace fires::geometry::deformation_detail {

/// L̄ diag(ω) L̄ (symmetric PSD for ω ≥ 0); with ω = D the bi-Laplacian L̄DL̄ = Lᵀ D⁻¹ L (eq. 2.66).
SparseMatrix weighted_bilaplacian(const SparseMatrix& Lbar, const Eigen::VectorXd& omega);

/// A X for a symmetric sparse A (column k of A read as row k) and an n × 3 X: one pass over A
/// for the three columns (about 2.5x faster than Eigen's generic product on a 10k-vertex mesh).
Eigen::MatrixXd symmetric_times(const SparseMatrix& A, const Eigen::MatrixXd& X);

/// The cotangent stiffness matrix with every face's contribution scaled by g_f ≥ 0 (face value =
/// mean of its corners' g): the FEM matrix of −div(g ∇·), symmetric positive semi-definite.
SparseMatrix weighted_cotan_stiffness(const TriMesh& mesh, const Eigen::VectorXd& vertex_g);

/// Sparse Cholesky LLᵀ of an SPD matrix, factorised once and solved many times. CHOLMOD
/// simplicial with AMD ordering when built in (on the 2-ring bi-Laplacian of a 10k mesh AMD
/// analyses ~6x faster than METIS for a fill within 10 %), Eigen's SimplicialLLT otherwise.
/// Throws SolverError when A is not positive definite.
class SpdFactorization {
 public:
  SpdFactorization();
  ~SpdFactorization();
  SpdFactorization(SpdFactorization&&) noexcept;
  SpdFactorization& operator=(SpdFactorization&&) noexcept;
  /// `few_solves`: the factor will be used for a handful of solves only (the linear methods'
  /// basis), so Eigen's SimplicialLLT is used, which factorises ~20 % faster here and solves ~2x
  /// slower than CHOLMOD.
  void compute(const SparseMatrix& A, bool few_solves = false);
  Eigen::MatrixXd solve(const Eigen::MatrixXd& B) const;
  Eigen::Index rows() const { return n_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  Eigen::Index n_ = 0;
};

/// Splits the vertex set into constrained and free vertices for hard constraints.
struct FreeSet {
  std::vector<int> free;                               ///< free vertex ids, ascending
  std::vector<int> index;                              ///< vertex id → row in the free system, −1 when constrained
  SparseMatrix restrict(const SparseMatrix& A) const;  ///< A_ff
  /// [L̄ diag(ω) L̄]_ff for a symmetric L̄ (compressed, sorted), assembled directly by Gustavson's
  /// column-by-column product — about 3x faster than forming L̄ΩL̄ and restricting it.
  SparseMatrix restricted_bilaplacian(const SparseMatrix& Lbar, const Eigen::VectorXd& omega) const;
  Eigen::MatrixXd gather(const Eigen::MatrixXd& full) const;
  void scatter(const Eigen::MatrixXd& rows, Eigen::MatrixXd& full) const;
  static FreeSet from_constrained(Eigen::Index n, const std::vector<char>& constrained);
};

/// Right-preconditioned GMRES for K s = r on n×3 blocks seen as one vector (so an operator that
/// couples the coordinates is allowed), s = M⁻¹ y: minimises ‖r − K s‖ over the Krylov space of
/// K M⁻¹ started at s = 0. Stops at ‖r − K s‖ ≤ forcing·‖r‖, after max_iterations, or when
/// out_of_time() says so (checked after the first iteration).
struct GmresResult {
  Eigen::MatrixXd s;   ///< the step
  Eigen::MatrixXd Ks;  ///< K s (from the Arnoldi relation)
  int iterations = 0;
  double relative_residual = 1;
};
GmresResult gmres(const std::function<Eigen::MatrixXd(const Eigen::MatrixXd&)>& K,
                  const std::function<Eigen::MatrixXd(const Eigen::MatrixXd&)>& M_inverse, const Eigen::MatrixXd& r,
                  int max_iterations, double forcing, const std::function<bool()>& out_of_time = {});

/// The rotation R maximising trace(Rᵀ M) for M = Σ w y xᵀ (the best fit y ≈ R x), by Horn's
/// quaternion method; always proper, the identity for M = 0.
Eigen::Matrix3d best_rotation(const Eigen::Matrix3d& M);

/// Connected components by vertex (component id per vertex).
std::vector<int> vertex_components(const TriMesh& mesh, int* count);

}  // namespace fires::geometry::deformation_detail
