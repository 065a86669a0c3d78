// fires/geometry/remesh/remesh_metrics.hpp — the measures of Table 2.3 (§2.2.3) and the quality
// measures a remeshing user reads. The thesis defines Var(A) (2.49), ΔH (2.50) and ΔVar(E)
// (2.51) but not ΔVar(A), ΔVar(H) or d̄h; the definitions used here (docs/thesis-readings.md
// "Remeshing"):
//   Var(A)    = Σ_i (A_i − Ā)², A the mixed Voronoi vertex areas (eq. 2.49);
//   ΔH %      = 100 ‖H(X_j(i)) − H0(X_i)‖₂ / ‖H0‖₂ over the original vertices X_i, X_j(i) the
//               nearest result vertex (eq. 2.50), H the signed mean curvature (curvature.hpp);
//   ΔVar(E) % = 100 ‖Var(E) − Var(E0)‖₂ / ‖Var(E0)‖₂ with Var(E)_i = (1/d_i) Σ_j (E_ij − Ē_i)²
//               (eq. 2.51), vertices paired by index when the connectivity is unchanged, else
//               as for ΔH;
//   ΔVar(A) % = 100 |Var(A) − Var(A0)| / Var(A0);
//   ΔVar(H) % = 100 |Var(H) − Var(H0)| / Var(H0), Var(H) = Σ_i (H_i − H̄)²;
//   d̄h        = the mean distance from the original vertices to the result surface (the mean
//               one-sided Hausdorff distance), absolute and divided by the bounding-box diagonal
//               and by the original mean edge length.
// Boundary vertices carry no curvature and are left out of the H measures.
#pragma once

#include <cstddef>

#include "fires/geometry/mesh.hpp"

namespace fires::geometry {

struct RegularizationMetrics {
  double area_variance = 0, area_variance_original = 0;  ///< Var(A), Var(A0)
  double delta_h_pct = 0;
  double delta_var_e_pct = 0;
  double delta_var_a_pct = 0;
  double delta_var_h_pct = 0;
  double mean_distance = 0;           ///< d̄h, mesh units
  double mean_distance_diagonal = 0;  ///< d̄h / bounding-box diagonal of the original
  double mean_distance_edge = 0;      ///< d̄h / mean edge length of the original
  bool paired_by_index = false;       ///< ΔVar(E) paired vertices by index
};
/// Throws std::invalid_argument when a mesh has no faces or is not compact.
RegularizationMetrics regularization_metrics(const TriMesh& original, const TriMesh& result);

struct SampledDistance {
  double max = 0, mean = 0;  ///< mesh units
  std::size_t samples = 0;
};
/// Distance from the vertices, edge midpoints and face centroids of `from` to the surface of
/// `to` (exact point–triangle distances). Throws std::invalid_argument when `to` has no faces.
SampledDistance sampled_distance(const TriMesh& from, const TriMesh& to);

struct MeshQuality {
  std::size_t vertices = 0, faces = 0;
  double min_angle_deg = 0, max_angle_deg = 0;
  double below_30_pct = 0;  ///< % of all face angles below 30°
  double valence6_pct = 0;  ///< % of interior vertices with valence 6
  /// Smallest angle outside the narrow feature sectors and how many there are. A narrow sector is
  /// a sector between two consecutive feature edges at a vertex whose surface angle is below
  /// `sector_angle_deg`; inside it, where the wedge is narrower than two edge lengths, no
  /// triangulation that keeps the feature curves has only large angles. Left out: the faces
  /// reached from the sector's faces across non-feature edges whose vertices all lie within
  /// 2ē/θ of the corner (ē: mean length of the corner's edges in the sector, θ: its angle) or
  /// all on feature curves.
  double min_angle_outside_sectors_deg = 0;
  std::size_t narrow_sectors = 0;
  double smallest_sector_deg = 0;  ///< the narrowest of them (0 when none)
};
/// Features are detected on `mesh` itself with `feature_angle_deg` (features.hpp), so the same
/// measure applies to any mesh, whoever made it. Throws std::invalid_argument for a non-compact
/// mesh or one without faces.
MeshQuality mesh_quality(const TriMesh& mesh, double feature_angle_deg = 44.0, double sector_angle_deg = 25.0);

}  // namespace fires::geometry
