// fires/geometry/reconstruction/sharpness.hpp — curve sharpness, OpenSubdiv sharpness and the
// vertex sharpness S(X_i) of eq. 6.5 (thesis §6.4).
//
// The user tags a curve with a sharpness s ∈ [0, 1], "typically 0 or 1, where 1 indicates a sharp
// feature" (§6.4). Mapping (docs/thesis-readings.md, "Reconstruction"):
//   OpenSubdiv edge sharpness = 10·s, so s = 1 is OpenSubdiv's infinitely sharp 10 and 0 < s < 1
//   is a semi-sharp crease that stays sharp for 10·s subdivision levels;
//   S(X_i) = Σ over the edges at X_i of their s — for 0/1 tags the number of adjacent sharp edges,
//   exactly the thesis's definition;
//   the feature class counts the adjacent edges with s > 0: 0 smooth, 1 dart, 2 crease, > 2
//   corner (S(X_i) > 2 corner, = 2 crease, = 1 dart in the thesis's words); a vertex tagged as a
//   corner in the cage is a corner whatever its edges.
#pragma once

#include <vector>

#include "fires/geometry/reconstruction/control_mesh.hpp"

namespace fires::geometry {

/// 10·s for s ∈ [0, 1]; throws std::invalid_argument outside that range (or NaN).
double opensubdiv_sharpness(double curve_sharpness);
/// min(1, sharpness/10) for OpenSubdiv sharpness ≥ 0 (the inverse of the above).
double curve_sharpness_from_opensubdiv(double opensubdiv_sharpness);

enum class VertexFeature { Smooth, Dart, Crease, Corner };
const char* to_string(VertexFeature feature);

/// S(X_i) of eq. 6.5 for every vertex of the cage (creases with their curve sharpness).
std::vector<double> vertex_sharpness(const ControlMesh& mesh);
/// The feature class of every vertex (see the header comment).
std::vector<VertexFeature> classify_vertices(const ControlMesh& mesh);

}  // namespace fires::geometry
