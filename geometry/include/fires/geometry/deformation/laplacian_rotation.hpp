// fires/geometry/deformation/laplacian_rotation.hpp — Laplacian coordinates that rotate with the
// surface (§2.3.4, eqs. 2.74–2.77) and the local shape matching of the alternating method (§2.3.3).
//
// The rest Laplacian coordinate β_i of a vertex is written once, on the rest mesh, as a
// combination of its incident triangles' normals, Σ_f μ_f (X_b − X_i) × (X_c − X_i) = β_i
// (eqs. 2.74/2.75, f = (i, b, c) in face order). The 3 × |faces| system is underdetermined (the
// thesis calls it overdetermined); μ is its minimum-norm solution (the SVD pseudo-inverse,
// computed as Aᵀ(AAᵀ)⁺β). Where the normals cannot represent β_i — a boundary vertex of a flat
// region, whose one-sided Laplacian lies in the plane — the remainder is written on the one-ring
// edge vectors X_j − X_i, which rotate with the ring as the normals do. On a deformed mesh Y the
// same coefficients give d_i(Y) (eq. 2.76), and β̂_i = |β_i| d_i/|d_i| (eq. 2.77): d_i(X) = β_i
// exactly, and a rigid rotation R of a one-ring gives R β_i. See docs/thesis-readings.md,
// "Deformation".
#pragma once

#include <Eigen/Core>
#include <vector>

#include "fires/geometry/coordinates.hpp"
#include "fires/geometry/mesh.hpp"

namespace fires::geometry {

class RotatedLaplacianCoordinates {
 public:
  /// `rest` are the rest positions, `beta` the rest Laplacian coordinates to carry along (one row
  /// per vertex; any Laplacian). Precondition: compact mesh, sizes match (std::invalid_argument).
  RotatedLaplacianCoordinates(const TriMesh& mesh, const Coordinates& rest, const Eigen::MatrixXd& beta);

  /// β̂(Y) of eqs. 2.76–2.77 for positions Y (n × 3).
  Eigen::MatrixXd evaluate(const Eigen::MatrixXd& Y) const;

  /// Prepares jacobian_product() at Y and returns β̂(Y).
  Eigen::MatrixXd linearize(const Eigen::MatrixXd& Y);
  /// J V: the derivative of β̂ at the last linearize() point in the direction V (n × 3).
  Eigen::MatrixXd jacobian_product(const Eigen::MatrixXd& V) const;

  /// max_i |d_i(X) − β_i| / max_i |β_i|: how exactly the rest coordinates are represented
  /// (≈ 1e-15 unless a one-ring is degenerate).
  double rest_representation_error() const { return rest_error_; }

 private:
  struct Term {
    int a, b;  // face term: (Y_a − Y_i) × (Y_b − Y_i); edge term: b = −1, Y_a − Y_i
    double coefficient;
  };
  Eigen::Vector3d d(const Eigen::MatrixXd& Y, int i) const;
  std::vector<int> start_;  // CSR over vertices
  std::vector<Term> terms_;
  Eigen::VectorXd beta_norm_;
  Eigen::MatrixXd beta_;
  // linearisation state
  Eigen::MatrixXd y_, d_;
  double rest_error_ = 0;
};

/// Local shape matching (§2.3.3 STEP 1): per vertex, the rotation R_i and isotropic scale s_i
/// that best map its rest one-ring edges X_j − X_i onto the deformed ones Y_j − Y_i in the
/// weighted least-squares sense (weights ≥ 0, e.g. clamped cotangents; uniform where they sum to
/// zero), and returns s_i R_i β_i for every vertex (R_i β_i without the scale).
class LocalShapeMatching {
 public:
  LocalShapeMatching(const TriMesh& mesh, const Coordinates& rest, const SparseMatrix& Lbar,
                     const Eigen::MatrixXd& beta, bool with_scale = true);
  Eigen::MatrixXd evaluate(const Eigen::MatrixXd& Y) const;

 private:
  std::vector<int> start_, neighbour_;
  std::vector<double> weight_;
  Eigen::MatrixXd rest_, beta_;
  std::vector<double> rest_sq_;  // Σ w |e|² per vertex
  bool with_scale_ = true;
};

}  // namespace fires::geometry
