// fires/geometry/reconstruction/triquadrification.hpp — from the polyline mesh to the Base Mesh
// (thesis §6.1): every face with five or more edges is split into quads (and one triangle when
// its edge count is odd).
//
// For a face with n ≥ 5 edges (§6.1, Fig. 6.1, 6.2):
//   (a) its quad-face Q′ and the Coons patch on Q′ (coons_patch.hpp: the four vertices with the
//       smallest internal angle, sides = the chains of polylines between them);
//   (b) greedy splitting (§6.1.1): among the quads of four consecutive vertices v_i..v_{i+3} whose
//       new edge v_{i+3}–v_i does not join two vertices of the same Q′ side (its parametric
//       segment would run along the boundary), cut off the one whose least-squares plane (fitted
//       to its polylines' points and the new edge's chord) has the normal closest in angle to the
//       whole face's least-squares normal (|cos|, so orientation does not matter); repeat on the
//       remaining (n − 2)-gon while it has five or more edges (if every candidate joins one side,
//       the best of all is taken). Even n gives (n − 2)/2 quads, odd n (n − 3)/2 quads and one
//       triangle;
//   (c) new polylines (§6.1.2) sample Q′'s patch along the parameter segment between the (u, v) of
//       their end vertices (NewPolylines::Coons, V1), or run straight between them
//       (NewPolylines::Straight, V2, §6.4.2). Either way they are not drawn curves (V2 never fits
//       them). Sample count: the mean point count of the face's polylines (at least 3).
// Faces with four edges or fewer are copied as they are.
#pragma once

#include "fires/geometry/polyline_mesh.hpp"
#include "fires/geometry/reconstruction/refined_mesh.hpp"

namespace fires::geometry {

enum class NewPolylines { Coons, Straight };

struct TriquadrificationOptions {
  NewPolylines polylines = NewPolylines::Coons;
  /// Where the internal angle of a vertex is measured (coons_patch.hpp's face_internal_angles).
  double tangent_fraction = 0.1;
};

struct TriquadrificationReport {
  int split_faces = 0;  ///< faces with five or more edges
  int new_edges = 0;
  int quads = 0, triangles = 0;  ///< faces of the Base Mesh made by the splits
};

/// The Base Mesh of a network. Throws MeshInputError when the network fails validate() or has no
/// face (refined_mesh_from_network).
RefinedMesh triquadrify(const PolylineMesh& network, const TriquadrificationOptions& options = {},
                        TriquadrificationReport* report = nullptr);

/// The unit normal of the least-squares plane through `points` (the eigenvector of the smallest
/// eigenvalue of their covariance); (0, 0, 1) for fewer than three points.
Eigen::Vector3d least_squares_plane_normal(const std::vector<Eigen::Vector3d>& points);

}  // namespace fires::geometry
