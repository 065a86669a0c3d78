// fires/geometry/iss/skin.hpp — the skinning tool (thesis §5.1.4, §5.2.4, Fig. 5.6).
//
// n ≥ 2 closed profile curves and two spine curves that cross the same sequence of profiles give
// a sequence of tubes between consecutive profiles, a new surface of 2(n − 1) faces whose first
// and last profiles are its borders (2 boundary loops, χ = 0). The spines split each profile into
// two halves (the profile points where the spines cross become vertices; the spines are steered
// onto them and refitted). Between profiles P_i and P_j the halves are paired without asking the
// person (§5.2.4): for each half, d = (p_start + p_end)/2 − p_middle normalised, p_middle the
// half's arc-length middle ("cord-length strategy"); the pair with the largest d_i·d_j bounds one
// face, the complementary pair the other. The thesis assumes consecutive profiles lie on planes
// at a dihedral angle below 90°, where the heuristic holds: a larger angle is refused. The
// surface is a new component: profiles and spines must not touch the existing network.
// Transactional; throws IssRejection(kSkin).
#pragma once

#include <array>
#include <vector>

#include "fires/geometry/iss/insert.hpp"

namespace fires::geometry::iss {

struct SkinInput {
  std::vector<CurveInput> profiles;
  std::array<CurveInput, 2> spines;
};

struct SkinResult {
  PolylineMesh mesh;
  std::vector<CurveId> profiles;  ///< in the order the spines cross them
  std::array<CurveId, 2> spines{0, 0};
  std::size_t faces = 0;
  /// Dihedral angle between consecutive profile planes, radians.
  std::vector<double> dihedral;
};

SkinResult skin(const PolylineMesh& mesh, const SkinInput& input, const IssTolerances& tol);

}  // namespace fires::geometry::iss
