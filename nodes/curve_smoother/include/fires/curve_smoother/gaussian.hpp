// fires/curve_smoother/gaussian.hpp — Gaussian smoothing of a pen-tip trajectory in time
// (thesis §4.1.3, "Real Time Smoothing").
//
// The thesis convolves the data with a Gaussian kernel discretised in 300 points and repeats the
// filtering 3 times; the temporal window is chosen from the expected distance of the work area.
// Samples arrive at the camera rate with jitter and gaps, so the convolution is taken in time:
// x̃(t_i) = Σ_j w(t_j − t_i) x_j / Σ_j w(t_j − t_i), with w looked up (linear interpolation) in
// the 300-point table spanning the window [−W/2, W/2] (σ = W/6). When the samples inside the
// window are not symmetric about t_i (timestamp jitter, dropped frames, the ends of a stroke
// where the kernel is truncated) the weighted mean time differs from t_i and the plain average
// would drag the point along the motion; the weighted least-squares slope moves it back to t_i
// (a local-linear correction that is exactly zero for symmetric, uniform sampling, where this is
// the thesis's convolution).
//
// A Gaussian with both sides is not causal. The live preview therefore runs it as a fixed-lag
// smoother (PreviewSmoother): the sample at t_i is smoothed, with the kernel truncated to
// [t_i − lag, t_i + lag] (σ = lag/2), as soon as a sample at or after t_i + lag has arrived, so a
// preview point is never more than `lag` plus one sample interval older than the newest pose, and
// straight-line motion is reproduced without positional lag (the kernel is symmetric).
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace fires::curve_smoother {

/// The Gaussian of the thesis, tabulated in `taps` points over a window of `window_s` seconds.
class GaussianKernel {
 public:
  /// Throws std::invalid_argument when window_s ≤ 0 or taps < 3.
  explicit GaussianKernel(double window_s, int taps = 300);
  /// Weight at time offset dt (s): table lookup with linear interpolation, 0 outside the window.
  double weight(double dt) const;
  double window() const { return window_; }
  double sigma() const { return window_ / 6.0; }
  int taps() const { return static_cast<int>(table_.size()); }

 private:
  double window_;
  std::vector<double> table_;
};

/// Gaussian-weighted average of x[lo, hi) about sample i with the local-linear time correction.
Eigen::Vector3d kernel_average(const std::vector<double>& t, const std::vector<Eigen::Vector3d>& x, std::size_t i,
                               std::size_t lo, std::size_t hi, const GaussianKernel& k);

/// `passes` convolutions of the samples with the kernel (times in seconds, any spacing,
/// non-decreasing). Throws std::invalid_argument when sizes differ or times decrease.
std::vector<Eigen::Vector3d> gaussian_smooth(const std::vector<double>& times,
                                             const std::vector<Eigen::Vector3d>& points, const GaussianKernel& kernel,
                                             int passes = 3);

/// The causal fixed-lag preview of one stroke.
class PreviewSmoother {
 public:
  /// lag_s > 0: the delay after which a sample is smoothed (kernel half-width). Throws
  /// std::invalid_argument otherwise.
  explicit PreviewSmoother(double lag_s, int taps = 300);
  /// Appends a sample (time must not decrease; a decreasing time throws std::invalid_argument).
  void add(double t, const Eigen::Vector3d& p);
  /// Smooths every sample whose right half-window is complete; returns how many became ready.
  std::size_t update();
  /// Smooths the remaining samples with the truncated kernel (end of the stroke).
  void finish();
  /// Smoothed samples so far (times and positions), oldest first.
  const std::vector<double>& times() const { return out_t_; }
  const std::vector<Eigen::Vector3d>& points() const { return out_p_; }
  double lag() const { return lag_; }
  /// Number of raw samples received.
  std::size_t raw_count() const { return t_.size(); }

 private:
  Eigen::Vector3d smooth_at(std::size_t i) const;
  double lag_;
  GaussianKernel kernel_;
  std::vector<double> t_;
  std::vector<Eigen::Vector3d> p_;
  std::vector<double> out_t_;
  std::vector<Eigen::Vector3d> out_p_;
  std::size_t first_window_ = 0;  // first raw sample that can still be inside a window
};

}  // namespace fires::curve_smoother
