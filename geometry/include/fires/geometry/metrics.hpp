// fires/geometry/metrics.hpp — how far a processed mesh is from a reference (§2.1 experiments).
#pragma once

#include <string>

#include "fires/geometry/mesh.hpp"

namespace fires::geometry {

/// ΔV % = 100 · (V(test) − V(ref)) / |V(ref)| with V of eq. 1.30 (signed: negative = shrank).
/// Throws std::invalid_argument when V(ref) is zero (e.g. a flat open mesh).
double volume_change_percent(const TriMesh& reference, const TriMesh& test);

struct DistanceStats {
  double mean = 0, max = 0, rms = 0;
};
/// One-sided distance from every vertex of `from` to the surface of `to` (closest point on
/// any triangle). Throws std::invalid_argument when `to` has no faces.
DistanceStats vertex_to_surface_distance(const TriMesh& from, const TriMesh& to);

struct NormalError {
  double mean_deg = 0, max_deg = 0;
  /// True when faces were paired by index (same vertex and face counts, i.e. the same
  /// connectivity, as after smoothing); otherwise each test face is paired with the reference
  /// face closest to its centroid.
  bool paired_by_index = false;
};
/// Mean (and max) angle in degrees between the unit face normals of `test` and the matching
/// faces of `reference`. Zero-area faces are skipped. Throws std::invalid_argument when a mesh
/// has no faces.
NormalError face_normal_error(const TriMesh& reference, const TriMesh& test);

struct Comparison {
  double volume_change_pct = 0;
  double normal_error_deg_mean = 0, normal_error_deg_max = 0;
  bool normals_paired_by_index = false;
  DistanceStats distance;  ///< test vertices to the reference surface
  double reference_volume = 0, test_volume = 0;
  double reference_bbox_diagonal = 0;
};
/// All of the above; volume change is NaN when the reference volume is zero.
Comparison compare(const TriMesh& reference, const TriMesh& test);

}  // namespace fires::geometry
