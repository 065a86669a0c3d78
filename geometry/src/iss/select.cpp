// Picking a curve by a nearby point.
#include "fires/geometry/iss/select.hpp"

#include <limits>

#include "network_edit.hpp"

namespace fires::geometry::iss {

Selection select_curve(const PolylineMesh& mesh, const Eigen::Vector3d& point, const IssTolerances& tol) {
  if (!point.allFinite())
    throw IssRejection(rules::kNothingSelected, "the selection point has a non-finite coordinate.");
  if (mesh.n_edges() == 0)
    throw IssRejection(rules::kNothingSelected, "the network is empty: there is no curve to select.");
  Selection s;
  s.distance = std::numeric_limits<double>::infinity();
  for (EdgeIndex e = 0; e < mesh.n_edges(); ++e) {
    const double d = closest_on_polyline(mesh.edge_polyline(e).points, point).distance;
    if (d < s.distance) s = {mesh.edge(e).curve, e, d};
  }
  if (s.distance > tol.select)
    throw IssRejection(rules::kNothingSelected,
                       "no curve lies within " + detail::mm(tol.select) + " of the selection point (the nearest, " +
                           detail::curve_name(s.curve) + ", is " + detail::mm(s.distance) + " away).");
  return s;
}

}  // namespace fires::geometry::iss
