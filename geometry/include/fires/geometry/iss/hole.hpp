// fires/geometry/iss/hole.hpp — hole creation (thesis §5.1.2, §5.2.2, Fig. 5.3).
//
// The person draws a convex closed curve, the border of the hole.
//   - Zero intersections with the network: the hole lies in one n-sided face. The Coons patch
//     of the face's quad-face Q′ (coons_patch.hpp, §6.1.2) is built, the parameters (ū, v̄) of the
//     hole's centroid C̄ (arc-length weighted) are found by the hybrid Newton method of §5.2.2
//     (grid-search start), and n polylines are generated along the straight parameter lines from
//     (ū, v̄) to each face vertex's parameters, from the vertex to where the line meets the hole
//     curve (the hole curve mapped into the parameter square point by point with the same
//     Newton method). They become n new generated curves; the hole curve is split at the n
//     meeting points; the face is replaced by n four-sided faces [face side k, radial k+1,
//     hole arc k, radial k] and the hole is a new border (Fig. 5.3 b: n = 5).
//     Each radial ends exactly at the face vertex and on the drawn hole curve: the patch points
//     are moved by a linear blend of the two end offsets (the patch is a guess of the surface,
//     the drawn curve is not on it).
//   - One or more intersections: the faces are split as by curve insertion (no closures), then
//     the faces inside the hole curve (in the projection on its least-squares plane) and the
//     edges and vertices inside are deleted (Fig. 5.3 d).
// "Convex" is checked as what the construction needs: every parameter line from the centroid
// meets the hole curve exactly once, in the order of the face's vertices (star-shaped about
// C̄ in the parameter square). Transactional; throws IssRejection (kHole, or insertion's rules).
#pragma once

#include "fires/geometry/iss/insert.hpp"

namespace fires::geometry::iss {

struct HoleResult {
  PolylineMesh mesh;
  CurveId hole_curve = 0;
  std::vector<CurveId> radials;           ///< zero intersections: one generated curve per face vertex
  FaceIndex face = kNoIndex;              ///< zero intersections: the face the hole was cut in
  Eigen::Vector2d centroid_params{0, 0};  ///< zero intersections: (ū, v̄)
  std::size_t crossings = 0;              ///< with intersections: crossings with the network
  std::size_t faces_removed = 0;          ///< with intersections: faces inside the hole
};

HoleResult create_hole(const PolylineMesh& mesh, const CurveInput& hole, const IssTolerances& tol,
                       const InsertOptions& options = {});

}  // namespace fires::geometry::iss
