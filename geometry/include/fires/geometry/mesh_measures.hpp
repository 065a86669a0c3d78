// fires/geometry/mesh_measures.hpp — global measures: volume (eq. 1.30), edge lengths, area.
#pragma once

#include "fires/geometry/mesh.hpp"

namespace fires::geometry {

/// Enclosed volume by eq. 1.30, V = 1/6 Σ_k γ_k · N_k with γ_k the face centroid and N_k the
/// face's cross-product normal (twice its area times the unit normal); equals the signed
/// tetrahedron sum 1/6 Σ X1·(X2×X3). Positive for a closed, outward-oriented mesh; meaningful
/// for closed meshes only (an open mesh gives the volume of the cone to the origin).
double volume(const TriMesh& mesh);

/// Total surface area.
double surface_area(const TriMesh& mesh);

struct EdgeLengthStats {
  double mean = 0;  ///< ē, used by eqs. 1.45 and 2.36
  double min = 0;   ///< used by eq. 1.44
  double max = 0;
};
/// Edge length statistics over all edges; zeros for a mesh without edges.
EdgeLengthStats edge_lengths(const TriMesh& mesh);

/// Length of the bounding-box diagonal (0 for an empty mesh).
double bounding_box_diagonal(const TriMesh& mesh);

}  // namespace fires::geometry
