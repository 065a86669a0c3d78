// fires/curve_smoother/stroke.hpp — from pen poses to strokes and their final curves (thesis
// §4.1.3): stroke bracketing by the draw button, the final smoothing chain
//   Gaussian convolution (300-point kernel, 3 passes, window W s)
//   → distance-threshold sampling (keep a point when it is farther than `sample_distance` from
//     the last kept one; the last point is always kept)
//   → weighted, end-point-constrained least-squares cubic B-spline (weights = confidences)
//   → arc-length resampling at `spacing`,
// and the causal preview of the stroke being drawn.
//
//   StrokeRecorder rec(params);
//   rec.begin(t_ns, tool);   rec.add({t_ns, tip, confidence});   rec.end(t_ns);
//   for (auto& s : rec.take_finished(now_ns)) { FinalCurve c = finalize(s, params); ... }
#pragma once

#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "fires/curve_smoother/bspline.hpp"
#include "fires/curve_smoother/gaussian.hpp"

namespace fires::curve_smoother {

struct SmootherParams {
  /// Final smoothing: Gaussian window, s; kernel points; passes (thesis: 300 points, 3 passes).
  double window_s = 0.08;
  int kernel_taps = 300;
  int passes = 3;
  /// Dead-reckoning drift correction (the final curve only): a dead-reckoned span that ends in
  /// a vision fix is moved by the drift seen at that fix, growing as (time since the last fix)²
  /// (see correct_drift).
  bool correct_drift = true;
  /// Distance-threshold sampling, m.
  double sample_distance = 0.002;
  /// B-spline span length, m, and regulariser.
  double span_length = 0.01;
  double smoothness = 1e-6;
  /// Corners: where the sampled curve turns by more than corner_angle_deg between the chords to
  /// the points corner_arm of arc before and after (the largest turn of a run of such points),
  /// the spline is split and joined C0 (0 = no corners).
  double corner_angle_deg = 45;
  double corner_arm = 0.005;
  /// A corner needs the pen slower than this fraction of the stroke's median speed there.
  double corner_slow_fraction = 0.3;
  /// ... and only vision poses without gaps within this time of it, s.
  double corner_window_s = 0.15;
  /// Arc-length resampling spacing, m.
  double spacing = 0.002;
  /// Strokes shorter than this (raw arc length after smoothing, m) or with fewer than
  /// min_samples poses are dropped.
  double min_length = 0.005;
  int min_samples = 4;
  /// Live preview lag (kernel half-width), s.
  double preview_lag_s = 0.1;
  /// Poses with confidence below this are left out (e.g. dead reckoning expired).
  double min_confidence = 0.0;
  /// After StrokeEnd, wait at most this long for the poses up to the end time, s.
  double end_grace_s = 0.25;
  /// Poses kept from before a StrokeBegin (the pose stream may run ahead of the button), s.
  double history_s = 0.5;
  /// Throws std::invalid_argument naming the first bad value.
  void validate() const;
};

struct PoseSample {
  std::int64_t t_ns = 0;
  Eigen::Vector3d tip = Eigen::Vector3d::Zero();
  double confidence = 1.0;
  /// Predicted from the IMU since the last vision fix (kalman_fuser's DeadReckoned source).
  bool dead_reckoned = false;
};

/// A stroke: the samples between StrokeBegin and StrokeEnd.
struct RawStroke {
  std::uint64_t id = 0;
  std::int64_t begin_ns = 0, end_ns = 0;
  std::uint8_t tool = 0;
  bool sharp = false;
  std::vector<PoseSample> samples;
};

struct FinalCurve {
  std::uint64_t stroke_id = 0;
  std::vector<Eigen::Vector3d> points;
  double spacing = 0;
  bool sharp = false;
  BSpline spline;
  double rms_residual = 0;
  std::size_t raw_samples = 0, sampled_points = 0;
  double length = 0;
  std::uint8_t tool = 0;
  std::int64_t begin_ns = 0, end_ns = 0;
};

/// The final chain on one stroke. std::nullopt with *reason set when the stroke is too short.
std::optional<FinalCurve> finalize(const RawStroke& s, const SmootherParams& p, std::string* reason = nullptr);

/// Dead-reckoning drift, removed after the fact. For every run of dead-reckoned samples between
/// a fix at t_a (the sample before the run) and a fix at t_b (the sample after it), the drift at
/// t_b is J = x_b − (x_last + v·(t_b − t_last)), the first fix minus the run's last pose carried
/// on with the run's last velocity; each sample of the run is moved by J·((t − t_a)/(t_b − t_a))²
/// (an accelerometer bias integrated twice: zero error at the last fix, quadratic growth). Runs
/// at the ends of the stroke or followed by a gap longer than max_gap_s are left as they are.
/// `times` in seconds, non-decreasing; sizes must match (std::invalid_argument otherwise).
void correct_drift(const std::vector<double>& times, std::vector<Eigen::Vector3d>& points,
                   const std::vector<bool>& dead_reckoned, double max_gap_s = 0.1);

/// Distance-threshold sampling: indices of the kept points (first and last always kept).
std::vector<std::size_t> sample_by_distance(const std::vector<Eigen::Vector3d>& pts, double threshold);

/// Corners of a polyline: indices i (strictly inside) where the direction from the point
/// `arm` of arc before to p_i and from p_i to the point `arm` after differ by more than
/// min_angle_deg; of consecutive such indices, the one with the largest turn. Points closer
/// than `arm` to either end are never corners. Empty when min_angle_deg is 0. With `speed` (one
/// per point, m/s), only points slower than slow_fraction × the median speed qualify: a hand
/// slows down to draw a corner, while a jump of the estimate (vision back after dead
/// reckoning) is fast.
std::vector<std::size_t> find_corners(const std::vector<Eigen::Vector3d>& pts, double arm, double min_angle_deg,
                                      const std::vector<double>& speed = {}, double slow_fraction = 0.3);

/// Brackets the pose stream into strokes and keeps the live preview of the current one.
class StrokeRecorder {
 public:
  explicit StrokeRecorder(SmootherParams p);
  /// Draw button pressed at t_ns. A begin while drawing ends the current stroke first.
  void begin(std::int64_t t_ns, std::uint8_t tool);
  /// Draw button released at t_ns (ignored when not drawing).
  void end(std::int64_t t_ns);
  /// Marks the current stroke as a sharp (crease) curve.
  void mark_sharp();
  /// A fused pose. Returns true when it extended the live stroke's preview.
  bool add(const PoseSample& s);
  /// Strokes whose end is complete: a pose at or after the end time arrived, or `now_ns` is
  /// end_grace_s past the end time (pose, event and wall times share CLOCK_MONOTONIC).
  std::vector<RawStroke> take_finished(std::int64_t now_ns);
  bool drawing() const { return static_cast<bool>(current_); }
  /// Live stroke (when drawing) and its preview.
  const RawStroke* current() const { return current_ ? &*current_ : nullptr; }
  const PreviewSmoother* preview() const { return preview_ ? &*preview_ : nullptr; }

 private:
  void feed_preview(const PoseSample& s);
  SmootherParams p_;
  std::deque<PoseSample> history_;
  std::optional<RawStroke> current_;
  std::optional<PreviewSmoother> preview_;
  std::vector<RawStroke> ending_;  // released, waiting for their last poses
  std::uint64_t next_id_ = 1;
  std::int64_t last_pose_ns_ = 0;
};

}  // namespace fires::curve_smoother
