// fires/geometry/deformation/vertex_selection.hpp — picking the fixed and handle regions of a
// deformation (meshproc deform's SEL, the deformation panel's region tools).
#pragma once

#include <vector>

#include "fires/geometry/mesh.hpp"

namespace fires::geometry {

/// Ids of the vertices within distance r of c (r ≥ 0; throws std::invalid_argument otherwise).
std::vector<int> vertices_in_sphere(const TriMesh& mesh, const Vec3& c, double r);
/// Ids of the vertices inside the axis-aligned box spanned by corners a and b (any order).
std::vector<int> vertices_in_box(const TriMesh& mesh, const Vec3& a, const Vec3& b);
/// Ids of the vertices whose coordinate `axis` (0, 1, 2) lies in [lo, hi] of the mesh's extent
/// along it, as fractions (e.g. 0, 0.1 for the bottom tenth). Throws std::invalid_argument on a
/// bad axis or range.
std::vector<int> vertices_in_slab(const TriMesh& mesh, int axis, double lo, double hi);

}  // namespace fires::geometry
