// fires/geometry/iss/tolerances.hpp — the thresholds of interactive surface sketching (§5).
//
// The thesis gives no value for any of them. They are derived from what the tracking chain
// delivers (docs/iss.md "Tolerances" has the derivation): smoothed curves ≈ 0.3–0.5 mm RMS at
// 0.5–1 m, designed here for twice that (σ = 1 mm), plus a hand's placement error at a curve's
// ends of up to 3 mm. Lengths in metres, angles in radians.
#pragma once

#include <cmath>
#include <string>

namespace fires::geometry::iss {

struct IssTolerances {
  /// ε_int: two curves "intersect" (rule 2) and a curve end is "on the network" within this
  /// distance: hand placement 3 mm + 3·√2·σ (the difference of two curves' noise, σ = 1 mm)
  /// = 7.2 mm, rounded up.
  double intersect = 0.008;
  /// ε_snap: in vertex snapping mode (§5.2.1) a crossing within this distance of a vertex of the
  /// crossed edge is moved onto the vertex. Same error budget as a crossing: the person aims at
  /// the vertex as they aim at a curve.
  double snap = 0.008;
  /// Vertex snapping mode (§5.2.1). On by default: a person aiming at a vertex (a box corner)
  /// otherwise creates an edge of a few millimetres next to it.
  bool snap_mode = true;
  /// ε_merge: with snapping off, a crossing this close to a vertex still uses the vertex
  /// (an edge shorter than 2σ is noise).
  double merge = 0.002;
  /// Arc-length step of every polyline a tool creates (the tracking chain's output spacing).
  double spacing = 0.002;
  /// Knot spacing of the least-squares spline a drawn curve is refitted with (§5.2.1), as the
  /// curve smoother's span: detail shorter than 1 cm is noise at this accuracy.
  double span = 0.01;
  /// Corners of a drawn curve: the curve turns by more than corner_angle between the chords to
  /// the points corner_arm of arc before and after. With σ = 1 mm over a 10 mm chord the
  /// direction noise is ≈ 6°, the turning angle's ≈ 9°: 45° is 5σ; a circle needs a radius
  /// below ≈ 13 mm to look like a corner.
  double corner_angle = 45.0 * M_PI / 180.0;
  double corner_arm = 0.01;
  /// A curve running within ε_int of another for longer than this is "drawn along" it, not
  /// crossing it (a crossing at 12° runs 2·ε_int/sin 12° ≈ 77 mm within ε_int).
  double max_contact = 0.08;
  /// A `near` point selects the curve nearest to it when it is within this distance.
  double select = 0.02;
  /// Closing a surface (docs/iss.md "Closing a surface"): of the two loops a closing curve makes
  /// with the border, the flat ones get a face — flat: no point farther from the loop's
  /// least-squares plane than closure_flatness × √(spanning area), a box side drawn with 1 mm
  /// noise is at 0.01, a quarter sphere at 0.2; when neither is flat the loop of smaller spanning
  /// area gets a face, the other one too when its area is at most closure_ratio times that.
  double closure_flatness = 0.1;
  double closure_ratio = 1.25;
  /// Alignment is rejected when the RMS distance of the objective curve from the aligned
  /// reference curve stays above this (the two are not the same curve).
  double align_max_rms = 0.008;

  /// "" when every value is finite and positive (corner_angle in (0, π), closure_ratio >= 1),
  /// else one sentence naming the first bad field.
  std::string check() const;
};

}  // namespace fires::geometry::iss
