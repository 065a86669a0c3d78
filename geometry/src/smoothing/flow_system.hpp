// Internal helpers shared by the smoothing flows.
#pragma once

#include <chrono>
#include <memory>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "fires/geometry/coordinates.hpp"
#include "fires/geometry/dirichlet.hpp"
#include "fires/geometry/solvers.hpp"

namespace fires::geometry::detail {

/// A X = B with the rows of `fixed` prescribed (Dirichlet), factorised once.
class ConstrainedSystem {
 public:
  ConstrainedSystem(const SparseMatrix& A, const std::vector<int>& fixed, bool spd, const SolverOptions& options)
      : solver_(options) {
    if (!fixed.empty()) {
      problem_.emplace(A, fixed);
      solver_.compute(problem_->free_matrix(), spd);
    } else {
      solver_.compute(A, spd);
    }
  }
  /// Full-size solution; fixed rows are copied from `x` (which also warm-starts Krylov solvers).
  Eigen::MatrixXd solve(const Eigen::MatrixXd& B, const Eigen::MatrixXd& x) {
    if (!problem_) return solver_.solve(B, &x);
    const Eigen::MatrixXd rhs = problem_->reduced_rhs(B, x);
    Eigen::MatrixXd guess(rhs.rows(), rhs.cols());
    const auto& fr = problem_->free_indices();
    for (std::size_t k = 0; k < fr.size(); ++k) guess.row(k) = x.row(fr[k]);
    return problem_->expand(solver_.solve(rhs, &guess), x);
  }
  /// Same, with zero prescribed values (for correction directions).
  Eigen::MatrixXd solve_homogeneous(const Eigen::MatrixXd& B) {
    const Eigen::MatrixXd zero = Eigen::MatrixXd::Zero(B.rows(), B.cols());
    return solve(B, zero);
  }
  LinearSolver& solver() { return solver_; }

 private:
  LinearSolver solver_;
  std::optional<DirichletProblem> problem_;
};

/// The checks every flow makes of its step count and time step (tau 0: chosen by the flow).
/// Throws std::invalid_argument naming the method.
inline void require_steps(const std::string& method, int iterations, double tau) {
  if (iterations < 1) throw std::invalid_argument(method + ": iterations must be at least 1");
  if (!(tau >= 0) || !std::isfinite(tau)) throw std::invalid_argument(method + ": tau must be a non-negative number");
}

inline std::vector<int> fixed_vertices(const TriMesh& mesh, bool fix_boundary) {
  return fix_boundary ? boundary_vertices(mesh) : std::vector<int>{};
}

class Stopwatch {
 public:
  double seconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }

 private:
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

}  // namespace fires::geometry::detail
