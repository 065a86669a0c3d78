// fires/geometry/iss/select.hpp — picking a curve of the network by a nearby point (the pen tip
// pointed near a curve, or `near:` in a script).
#pragma once

#include <Eigen/Core>

#include "fires/geometry/iss/rejection.hpp"
#include "fires/geometry/iss/tolerances.hpp"
#include "fires/geometry/polyline_mesh.hpp"

namespace fires::geometry::iss {

struct Selection {
  CurveId curve = 0;
  EdgeIndex edge = kNoIndex;  ///< the polyline nearest to the point
  double distance = 0.0;
};

/// The curve with the polyline nearest to `point`. Throws IssRejection(kNothingSelected) naming
/// the distance when the network is empty or nothing lies within tol.select.
Selection select_curve(const PolylineMesh& mesh, const Eigen::Vector3d& point, const IssTolerances& tol);

}  // namespace fires::geometry::iss
