// fires/geometry/iss/mirror.hpp — the mirroring tool (§5.1.1): "The drawn curve is projected onto
// the least squares plane of the curve itself with the symmetry axis identified by the
// extremities of the curve thus determining a closed curve."
//
// The half curve is projected onto its least-squares plane, the axis is the line through the
// projected ends, the projected curve is reflected across the axis within the plane and joined
// with its reflection into a closed curve, which is then inserted like a drawn closed curve
// (the boundary of a new surface when the network is empty or the curve lies away from it, a
// closed curve crossing the network otherwise). On a new surface the result is split at the two
// axis points (corners) and at the middle of each half, and each half is the exact reflection of
// the other (to rounding). Throws IssRejection(kMirror) when the ends coincide (no axis), the
// curve is nearly straight (no plane), or it crosses its own axis; other rejections come from
// insertion.
#pragma once

#include "fires/geometry/iss/insert.hpp"

namespace fires::geometry::iss {

/// The mirrored closed curve without inserting it (last point not repeated): the projected half
/// resampled at tol.spacing from one end to the other, then its reflection back.
struct MirroredCurve {
  Points points;
  Eigen::Vector3d axis_point = Eigen::Vector3d::Zero();       ///< the first end, projected
  Eigen::Vector3d axis_direction = Eigen::Vector3d::UnitX();  ///< towards the other end
  Eigen::Vector3d plane_normal = Eigen::Vector3d::UnitZ();    ///< of the least-squares plane
  /// Unit normal of the mirror plane (in the curve's plane, perpendicular to the axis).
  Eigen::Vector3d mirror_normal = Eigen::Vector3d::UnitY();
  std::size_t half_points = 0;  ///< points[0 .. half_points-1] are the projected half
};
MirroredCurve mirror_curve(const Points& half, const IssTolerances& tol);

struct MirrorResult {
  InsertResult insert;
  MirroredCurve curve;
};
MirrorResult mirror(const PolylineMesh& mesh, const CurveInput& half, const IssTolerances& tol,
                    const InsertOptions& options = {});

}  // namespace fires::geometry::iss
