#include "fires/pen_driver/device_clock.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace fires::pen_driver {

DeviceClock::DeviceClock(Options o) : opt_(o) {
  if (!(opt_.nominal_rate_hz > 0) || !std::isfinite(opt_.nominal_rate_hz))
    throw std::invalid_argument("device clock: the nominal rate must be > 0 Hz");
  if (opt_.window < 2) throw std::invalid_argument("device clock: the window must hold ≥ 2 samples");
  if (!(opt_.rise_gain >= 0 && opt_.rise_gain <= 1)) throw std::invalid_argument("device clock: rise_gain must be in [0, 1]");
  if (!(opt_.max_rise >= 0 && opt_.max_rise < 0.1)) throw std::invalid_argument("device clock: max_rise must be in [0, 0.1)");
  period_ = 1.0 / opt_.nominal_rate_hz;
}

void DeviceClock::reset() {
  period_ = 1.0 / opt_.nominal_rate_hz;
  win_.clear();
  started_ = false;
  count_ = 0;
  last_out_ = 0;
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
  if (win_.size() > opt_.window) win_.pop_front();
  if (win_.size() >= 16) {
    // Period from the lower envelope: the earliest arrival (relative to the current period) in
    // each half of the window lies on the jitter-free line, so the slope between the two is
    // unaffected by delivery jitter and by bunches after radio stalls.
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
    if (span >= 0.25 * full && span > 0) {
      const double p = period_ + (best[1] - best[0]) / span;
      if (p > 0) period_ = p;
    }
  }
  if (count_ == 1) {
    anchor_t_ = t;
  } else {
    const double predicted = anchor_t_ + (n - anchor_n_) * period_;
    const double r = t - predicted;
    anchor_t_ = r < 0 ? t : predicted + std::min(opt_.rise_gain * r, opt_.max_rise * period_);
  }
  anchor_n_ = n;
  const double est = anchor_t_ - opt_.link_latency_s;
  std::int64_t out = t0_ + static_cast<std::int64_t>(std::llround(est * 1e9));
  if (count_ > 1 && out <= last_out_) out = last_out_ + 1;
  last_out_ = out;
  return out;
}

}  // namespace fires::pen_driver
