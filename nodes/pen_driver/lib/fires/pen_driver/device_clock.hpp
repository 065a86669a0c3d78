// fires/pen_driver/device_clock.hpp — maps the pen's sample index to a smooth host-clock
// estimate of each sample's capture instant, robust to USB/Bluetooth delivery jitter.
//
// Model: host receive time t_n = c_n + L + j_n, where c_n = c_0 + n·T is the capture instant on
// the pen's crystal clock (T ≈ 1/rate, unknown to ~100 ppm), L the fixed link latency and
// j_n ≥ 0 the delivery jitter (queueing, radio retransmissions, a reader that wakes late — all
// delays, never advances). The estimator
//   • estimates the period T from the lower envelope of a sliding window of (n, t_n): the
//     earliest arrival in each half of the window (least delayed) gives the slope, which
//     neither delivery jitter nor the bunch after a radio stall can bias,
//   • tracks the offset at the lower envelope of t_n − n·T: a sample that arrives earlier than
//     predicted moves the offset down at once (no capture can follow its own arrival); otherwise
//     the offset creeps up by `rise_gain`·residual, at most `max_rise` per period of time, so it
//     follows drift and latency changes without following jitter or radio stalls,
//   • returns offset + n·T − link_latency, never earlier than the previous estimate + 1 ns.
// reset() at every new connection.
#pragma once

#include <cstdint>
#include <deque>

namespace fires::pen_driver {

class DeviceClock {
 public:
  struct Options {
    /// Nominal packet rate, Hz (the first period estimate).
    double nominal_rate_hz = 100.0;
    /// Samples in the period-estimation window.
    std::size_t window = 1000;
    /// Fraction of a positive residual the offset rises per sample.
    double rise_gain = 0.002;
    /// Largest rise per sample as a fraction of the period (2e-3: 2 ms of latency change per s).
    double max_rise = 2e-3;
    /// Known minimum latency from capture to host receive (serialisation of 22 bytes at 230400
    /// baud ≈ 0.95 ms), subtracted from the estimate, s.
    double link_latency_s = 22 * 10 / 230400.0;
  };
  DeviceClock() : DeviceClock(Options{}) {}
  /// Throws std::invalid_argument for a non-positive rate or a window below 2.
  explicit DeviceClock(Options o);

  /// Adds sample `index` (increasing within a session; gaps allowed) received at host_ns;
  /// returns the estimated capture instant, host CLOCK_MONOTONIC ns.
  std::int64_t update(std::uint64_t index, std::int64_t host_ns);
  void reset();
  /// Current period estimate, s.
  double period_s() const { return period_; }
  double rate_hz() const { return 1.0 / period_; }
  /// Samples since reset().
  std::uint64_t samples() const { return count_; }

 private:
  Options opt_;
  double period_;
  std::deque<std::pair<double, double>> win_;  // (n − n0, t − t0 seconds)
  bool started_ = false;
  std::uint64_t n0_ = 0;
  std::int64_t t0_ = 0;
  // Lower-envelope arrival estimate of the last sample: re-anchored every update, so a change
  // of the period estimate only moves the one-step extrapolation.
  double anchor_n_ = 0, anchor_t_ = 0;
  std::int64_t last_out_ = 0;
  std::uint64_t count_ = 0;
};

}  // namespace fires::pen_driver
