// Sharpness tagging (§6.4).
#include "fires/geometry/iss/sharpness.hpp"

#include <cmath>

#include "network_edit.hpp"

namespace fires::geometry::iss {

PolylineMesh set_curve_sharpness(const PolylineMesh& mesh, CurveId curve, double value) {
  if (!mesh.has_curve(curve))
    throw IssRejection(rules::kNothingSelected, "there is no " + detail::curve_name(curve) + " in the network.");
  if (!std::isfinite(value) || value < 0.0 || value > 1.0)
    throw IssRejection(rules::kBadCurve,
                       "a sharpness must lie between 0 (smooth) and 1 (sharp), not " + std::to_string(value) + ".");
  PolylineMesh out = mesh;
  out.set_sharpness(curve, static_cast<float>(value));
  return out;
}

}  // namespace fires::geometry::iss
