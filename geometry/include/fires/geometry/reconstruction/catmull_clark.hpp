// fires/geometry/reconstruction/catmull_clark.hpp — Catmull–Clark subdivision with sharp creases,
// darts and corners (thesis §6.3), through OpenSubdiv 3.5 (Far::TopologyRefiner).
//
// The crease rules are OpenSubdiv's (DeRose–Kass–Truong 1998, which extend Hoppe et al. 1994): an
// infinitely sharp edge's child point is its midpoint, a vertex with two sharp edges moves by the
// cubic B-spline rule (a + 6v + b)/8 along them, a vertex with more than two is a corner and
// stays put, a vertex with one sharp edge (a dart) takes the smooth rule, and a semi-sharp edge of
// sharpness k follows the sharp rules for k levels, then blends to smooth. Mesh boundaries are
// infinitely sharp creases; with `boundary_corners` a boundary vertex in a single face is a corner.
//
// Also here: the limit-surface positions of the control vertices (OpenSubdiv's limit masks) and
// the control points whose limit surface passes through given points (interpolating_cage), which
// keep a Catmull–Clark surface on the data instead of shrinking away from it.
#pragma once

#include <vector>

#include "fires/geometry/coordinates.hpp"
#include "fires/geometry/reconstruction/control_mesh.hpp"

namespace fires::geometry {

struct CatmullClarkOptions {
  /// Boundary vertices that belong to a single face are corners (OpenSubdiv
  /// VTX_BOUNDARY_EDGE_AND_CORNER); false: EDGE_ONLY.
  bool boundary_corners = true;
  /// Chaikin's rule for the sharpness of semi-sharp creases at each level (OpenSubdiv
  /// CREASE_CHAIKIN); false: the uniform rule (sharpness − 1 per level).
  bool chaikin_creases = false;
  /// Move the vertices of the last level onto the limit surface (OpenSubdiv limit masks). The
  /// last level must be all quads: true after at least one level, or for an all-quad cage.
  bool project_to_limit = false;
  /// Fill Refinement::edge_chains.
  bool track_edges = false;
};

struct Refinement {
  /// The refined cage: all quads after one level or more. Its creases are the refined sharp
  /// edges with their remaining sharpness (infinitely sharp ones stay kInfinitelySharp), and its
  /// corners the children of tagged corners, so refining it further continues the same surface.
  ControlMesh mesh;
  std::vector<int> vertex_image;  ///< per cage vertex: its child vertex in `mesh`
  std::vector<int> face_origin;   ///< per refined face: the cage face it lies in
  /// With track_edges: per cage edge (control_mesh_edges order, from its smaller vertex index to the
  /// larger) the refined vertices along its image, ends included (2^levels + 1 of them).
  std::vector<std::vector<int>> edge_chains;
  /// The per-vertex values given to refine_catmull_clark, refined (and limit-projected) like a
  /// coordinate; empty when none were given.
  std::vector<double> values;
};

/// `levels` (≥ 0) uniform Catmull–Clark steps. Throws MeshInputError when check_control_mesh()
/// rejects the cage, std::invalid_argument for levels < 0 or project_to_limit on a cage that is
/// not all quads with levels = 0, and std::runtime_error when OpenSubdiv refuses the topology.
/// `vertex_values` (one per cage vertex, optional) are refined with the positions.
Refinement refine_catmull_clark(const ControlMesh& cage, int levels, const CatmullClarkOptions& options = {},
                                const std::vector<double>* vertex_values = nullptr);
/// refine_catmull_clark(...).mesh.
ControlMesh catmull_clark(const ControlMesh& cage, int levels, const CatmullClarkOptions& options = {});

/// M with (M P)_i = the limit-surface point of control vertex i for control points P (the rows are
/// OpenSubdiv's limit masks; each sums to 1). The cage must be all quads (std::invalid_argument).
SparseMatrix limit_matrix(const ControlMesh& cage, const CatmullClarkOptions& options = {});
/// M · cage.points.
std::vector<Vec3> limit_positions(const ControlMesh& cage, const CatmullClarkOptions& options = {});

/// The cage with control points P solving M P = cage.points (same faces, creases and corners):
/// its limit surface passes through every point of `cage` at that vertex's limit position. Sparse
/// LU; throws SolverError when M is singular, std::invalid_argument when the cage is not all quads.
/// `vertex_values`, when given, are replaced by their control values the same way (so that their
/// limit interpolates them too).
ControlMesh interpolating_cage(const ControlMesh& cage, const CatmullClarkOptions& options = {},
                               std::vector<double>* vertex_values = nullptr);

}  // namespace fires::geometry
