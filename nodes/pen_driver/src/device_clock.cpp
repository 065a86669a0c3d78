#include "fires/pen_driver/device_clock.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace fires::pen_driver {

DeviceClock::DeviceClock(Options o) : opt_(o) {
  if (!(opt_.nominal_rate_hz > 0) || !std::isfinite(opt_.nominal_rate_hz))
    throw std::invalid_argument("device clock: the nominal rate must be > 0 Hz");
  if (opt_.window < 16) throw std::invalid_argument("device clock: the window must hold ≥ 16 samples");
  if (!(opt_.link_latency_s >= 0)) throw std::invalid_argument("device clock: link latency must be ≥ 0 s");
  period_ = 1.0 / opt_.nominal_rate_hz;
}

void DeviceClock::reset() {
  period_ = 1.0 / opt_.nominal_rate_hz;
  win_.clear();
  min_.clear();
  started_ = false;
  count_ = 0;
  last_out_ = 0;
}

void DeviceClock::rebuild_min() {
  min_.clear();
  for (const auto& [wn, wt] : win_) push_min(wn, wt);
}

void DeviceClock::push_min(double n, double t) {
  const double e = t - n * period_;
  while (!min_.empty() && min_.back().second >= e) min_.pop_back();
  min_.emplace_back(n, e);
}

void DeviceClock::estimate_period() {
  // The earliest arrival (relative to the current period) in each half of the window lies on the
  // jitter-free line; the slope between the two corrects the period.
  const std::size_t half = win_.size() / 2;
  double best[2] = {1e300, 1e300}, best_n[2] = {0, 0};
  for (std::size_t i = 0; i < win_.size(); ++i) {
    const auto& [wn, wt] = win_[i];
    const double e = wt - wn * period_;
    const int h = i < half ? 0 : 1;
    if (e < best[h]) {
      best[h] = e;
      best_n[h] = wn;
    }
  }
  const double span = best_n[1] - best_n[0];
  const double full = win_.back().first - win_.front().first;
  if (!(span > 0 && span >= 0.25 * full)) return;
  double p = period_ + (best[1] - best[0]) / span;
  if (count_ < opt_.window) {
    // Converging from the nominal rate: accept large corrections, but not from a window that
    // is one bunch (a stall, or the start of a stream).
    if (!(p > 0.05 * period_ && p < 20 * period_)) return;
  } else {
    // Converged: a crystal's period hardly moves, so a stall cannot drag the estimate far.
    p = std::clamp(p, period_ * (1 - opt_.max_period_step), period_ * (1 + opt_.max_period_step));
  }
  period_ = p;
  rebuild_min();
}

std::int64_t DeviceClock::update(std::uint64_t index, std::int64_t host_ns) {
  if (!started_) {
    started_ = true;
    n0_ = index;
    t0_ = host_ns;
  }
  ++count_;
  const double n = static_cast<double>(index - n0_);
  const double t = static_cast<double>(host_ns - t0_) * 1e-9;
  win_.emplace_back(n, t);
  push_min(n, t);
  if (win_.size() > opt_.window) {
    const double gone = win_.front().first;
    win_.pop_front();
    if (!min_.empty() && min_.front().first <= gone) min_.pop_front();
  }
  if (win_.size() >= 16 && win_.back().second > win_.front().second && (count_ < 64 || count_ % 16 == 0))
    estimate_period();
  // Every arrival in the window bounds this sample's capture from above: t_i + (n − n_i)·T. The
  // tightest bound is the least-delayed sample projected forward (a sliding minimum).
  const double bound = std::min(t, min_.front().second + n * period_);
  std::int64_t out = t0_ + static_cast<std::int64_t>(std::llround((bound - opt_.link_latency_s) * 1e9));
  if (count_ > 1 && out <= last_out_) out = last_out_ + 1;
  last_out_ = out;
  return out;
}

}  // namespace fires::pen_driver
