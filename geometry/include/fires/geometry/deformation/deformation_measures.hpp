// fires/geometry/deformation/deformation_measures.hpp — how much a deformation distorts a mesh.
//
// All compare the rest positions X with deformed positions Y of the same connectivity.
#pragma once

#include <vector>

#include "fires/geometry/coordinates.hpp"
#include "fires/geometry/mesh.hpp"

namespace fires::geometry {

struct DeformationDistortion {
  double edge_length_change_rms_pct = 0;  ///< 100·sqrt(mean_e ((ℓ′ − ℓ)/ℓ)²) over all edges
  double edge_length_change_max_pct = 0;  ///< 100·max_e |ℓ′ − ℓ|/ℓ
  double normal_change_deg_mean = 0;      ///< mean angle between rest and deformed face normals
  double dihedral_change_deg_mean = 0;    ///< mean |θ′ − θ| of the interior edges' dihedral angles
                                          ///< (rotation-invariant: the detail the surface lost)
  double area_change_pct = 0;             ///< 100·(A′ − A)/A
};
/// Throws std::invalid_argument when Y has the wrong size or the mesh has no edges.
DeformationDistortion deformation_distortion(const TriMesh& mesh, const Coordinates& rest, const Coordinates& Y);

/// The as-rigid-as-possible energy of Y against X (Sorkine & Alexa 2007): Σ_i min_{R_i ∈ SO(3)}
/// Σ_{j∈N(i)} w_ij |(Y_j − Y_i) − R_i (X_j − X_i)|² with w_ij = max(0, ½(cot α_ij + cot β_ij)) of
/// the rest mesh — the energy CGAL's Surface_mesh_deformation ORIGINAL_ARAP minimises, negative
/// cotangent weights clamped to zero as CGAL does (with them the sum is not an energy: on a scanned
/// mesh the negative terms can outweigh the rest). Units: m².
double arap_energy(const TriMesh& mesh, const Coordinates& rest, const Coordinates& Y);

/// max_h |Y_h − T X_h| (metres) over the handle vertices.
double max_handle_error(const Coordinates& rest, const Coordinates& Y, const std::vector<int>& handle,
                        const Eigen::Affine3d& T);

}  // namespace fires::geometry
