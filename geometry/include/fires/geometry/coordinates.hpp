// fires/geometry/coordinates.hpp — the linear-algebra view of a mesh shared by all operators.
//
// Operators work on Eigen matrices indexed by OpenMesh vertex index: positions as an n×3
// matrix (one row per vertex, columns x, y, z) and sparse n×n operator matrices. The three
// coordinates are separate right-hand sides of one system (§1.6: flows are separable).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/SparseCore>

#include "fires/geometry/mesh.hpp"

namespace fires::geometry {

/// Column-major sparse matrix used by every operator (Laplacians, gradients, system matrices).
using SparseMatrix = Eigen::SparseMatrix<double>;
/// One row per vertex, columns x, y, z.
using Coordinates = Eigen::Matrix<double, Eigen::Dynamic, 3>;

/// Vertex positions as an n×3 matrix. Precondition: no deleted vertices (garbage collected).
/// Throws std::invalid_argument when the mesh still holds deleted elements.
Coordinates vertex_positions(const TriMesh& mesh);
/// Writes the rows of `x` back as vertex positions; throws std::invalid_argument on a size
/// mismatch or when a row is not finite (so a failed solve never corrupts the mesh).
void set_vertex_positions(TriMesh& mesh, const Coordinates& x);

/// Throws std::invalid_argument when the mesh has deleted (not yet garbage-collected)
/// elements: every operator indexes vertices by idx() and needs a compact mesh.
void require_compact(const TriMesh& mesh, const char* who);

inline Vec3 to_vec3(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
inline Eigen::Vector3d to_eigen(const Vec3& v) { return {v[0], v[1], v[2]}; }

}  // namespace fires::geometry
