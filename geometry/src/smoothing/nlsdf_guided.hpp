// Internal pieces of NL-SDF's default ("guided") similarity weights (nlsdf.hpp): the guide — a
// Taubin-smoothed copy of the input —, its vertex normals, the weights W_ij they give, and the
// step-1 system on graph weights with its blocked Jacobi-preconditioned conjugate gradient.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "fires/geometry/coordinates.hpp"
#include "fires/geometry/mesh.hpp"

namespace fires::geometry::detail {

/// One-rings in compressed form: the neighbours of vertex i are nbr[start[i]] … nbr[start[i + 1] − 1].
struct VertexRings {
  std::vector<int> start, nbr;
  int degree(int i) const { return start[i + 1] - start[i]; }
};
VertexRings vertex_rings(const TriMesh& mesh);

/// Taubin's λ|μ smoothing (`steps` pairs of umbrella steps, λ > 0 > μ); rows with is_fixed[i]
/// stay where they are.
Eigen::MatrixXd taubin_smoothed(const VertexRings& rings, const Eigen::MatrixXd& x, const std::vector<char>& is_fixed,
                                int steps, double lambda, double mu);

/// Area-weighted unit vertex normals of `mesh`'s faces at the positions x ((0, 0, 1) where no
/// face around a vertex has an area).
Eigen::MatrixXd vertex_normals_at(const TriMesh& mesh, const Eigen::MatrixXd& x);

/// The symmetric step-1 matrix A = diag(m) + τ'(diag(Σ_j K_ij) − K) on the one-rings, with
/// K_ij = exp(−‖n_i − n_j‖²/σ), the row scales s_i = (neighbours counted) / Σ_j K_ij (so each
/// row's weights have mean 1, as in nlsdf.hpp), m_i = 1/(s_i D_i) and τ' = τ·ρ (ρ: the graph
/// weights' scale). Pairs with a fixed vertex get K_ij = 0: the one-sided δ of a fixed rim is no
/// curvature (common.hpp), so it must not diffuse into the interior as a Dirichlet source — the
/// free vertices' H⃗ diffuses with no flux across the rim, and fixed rows keep their values.
class GuidedStep1 {
 public:
  GuidedStep1(const VertexRings& rings, const Eigen::MatrixXd& normals, const std::vector<char>& is_fixed, double sigma,
              double tau_scaled, const Eigen::VectorXd& D);
  /// m: the right-hand side of a step is diag(m)·H^k.
  const Eigen::VectorXd& mass() const { return mass_; }
  /// A as a sparse matrix, for a solver other than solve().
  SparseMatrix matrix() const;
  /// A X = B on the rows with is_fixed 0; fixed rows of X keep their values and X warm-starts.
  /// Conjugate gradient with the Jacobi preconditioner, all columns per pass over the rings,
  /// until every column's Jacobi-scaled residual ‖r‖_{diag(A)⁻¹} ≤ tolerance·‖b‖_{diag(A)⁻¹}
  /// (b: the free rows' right-hand side) — scale-free per row, so a vertex whose weights are
  /// tiny is solved as accurately as any other. Returns the iterations; throws SolverError
  /// after max_iterations or on a non-finite result.
  int solve(const Eigen::MatrixXd& B, Eigen::MatrixXd& X, const std::vector<char>& is_fixed, double tolerance,
            int max_iterations) const;

 private:
  const VertexRings& rings_;
  std::vector<double> coupling_;  // τ'·K_ij per ring entry
  Eigen::VectorXd mass_, diag_;
};

/// (U_ff² + λI) X = B, U the graph Laplacian of eq. 1.20 (D = I) restricted to the vertices with
/// is_fixed 0 — the normal equations of NL-SDF step 2 with that Laplacian. Its spectrum lies in
/// [λ, (2·max degree)² + λ] whatever the triangles, so Jacobi-preconditioned CG (all three
/// columns per pass) converges without a factorisation. B and X are n × 3: fixed rows of B are
/// ignored, those of X left alone; free rows of X warm-start and receive the solution. Returns
/// the iterations; throws SolverError after max_iterations or on a non-finite result.
int solve_squared_graph_laplacian(const VertexRings& rings, const std::vector<char>& is_fixed, double lambda,
                                  const Eigen::MatrixXd& B, Eigen::MatrixXd& X, double tolerance, int max_iterations);

}  // namespace fires::geometry::detail
