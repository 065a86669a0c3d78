// fires/geometry/iss/sharpness.hpp — sharpness tagging (§6.4: "selecting the curves on the object
// and a sharpness value", typically 0 or 1). The value is per curve: every polyline of the curve
// carries it; reconstruction builds sharp mesh edges along curves with sharpness 1.
#pragma once

#include "fires/geometry/iss/rejection.hpp"
#include "fires/geometry/polyline_mesh.hpp"

namespace fires::geometry::iss {

/// The network with curve `curve`'s sharpness set to `value`. Throws IssRejection: kNothingSelected
/// for an unknown curve, kBadCurve for a value outside [0, 1] or not finite.
PolylineMesh set_curve_sharpness(const PolylineMesh& mesh, CurveId curve, double value);

}  // namespace fires::geometry::iss
