// fires/geometry/reconstruction/basic_refinement.hpp — FIRES V1's basic refinement (thesis §6.2):
// from the Base Mesh to the Refined Mesh through bilinearly blended Coons patches.
//
// One step splits every face into quads through its Coons patch (coons_patch.hpp):
//   quad (c0, c1, c2, c3) walked by edges e0..e3: the patch has bottom = e0, right = e1, top = e2
//     and left = e3 (top and left walked backwards); its centre x(½, ½) becomes a vertex joined to
//     the midpoints (parameter ½) of the four polylines, which split there; the four new polylines
//     are the patch sampled along x(i/(n_s+1), ½) and x(½, j/(n_s+1)), i, j = 0..n_s+1, each
//     half going to one new edge. Four quads, one per corner.
//   triangle: the Coons patch with a degenerate side (a single point) at the corner with the
//     largest internal angle (§6.2: "associating a degenerate edge ... to one of the vertices");
//     three new polylines from the centre to the three edge midpoints, three quads.
//   two-edge face (border gluing, §5.2.3): both edges split at their midpoints make it a quad; no
//     centre at this step.
// Over S steps the sample counts follow n_s = 2 n_{s+1} + 1, n_S = 1 (§6.2), i.e.
// n_s = 2^{S−s+1} − 1: the last step's new polylines are single segments. New polylines keep the
// patch parameter (i/(n_s+1)), so a Coons patch restricted to a sub-square is again the Coons
// patch of its boundary and S steps on a quad reproduce its patch on the (2^S + 1)² grid.
// Edge halves keep their curve's sharpness and drawn flag; new edges are smooth and not drawn.
#pragma once

#include "fires/geometry/reconstruction/refined_mesh.hpp"

namespace fires::geometry {

/// One step with n_s = `samples` interior points per new polyline line (odd, ≥ 1). Faces must have
/// 2, 3 or 4 edges (std::invalid_argument otherwise: triquadrify first).
RefinedMesh basic_refinement_step(const RefinedMesh& mesh, int samples);
/// `steps` (≥ 0) steps with the sample counts of §6.2.
RefinedMesh basic_refinement(const RefinedMesh& base, int steps);
/// S for `base` when the caller asks for "as many as the polylines support" (§6.2: "more basic
/// refinement steps" when polylines hold many points): clamp(⌊log2(median segments per original
/// edge)⌋, 2, 3), so 2 for sparse curves and 3 once the curves have 8 segments or more per edge.
int automatic_basic_refinement_steps(const RefinedMesh& base);

/// Internal angles at the corners of face f, in face_vertices order: the angle between the chords
/// to the points at `tangent_fraction` of the arc length of the incoming and outgoing polylines.
std::vector<double> refined_face_angles(const RefinedMesh& mesh, int f, double tangent_fraction = 0.1);

}  // namespace fires::geometry
