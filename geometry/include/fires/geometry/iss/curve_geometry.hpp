// fires/geometry/iss/curve_geometry.hpp — geometry of drawn curves used by every ISS tool:
// resampling, closest points, least-squares planes, corners, the weighted end-constrained
// least-squares spline of §5.2.1, polygons in a plane.
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <vector>

namespace fires::geometry::iss {

using Points = std::vector<Eigen::Vector3d>;

double polyline_length(const Points& points);
/// Arc length at every point (0 at the first).
std::vector<double> arc_lengths(const Points& points);
/// The point at arc length s (clamped).
Eigen::Vector3d point_at_arc_length(const Points& points, const std::vector<double>& arc, double s);
/// Drops points closer than `min_gap` to the previous kept point (the last point is kept).
Points drop_close_points(const Points& points, double min_gap);
/// Resamples at equal arc-length steps of at most `spacing` (at least one segment); the first
/// and last points are kept exactly. For a closed curve (last point = first) the same holds.
Points resample(const Points& points, double spacing);

struct PolylinePoint {
  double distance = 0.0;
  std::size_t segment = 0;  ///< points segment, segment + 1
  double t = 0.0;           ///< fraction along the segment
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
};
/// Closest point of a polyline (≥ 1 point) to p.
PolylinePoint closest_on_polyline(const Points& polyline, const Eigen::Vector3d& p);
/// Closest points of two segments [a0, a1] and [b0, b1]: fractions s, t and the distance.
double segment_segment(const Eigen::Vector3d& a0, const Eigen::Vector3d& a1, const Eigen::Vector3d& b0,
                       const Eigen::Vector3d& b1, double* s, double* t);

/// Least-squares plane of a point set: centroid, unit normal (smallest principal direction), and
/// in-plane axes u, v (u = largest principal direction, v = normal × u).
struct Plane {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d u = Eigen::Vector3d::UnitX();
  Eigen::Vector3d v = Eigen::Vector3d::UnitY();
  /// Eigenvalues of the covariance, descending.
  Eigen::Vector3d spread = Eigen::Vector3d::Zero();

  Eigen::Vector2d project(const Eigen::Vector3d& p) const { return {(p - origin).dot(u), (p - origin).dot(v)}; }
  double height(const Eigen::Vector3d& p) const { return (p - origin).dot(normal); }
};
/// Plane through `points` (equal weights). Precondition: at least one point.
Plane fit_plane(const Points& points);

/// Vector area ½ Σ p_i × p_{i+1} of a closed point loop (the last point joins the first).
Eigen::Vector3d vector_area(const Points& loop);

/// Indices of the corners of a curve sampled at roughly equal spacing: points where the curve
/// turns by more than `angle` between the chords to the points `arm` of arc before and after,
/// local maxima of the turning angle within ±arm. Open curves: no corner within `arm` of an end.
/// Closed curves (`closed`, the last point not repeated) are treated cyclically.
std::vector<std::size_t> find_corners(const Points& points, bool closed, double arm, double angle);

/// The weighted, end-constrained least-squares cubic B-spline of §5.2.1, resampled: a clamped
/// cubic B-spline with knots every `span` of arc (at least one span) through `start` and `end`
/// exactly (its first and last control points), fitted to `samples` (parametrised by chord
/// length from `start` to `end`) with weights that fall from 1 to 0.01 over the first
/// `taper_start` and the last `taper_end` of arc — where the person's hand steers onto the
/// network and the samples disagree with the constrained ends — and a small second-difference
/// regulariser on the control points (spans without samples), then resampled at equal
/// arc-length steps of at most `spacing`. Returns at least two points; the first is `start` and
/// the last `end`, bit-identical.
Points fit_constrained_spline(const Points& samples, const Eigen::Vector3d& start, const Eigen::Vector3d& end,
                              double span, double spacing, double taper_start, double taper_end);

/// 2D polygon (closed implicitly). Winding-number test and distance to the boundary.
bool point_in_polygon(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& p);
/// Signed distance to the polygon's boundary: positive inside.
double signed_distance_to_polygon(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& p);
/// Proper crossing of 2D segments a0a1 and b0b1: fractions along each (false when parallel or
/// not crossing).
bool segments_cross_2d(const Eigen::Vector2d& a0, const Eigen::Vector2d& a1, const Eigen::Vector2d& b0,
                       const Eigen::Vector2d& b1, double* s, double* t);

}  // namespace fires::geometry::iss
