// fires/curve_smoother/bspline.hpp — the post-processing of a stroke (thesis §4.1.3): weighted
// and constrained least-squares cubic B-spline approximation and arc-length resampling.
//
// Fit: clamped cubic B-spline with uniform interior knots over the chord-length parameter of the
// samples Q_k (chords between samples with weight > 0). The clamped knot vector
// makes C(0) = P_0 and C(1) = P_n, so the constraint "end
// points interpolated" fixes P_0 = Q_0 and P_n = Q_m and the weighted least-squares problem
//   min Σ_k w_k |C(u_k) − Q_k|² + λ Σ_j |P_{j−1} − 2P_j + P_{j+1}|²
// is solved for the interior control points (normal equations, LDLᵀ). w_k are the fuser's
// confidences; the tiny second-difference term λ only keeps spans without samples determined.
//
//   BSpline s = fit_bspline(points, weights, {.span_length = 0.01});
//   std::vector<Eigen::Vector3d> even = resample_arc_length(s, 0.002, &spacing);
#pragma once

#include <vector>

#include <Eigen/Core>

namespace fires::curve_smoother {

struct BSpline {
  int degree = 3;
  /// Clamped knot vector on [0, 1], size control_points + degree + 1.
  std::vector<double> knots;
  std::vector<Eigen::Vector3d> control_points;

  /// Point at parameter u ∈ [0, 1] (clamped outside).
  Eigen::Vector3d eval(double u) const;
  /// First derivative dC/du.
  Eigen::Vector3d derivative(double u) const;
};

struct FitParams {
  /// Target arc length per knot span, m (the number of spans is length / span_length, at least 1).
  double span_length = 0.01;
  /// Relative weight of the second-difference regulariser (scaled by the mean weight).
  double smoothness = 1e-6;
  /// Interior knots at quantiles of the sample parameters instead of uniform.
  bool knots_at_quantiles = true;
};

struct FitResult {
  BSpline spline;
  /// Parameter of each sample (chord length, normalised to [0, 1]).
  std::vector<double> params;
  /// RMS of |C(u_k) − Q_k| over the samples with weight > 0, m.
  double rms_residual = 0;
};

/// Weighted least-squares fit with interpolated end points. At least 2 points; weights ≥ 0,
/// one per point (empty = all 1). Throws std::invalid_argument for fewer than 2 points, a
/// weight count that differs, negative or non-finite weights, or a zero-length polyline.
FitResult fit_bspline(const std::vector<Eigen::Vector3d>& points, const std::vector<double>& weights,
                      const FitParams& params = {});

/// The same fit with corners: the samples are split at the indices in `corners` (strictly
/// inside, increasing), each piece is fitted alone with its end points interpolated, and the
/// pieces are joined into one clamped spline with a knot of multiplicity 3 at each corner (C0
/// there, so a corner is not rounded off; the parameter of each piece is its share of the chord
/// length). Pieces with fewer than 2 points are merged into their neighbour. Same errors as
/// fit_bspline.
FitResult fit_bspline_with_corners(const std::vector<Eigen::Vector3d>& points, const std::vector<double>& weights,
                                   const std::vector<std::size_t>& corners, const FitParams& params = {});

/// Points at equal arc length along the spline, first and last included: n = max(1,
/// round(L / spacing)) intervals of length L / n (returned in *actual_spacing when given).
/// Throws std::invalid_argument when spacing ≤ 0.
std::vector<Eigen::Vector3d> resample_arc_length(const BSpline& s, double spacing, double* actual_spacing = nullptr);

/// Arc length of the spline (adaptive enough for curves with ≤ 10⁴ spans: 32 samples per span).
double arc_length(const BSpline& s);

}  // namespace fires::curve_smoother
