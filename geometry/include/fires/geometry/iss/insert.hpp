// fires/geometry/iss/insert.hpp — curve insertion (thesis §5.1.1, §5.2.1), which also creates the
// boundary (the first closed curve) and closes surfaces.
//
// Transactional: returns the new network or throws IssRejection (rejection.hpp), the input is
// never modified. The rules, thresholds and their derivation are in docs/iss.md:
//   - the first curve must be closed: it becomes the boundary of one face, split into ≥ 3
//     polylines at its corners, or evenly when it has fewer than three (a circle);
//   - a later open curve must start and end within ε_int of the network (kOffNetwork names the
//     distance); rule 1: it must not start and end on the same polyline when that would leave a
//     two-sided face (kRule1); rule 2: where it crosses a curve in the projection on a face's
//     least-squares plane it must meet it within ε_int (kRule2 names the curves and the gap);
//   - its crossings with the network are the ordered (new point, old point) closest pairs of
//     Fig. 5.7, one per contact run; in vertex snapping mode a pair within ε_snap of a vertex of
//     the crossed edge uses the vertex; each consecutive pair splits the face both lie on
//     (k crossings between the ends: k + 1 splits), the old polylines split at the old points;
//   - a piece that runs outside every face between two points of one border closes the surface
//     there (the face(s) on the other side of the border);
//   - a closed curve must cross the network at least twice (or lie away from it and every face:
//     a new surface with its own boundary);
//   - the drawn curve is split at its corners and refitted piece by piece by a weighted,
//     end-constrained least-squares spline through the intersection points, then resampled;
//   - afterwards valence-2 split points that are not corners are dissolved where every face
//     keeps at least three sides.
#pragma once

#include <optional>

#include "fires/geometry/iss/curve_geometry.hpp"
#include "fires/geometry/iss/rejection.hpp"
#include "fires/geometry/iss/tolerances.hpp"
#include "fires/geometry/polyline_mesh.hpp"

namespace fires::geometry::iss {

/// A drawn curve: points in metres (world frame), in drawing order.
struct CurveInput {
  CurveInput() = default;
  CurveInput(Points p, bool sharp_curve = false, std::optional<bool> closed_curve = std::nullopt)
      : points(std::move(p)), sharp(sharp_curve), closed(closed_curve) {}

  Points points;
  /// Tag the new curve sharp (sharpness 1) instead of smooth (0).
  bool sharp = false;
  /// Closed or open; unset: closed when the ends are within ε_int and the curve is at least
  /// 6 ε_int long.
  std::optional<bool> closed;
};

struct InsertOptions {
  /// Vertex snapping mode for this curve; unset: IssTolerances::snap_mode.
  std::optional<bool> snap;
};

struct InsertResult {
  PolylineMesh mesh;
  CurveId curve = 0;
  std::size_t crossings = 0;      ///< crossings with the network (ends included)
  std::size_t face_splits = 0;    ///< faces split by the curve
  std::size_t closure_faces = 0;  ///< faces created on the other side of a border
  bool boundary = false;          ///< the curve became a new boundary (first curve, new surface)
  std::size_t dissolved = 0;      ///< split points dissolved afterwards
};

InsertResult insert_curve(const PolylineMesh& mesh, const CurveInput& curve, const IssTolerances& tol,
                          const InsertOptions& options = {});

}  // namespace fires::geometry::iss
