// fires/geometry/iss/glue.hpp — border gluing (thesis §5.1.3, §5.2.3, Figs. 5.4, 5.5).
//
// Joins two borders (boundary loops) of one surface or of two surfaces by a tube of two faces.
// The person draws C1 from one border to the other, then C2, which separates the tube's two
// halves, and picks, on each border, a point near the piece that bounds the same half. The
// borders are split at the four ends; the two new faces have the same four corner vertices and
// different polylines (§5.2.3):
//   f1 = [B1 from C1's end to C2's end, C2, B2 from C2's end to C1's end, C1 backwards]
//   f2 = the complementary pieces.
// Each face walks the border pieces against the faces already there (a consistently oriented
// surface), which decides which piece of B2 goes with which piece of B1; the half picked by the
// person must agree (a disagreement would twist the tube), except when the borders belong to two
// different surfaces: then the second surface's orientation is flipped to fit. With hole creation
// this makes a handle (Fig. 5.5). Transactional; throws IssRejection(kGlue) and insertion's
// off-network diagnostics.
#pragma once

#include <array>

#include "fires/geometry/iss/insert.hpp"

namespace fires::geometry::iss {

struct GlueInput {
  CurveInput c1;  ///< from one border to the other
  CurveInput c2;  ///< the curve that separates the two halves, also from border to border
  /// A point near the piece of each border that bounds the same half (the crosses of Fig. 5.4 b).
  std::array<Eigen::Vector3d, 2> halves{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
};

struct GlueResult {
  PolylineMesh mesh;
  CurveId c1 = 0, c2 = 0;
  std::array<FaceIndex, 2> faces{kNoIndex, kNoIndex};
  bool flipped = false;  ///< the second surface's orientation was flipped to fit the first
};

GlueResult glue_borders(const PolylineMesh& mesh, const GlueInput& input, const IssTolerances& tol,
                        const InsertOptions& options = {});

}  // namespace fires::geometry::iss
