// fires/render/mesh_fields.hpp — MeshData from the geometry library's meshes, with the App. A
// per-vertex fields computed by the geometry library itself (so what is drawn and what is
// printed for a picked vertex are the library's numbers).
//
// Fields: MeanCurvature = geometry::mean_curvature (H = κ1 + κ2, eq. 1.26: a sphere of radius R
// has H = 2/R), GaussianCurvature = geometry::gaussian_curvature (angle deficit / A_i),
// Area = geometry::vertex_areas (mixed Voronoi), Operator = ‖(L X)_i‖ for a Laplacian chosen by
// the caller (default: cotangent weights, geometric normalisation, where ‖L X‖ = |H|).
#pragma once

#include <vector>

#include "fires/geometry/laplacian.hpp"
#include "fires/geometry/mesh.hpp"
#include "fires/geometry/mesh_io.hpp"
#include "fires/render/scene.hpp"

namespace fires::render {

/// Positions, triangles and vertex normals (geometry::vertex_normals) of a compact mesh.
MeshData mesh_data(const geometry::TriMesh& mesh);
/// The polygons of `faces` (e.g. a quad file's faces) over the positions and normals of `mesh`,
/// whose vertices must be the soup's points (same count and order). Throws std::invalid_argument
/// when the counts differ or a face index is out of range.
MeshData mesh_data(const geometry::TriMesh& mesh, const std::vector<std::vector<int>>& faces);

/// ‖(L X)_i‖ per vertex.
std::vector<float> operator_magnitude(const geometry::TriMesh& mesh, const geometry::LaplacianOptions& options = {});

/// Sets the MeanCurvature, GaussianCurvature and Area fields, and Operator = operator_magnitude
/// with the default Laplacian unless `operator_values` (one per vertex) is given.
void add_app_a_fields(MeshData& data, const geometry::TriMesh& mesh,
                      const std::vector<float>* operator_values = nullptr);

}  // namespace fires::render
