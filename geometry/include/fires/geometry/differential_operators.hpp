// fires/geometry/differential_operators.hpp — intrinsic gradient and divergence (§1.2).
//
// Per triangle T the gradient of a piecewise-linear f is ∇_T f = Σ_{k∈T} ω_T^{X_k} f(X_k)
// (eqs. 1.6–1.8; ω_T^{X_k} is the gradient of the hat function of X_k on T). The vertex
// gradient averages the incident triangles weighted by area (eq. 1.5), in matrix form
// ∇_M f ≈ W f with W = D·Ws (eqs. 1.9–1.10), one sparse n×n matrix per component x, y, z.
// The divergence of a vertex vector field uses the same matrices (eqs. 1.11–1.12):
// div_M V ≈ W·V = W^x V^x + W^y V^y + W^z V^z.
// Zero-area triangles have no defined gradient and contribute nothing (weight A_T = 0).
#pragma once

#include <Eigen/Core>

#include "fires/geometry/coordinates.hpp"
#include "fires/geometry/mesh.hpp"

namespace fires::geometry {

/// Per-face gradient operator: a 3F × n matrix; rows 3f, 3f+1, 3f+2 give the x, y, z
/// components of ∇_T f on face f (eq. 1.8). Rows of zero-area faces are zero.
SparseMatrix face_gradient_matrix(const TriMesh& mesh);

/// The matrices W^x, W^y, W^z of eq. 1.9.
struct VertexGradient {
  SparseMatrix Wx, Wy, Wz;
  const SparseMatrix& operator[](int c) const { return c == 0 ? Wx : (c == 1 ? Wy : Wz); }
};

/// Assembles eq. 1.10 (divided by the ring area, eq. 1.5). Precondition: compact mesh;
/// throws std::invalid_argument otherwise.
VertexGradient vertex_gradient(const TriMesh& mesh);

/// ∇_M f at every vertex, n × 3 (eq. 1.9).
Eigen::MatrixX3d gradient(const VertexGradient& W, const Eigen::VectorXd& f);
/// div_M V at every vertex for a vertex field V (n × 3), eq. 1.12.
Eigen::VectorXd divergence(const VertexGradient& W, const Eigen::MatrixX3d& V);

}  // namespace fires::geometry
