#include "fires/curve_smoother/gaussian.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace fires::curve_smoother {

GaussianKernel::GaussianKernel(double window_s, int taps) : window_(window_s) {
  if (!(window_s > 0) || !std::isfinite(window_s)) throw std::invalid_argument("Gaussian window must be > 0 s");
  if (taps < 3) throw std::invalid_argument("Gaussian kernel needs at least 3 points");
  table_.resize(static_cast<std::size_t>(taps));
  const double s = sigma();
  for (int k = 0; k < taps; ++k) {
    const double dt = -0.5 * window_ + window_ * k / (taps - 1);
    table_[static_cast<std::size_t>(k)] = std::exp(-0.5 * dt * dt / (s * s));
  }
}

double GaussianKernel::weight(double dt) const {
  const double x = (dt + 0.5 * window_) / window_ * static_cast<double>(table_.size() - 1);
  if (!(x >= 0) || x > static_cast<double>(table_.size() - 1)) return 0.0;
  const auto k = std::min(static_cast<std::size_t>(x), table_.size() - 2);
  const double f = x - static_cast<double>(k);
  return table_[k] * (1 - f) + table_[k + 1] * f;
}

Eigen::Vector3d kernel_average(const std::vector<double>& t, const std::vector<Eigen::Vector3d>& x, std::size_t i,
                               std::size_t lo, std::size_t hi, const GaussianKernel& k) {
  // Weighted mean and, for the sample-time imbalance, the weighted slope about it.
  double ws = 0, wt = 0;
  Eigen::Vector3d wx = Eigen::Vector3d::Zero();
  for (std::size_t j = lo; j < hi; ++j) {
    const double w = k.weight(t[j] - t[i]);
    ws += w;
    wt += w * (t[j] - t[i]);
    wx += w * x[j];
  }
  if (!(ws > 0)) return x[i];
  const double tm = wt / ws;  // weighted mean time offset (0 for symmetric sampling)
  const Eigen::Vector3d xm = wx / ws;
  if (std::abs(tm) < 1e-12) return xm;
  double stt = 0;
  Eigen::Vector3d stx = Eigen::Vector3d::Zero();
  for (std::size_t j = lo; j < hi; ++j) {
    const double w = k.weight(t[j] - t[i]);
    const double d = t[j] - t[i] - tm;
    stt += w * d * d;
    stx += w * d * (x[j] - xm);
  }
  if (!(stt > 1e-18 * ws)) return xm;
  return xm - (stx / stt) * tm;
}

namespace {
std::vector<Eigen::Vector3d> one_pass(const std::vector<double>& t, const std::vector<Eigen::Vector3d>& x,
                                      const GaussianKernel& k) {
  std::vector<Eigen::Vector3d> out(x.size());
  const double half = 0.5 * k.window();
  std::size_t lo = 0, hi = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    while (t[lo] < t[i] - half) ++lo;
    while (hi < x.size() && t[hi] <= t[i] + half) ++hi;
    out[i] = kernel_average(t, x, i, lo, hi, k);
  }
  return out;
}
}  // namespace

std::vector<Eigen::Vector3d> gaussian_smooth(const std::vector<double>& times,
                                             const std::vector<Eigen::Vector3d>& points, const GaussianKernel& kernel,
                                             int passes) {
  if (times.size() != points.size()) throw std::invalid_argument("gaussian_smooth: times and points differ in size");
  for (std::size_t i = 1; i < times.size(); ++i)
    if (times[i] < times[i - 1]) throw std::invalid_argument("gaussian_smooth: sample times decrease");
  std::vector<Eigen::Vector3d> x = points;
  for (int p = 0; p < passes; ++p) x = one_pass(times, x, kernel);
  return x;
}

PreviewSmoother::PreviewSmoother(double lag_s, int taps) : lag_(lag_s), kernel_(2.0 * lag_s * 1.5, taps) {
  // The kernel table spans ±1.5 lag (σ = lag/2), the window used is truncated to ±lag (±2σ).
  if (!(lag_s > 0)) throw std::invalid_argument("preview lag must be > 0 s");
}

void PreviewSmoother::add(double t, const Eigen::Vector3d& p) {
  if (!t_.empty() && t < t_.back()) throw std::invalid_argument("preview: sample time decreased");
  t_.push_back(t);
  p_.push_back(p);
}

Eigen::Vector3d PreviewSmoother::smooth_at(std::size_t i) const {
  std::size_t hi = i;
  while (hi < t_.size() && t_[hi] - t_[i] <= lag_) ++hi;
  return kernel_average(t_, p_, i, first_window_, hi, kernel_);
}

std::size_t PreviewSmoother::update() {
  std::size_t n = 0;
  while (out_t_.size() < t_.size() && t_.back() >= t_[out_t_.size()] + lag_) {
    const std::size_t i = out_t_.size();
    while (t_[first_window_] < t_[i] - lag_) ++first_window_;
    out_p_.push_back(smooth_at(i));
    out_t_.push_back(t_[i]);
    ++n;
  }
  return n;
}

void PreviewSmoother::finish() {
  update();
  while (out_t_.size() < t_.size()) {
    const std::size_t i = out_t_.size();
    while (t_[first_window_] < t_[i] - lag_) ++first_window_;
    out_p_.push_back(smooth_at(i));
    out_t_.push_back(t_[i]);
  }
}

}  // namespace fires::curve_smoother
