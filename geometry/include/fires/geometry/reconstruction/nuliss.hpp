// fires/geometry/reconstruction/nuliss.hpp — interpolatory subdivision of quad meshes: NULISS and
// the thesis's NULISSmod (§6.3, §6.3.1), plus the generalized Catmull–Clark splitting of V2
// (§6.4).
//
// NULISS (Beccari, Casciola, Romani: non-uniform local interpolatory subdivision surfaces) splits
// every quad into four; old vertices stay (interpolation), edge and face points follow
// non-uniform four-point rules whose knot intervals come from the local configuration. The
// thesis gives no formula; ours (docs/thesis-readings.md, "Reconstruction"):
//   four-point rule on P0..P3 with centripetal knot intervals d_k = |P_k − P_{k−1}|^½: the new
//     point at the middle knot of [t1, t2] is the average of the two quadratic Lagrange
//     interpolants through P0 P1 P2 and P1 P2 P3 evaluated there — the affine combination of
//     quadratic samples of Beccari–Casciola–Romani's non-uniform four-point schemes; on uniform
//     knots it is Dyn–Levin–Gregory's (−1, 9, 9, −1)/16;
//   edge point of edge ab: the rule on (a′, a, b, b′), a′ the vertex beyond a along the mesh line
//     through ab: at a regular interior smooth vertex (valence 4) the end of the edge opposite ab;
//     along a sharp or boundary line the next vertex on that line; at an extraordinary interior
//     vertex a′ = 2 q̄ − b (q̄ = mean of a's neighbours: the second difference along ab replaced by
//     twice the umbrella Laplacian, an isotropic curvature estimate); where the line ends (a
//     corner, a dart's end, a smooth edge leaving a sharp or boundary vertex) a′ = 2a − b, so sharp
//     features stay sharp;
//   face point: the average of the rule applied across the face in both directions to the edge
//     points of the two opposite sides and of the sides beyond them in the neighbouring quads
//     (across a boundary or a sharp edge: linear extrapolation). On a regular uniform grid this
//     is the tensor-product four-point scheme; no separate rule is needed at extraordinary
//     vertices.
//   Sharp: curves with sharpness ≥ 0.5 (the PolylineMesh message's "sharp"); semi-sharp creases
//   are a Catmull–Clark notion.
// NULISSmod (§6.3.1): an edge whose polyline has interior points (a piece of a curve of the Refined
// Mesh) takes the point of its polyline nearest to the NULISS edge point, and the polyline splits
// there; a face with such an edge takes the face point x(ū, v̄) of the Coons patch of its sides
// (polylines; sides without interior points as the three points start, edge point, end), ū, v̄
// the averages of the edge points' parameters on opposite sides (§6.3.1). Edges made by a step
// have straight polylines, so later steps use the modified rules only on the pieces of the
// original polylines (the thesis: "apart from the first subdivision refinement ...").
#pragma once

#include "fires/geometry/reconstruction/refined_mesh.hpp"

namespace fires::geometry {

enum class NulissVariant {
  Plain,     ///< NULISS: vertices only
  Modified,  ///< NULISSmod: polylines interpolated
};

/// One subdivision step of an all-quad mesh. Throws std::invalid_argument when a face is not a
/// quad.
RefinedMesh nuliss_step(const RefinedMesh& mesh, NulissVariant variant);

/// The four-point rule above on P0..P3 (exposed for tests).
Eigen::Vector3d four_point_rule(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& p2,
                                const Eigen::Vector3d& p3);

/// One generalized Catmull–Clark split with flat positions (V2's basic refinement, §6.4): every
/// face of n ≥ 2 edges becomes n quads around a new vertex at its centroid (the mean of 8 points at
/// equal parameter steps on each of its edges), joined by straight polylines to the edges'
/// midpoints (parameter ½ of their polylines, so pieces of curves stay on the curves). Three
/// splits give 16n quads per n-gon.
RefinedMesh generalized_split(const RefinedMesh& mesh);

}  // namespace fires::geometry
