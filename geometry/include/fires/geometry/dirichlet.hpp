// fires/geometry/dirichlet.hpp — Dirichlet constraints for the linear systems of the flows.
//
// §1.3: L is singular (rank N_v − k, eq. 1.24); prescribing the values at a set of vertices
// and moving their columns to the right-hand side makes the systems non-singular. Given
// A x = b with x_c fixed, the free unknowns solve A_ff x_f = b_f − A_fc x_c.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "fires/geometry/coordinates.hpp"

namespace fires::geometry {

class DirichletProblem {
 public:
  /// Splits square A (n × n) by the constrained indices (any order, duplicates ignored).
  /// Throws std::invalid_argument for a non-square A or an index outside [0, n).
  DirichletProblem(const SparseMatrix& A, const std::vector<int>& constrained);

  /// A_ff: the system left for the free unknowns.
  const SparseMatrix& free_matrix() const { return a_ff_; }
  /// b_f − A_fc x_c for an n × k right-hand side b and the full-size values x (only the
  /// constrained rows of x are read).
  Eigen::MatrixXd reduced_rhs(const Eigen::MatrixXd& b, const Eigen::MatrixXd& x) const;
  /// Full-size solution: free rows from x_free, constrained rows from x.
  Eigen::MatrixXd expand(const Eigen::MatrixXd& x_free, const Eigen::MatrixXd& x) const;

  const std::vector<int>& free_indices() const { return free_; }
  const std::vector<int>& constrained_indices() const { return constrained_; }
  Eigen::Index size() const { return n_; }

 private:
  Eigen::Index n_ = 0;
  std::vector<int> free_, constrained_;
  SparseMatrix a_ff_, a_fc_;
};

/// Indices of boundary vertices (the usual Dirichlet set of an open mesh).
std::vector<int> boundary_vertices(const TriMesh& mesh);

}  // namespace fires::geometry
