// fires/geometry/iss/delete_curve.hpp — the curve delete tool (§5.1.1 names it; the thesis gives
// no internals, docs/iss.md "Delete" has the rules).
//
// Deleting a curve removes every edge carrying its id: an edge between two faces merges them,
// an edge on a border takes its face with it, and an edge a face walks on both sides (a slit)
// just disappears from it. Edges left without faces and vertices left without edges go too;
// valence-2 vertices where two pieces of one curve meet (the ends of the deleted curve on it)
// are dissolved by joining the two polylines. Transactional: throws IssRejection(kDelete) when
// the result would leave a curve dangling (a vertex on one edge) or a face with two borders.
#pragma once

#include "fires/geometry/iss/rejection.hpp"
#include "fires/geometry/iss/tolerances.hpp"
#include "fires/geometry/polyline_mesh.hpp"

namespace fires::geometry::iss {

struct DeleteResult {
  PolylineMesh mesh;
  std::size_t edges_removed = 0;  ///< edges of the curve
  std::size_t faces_merged = 0;   ///< merges across interior edges
  std::size_t faces_removed = 0;  ///< faces on border edges of the curve
  std::size_t dissolved = 0;      ///< valence-2 vertices joined away
};

/// Throws IssRejection(kNothingSelected) for an unknown curve id.
DeleteResult delete_curve(const PolylineMesh& mesh, CurveId curve);

}  // namespace fires::geometry::iss
