// fires/geometry/vertex_area.hpp — per-face and per-vertex areas.
//
// The vertex area A_i is the measure the Laplacian divides by (D_ii = 1/(2A_i), eq. 1.18).
// Default: Meyer et al.'s mixed Voronoi area (Voronoi region inside non-obtuse triangles,
// half/quarter of the triangle at obtuse ones), which tiles the surface exactly. The thesis's
// §1.1 barycentric area (midpoints joined to barycentres: one third of each triangle) is
// available too.
#pragma once

#include <Eigen/Core>

#include "fires/geometry/mesh.hpp"

namespace fires::geometry {

enum class VertexAreaKind {
  MixedVoronoi,  ///< Meyer, Desbrun, Schröder, Barr 2003 (obtuse-safe)
  Barycentric,   ///< §1.1: one third of every incident triangle
};

/// Area of each face (index = face idx()). Polygons are not supported: triangles only.
/// Precondition: compact mesh (no deleted elements); throws std::invalid_argument otherwise.
Eigen::VectorXd face_areas(const TriMesh& mesh);

/// Area A_i of each vertex (index = vertex idx()); the areas sum to the surface area.
/// Zero-area faces contribute nothing; a vertex whose every face has zero area (or an isolated
/// vertex) gets a floor of 1e-12 × the mean face area (or 1e-300 on an all-degenerate mesh) so
/// that 1/A_i stays finite. Throws std::invalid_argument on a non-compact mesh.
Eigen::VectorXd vertex_areas(const TriMesh& mesh, VertexAreaKind kind = VertexAreaKind::MixedVoronoi);

}  // namespace fires::geometry
