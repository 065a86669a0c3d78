// fires/geometry/remesh/sizing.hpp — the curvature-driven target edge length of STEP 0 (§2.2.2).
//
// An equilateral triangle of side l inscribed in a sphere of radius r = 1/κ deviates from it by
// ε = r − sqrt(r² − l²/3) at its centre, so the longest edge that keeps the approximation error
// below ε where the largest principal curvature magnitude is κ is
//     l(κ, ε) = sqrt(6ε/κ − 3ε²)            (l = l_max when κ = 0; l_min when 6ε/κ ≤ 3ε²),
// clamped to [l_min, l_max]. The field is computed once on the input mesh, per vertex:
//   - κ = max(|κ1|, |κ2|) (curvature.hpp, Meyer et al.), averaged over the 1-ring
//     `smoothing` times so that scan noise does not refine the mesh;
//   - on a feature vertex the dihedral jump is not a curvature: κ is the largest of the
//     feature polyline's own curvature (turning angle / mean segment length) and the κ of its
//     non-feature neighbours; a pinned vertex or a corner also gets l ≤ the mean length of its
//     polyline chords to the neighbouring pinned vertices, so the triangles next to a finely
//     pinned feature are not slivers;
//   - `creases` (the remesher's adaptive method): the input is piecewise linear, and where it
//     folds by a dihedral angle θ along an edge that is not a feature (fandisk's fading crease,
//     a coarsely faceted fillet) its vertex curvature, spread over the 1-ring, underestimates
//     what an output edge crossing the fold loses: a chord of length l across the fold, whose
//     ends lie l/2 from it on the two faces, passes (l/4) sin θ from the fold line, linear in l
//     rather than quadratic. So the fold's two vertices get l ≤ 4ε / sin θ, if both faces
//     reach at least 2ε / sin θ from the fold (on a finely sampled surface a single fold cannot
//     cost ε, and scan noise must not refine the mesh);
//   - finally the gradation |l_i − l_j| ≤ γ ‖X_i − X_j‖ (shortest-path pass from the small
//     targets) so that the density changes smoothly and triangles stay well shaped.
#pragma once

#include <Eigen/Core>

#include "fires/geometry/mesh.hpp"
#include "fires/geometry/remesh/features.hpp"

namespace fires::geometry {

struct SizingOptions {
  double error = 0;        ///< ε, mesh units; > 0
  double min_length = 0;   ///< l_min > 0
  double max_length = 0;   ///< l_max ≥ l_min
  double gradation = 0.3;  ///< γ > 0: how fast the target may grow with distance
  int smoothing = 1;       ///< 1-ring averages of κ (≥ 0)
  bool creases = false;    ///< bound l at the input's folds that are not features (above)
};

/// l(κ, ε) above, unclamped (infinity for κ = 0, 0 when 6ε/κ ≤ 3ε²).
double edge_length_for_error(double kappa, double error);

/// κ per vertex as described above (index = vertex idx()). Precondition: compact mesh; throws
/// std::invalid_argument otherwise or when `features` does not match the mesh.
Eigen::VectorXd sizing_curvature(const TriMesh& mesh, const MeshFeatures& features, int smoothing = 1);

/// The target edge length per vertex from κ (sizing_curvature). Throws std::invalid_argument for
/// non-positive ε, l_min, l_max < l_min, negative γ or smoothing, or a mismatched κ.
Eigen::VectorXd curvature_sizing(const TriMesh& mesh, const MeshFeatures& features, const Eigen::VectorXd& kappa,
                                 const SizingOptions& options);

/// The gradation pass alone, in place: l_j ≤ l_i + γ ‖X_i − X_j‖ along the mesh's edges, from
/// the smallest lengths (a shortest-path pass; values only fall). Throws std::invalid_argument
/// for a non-compact mesh or one length per vertex missing.
void grade_sizing(const TriMesh& mesh, Eigen::VectorXd& lengths, double gradation);

/// Vertices an isotropic mesh following `sizing` would have: ∫ 2/(√3 l²) dA (an equilateral
/// triangle of side l has area √3/4 l² and a closed mesh has two faces per vertex), with 1/l²
/// averaged over each face's corners.
double predicted_vertex_count(const TriMesh& mesh, const Eigen::VectorXd& sizing);

}  // namespace fires::geometry
