// fires/geometry/remesh/features.hpp — sharp features of a triangle mesh for remeshing (§2.2.2).
//
// A feature edge is a boundary edge or an edge whose dihedral angle (the angle between the
// normals of its two faces; 0 on a flat surface) exceeds the feature angle and that belongs to a
// connected set of such edges that has at least `min_edges` edges and at most one end or turn
// sharper than the feature angle per ten edges: on scanned surfaces noise makes short or
// zigzagging sets of sharp edges, which are not features. The feature edges form
// polylines; the polylines' end points and branch points (a vertex with 1 or ≥ 3 feature edges)
// and the points where a polyline turns by more than the feature angle are corners. Corners are
// never moved or removed by the remesher, so they are never rounded.
//
// The remesher keeps every output feature vertex on the input's polylines: corners stay where
// they are, the other feature vertices slide along their polyline (projected back onto it) and
// may be removed along it. Optionally (a non-negative `tolerance`) the vertices that a
// Douglas–Peucker simplification of each polyline keeps are pinned too (kept and never moved),
// so that the output's feature edges also stay within the tolerance of the input's polylines.
#pragma once

#include <cstdint>
#include <vector>

#include "fires/geometry/mesh.hpp"

namespace fires::geometry {

/// What a vertex is to the remesher (the order matters: a larger value is more constrained).
enum class FeatureRole : std::uint8_t {
  Free = 0,    ///< not on a feature: moves in its tangent plane
  Slide = 1,   ///< on a feature polyline: moves along it, may be removed along it
  Pinned = 2,  ///< a polyline vertex kept by the optional Douglas–Peucker simplification: fixed
  Corner = 3,  ///< polyline end, branch or sharp turn: fixed
};

struct FeatureOptions {
  double angle_deg = 44.0;  ///< dihedral angle above which an edge is a feature, degrees (0, 180)
  int min_edges = 10;       ///< smallest connected set of sharp edges that is a feature
  /// Douglas–Peucker tolerance for pinning polyline vertices, absolute (mesh units); 0 pins every
  /// vertex where a polyline bends at all; negative pins none (only the corners are fixed).
  double tolerance = -1.0;
};

struct MeshFeatures {
  std::vector<std::uint8_t> edge;  ///< per edge idx(): 1 = feature edge (sharp or boundary)
  std::vector<FeatureRole> role;   ///< per vertex idx()
  /// Chains of vertex indices along feature edges between corners; a closed loop without a
  /// corner starts and ends at the same (pinned) vertex.
  std::vector<std::vector<int>> polylines;
  std::size_t sharp_edges = 0, boundary_edges = 0, corners = 0, pinned = 0;

  std::size_t feature_edges() const { return sharp_edges + boundary_edges; }
};

/// Dihedral angle of every edge in radians (0 for boundary edges and for edges next to a
/// zero-area face). Index = edge idx().
std::vector<double> dihedral_angles(const TriMesh& mesh);

/// Detects the feature edges, corners and pinned vertices. Throws std::invalid_argument for a
/// feature angle outside (0, 180) or a non-finite tolerance. Works on meshes with deleted
/// elements too (deleted elements are ignored).
MeshFeatures detect_features(const TriMesh& mesh, const FeatureOptions& options = {});

/// A sector at a vertex: the surface angle between two consecutive feature edges around it
/// (the sum of the face angles at the vertex between them). A triangle inside a sector narrower
/// than θ has an angle below θ at that vertex whatever the remesher does.
struct FeatureSector {
  int vertex = -1;
  double angle = 0;        ///< radians
  std::vector<int> faces;  ///< the faces inside the sector (their corner at `vertex`)
};
/// Sectors narrower than `max_angle` (radians) at vertices with at least two feature edges,
/// given the features found by detect_features on the same mesh.
std::vector<FeatureSector> narrow_feature_sectors(const TriMesh& mesh, const MeshFeatures& features, double max_angle);

}  // namespace fires::geometry
