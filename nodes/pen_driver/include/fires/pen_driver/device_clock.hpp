// fires/pen_driver/device_clock.hpp — maps the pen's sample index to a smooth host-clock
// estimate of each sample's capture instant, robust to USB/Bluetooth delivery jitter.
//
// Model: host receive time t_n = c_n + L + j_n, where c_n = c_0 + n·T is the capture instant on
// the pen's crystal clock (T ≈ 1/rate, unknown to ~100 ppm), L the fixed link latency and
// j_n ≥ 0 the delivery jitter (queueing, radio retransmissions, a reader that wakes late — all
// delays, never advances). Over a sliding window of (n, t_n) the estimator
//   • takes the period T from the lower envelope: the earliest arrival (relative to the current
//     period) in each half of the window lies on the jitter-free line, so the slope between the
//     two is biased neither by delivery jitter nor by the bunch after a radio stall;
//   • bounds the capture of sample n by every earlier arrival projected forward,
//     c_n + L ≤ t_i + (n − n_i)·T, and returns the tightest bound minus `link_latency_s` —
//     the least-delayed packet of the window sets the clock, the delayed ones do not move it;
//   • never returns an instant earlier than the previous estimate + 1 ns.
// A latency that grows for good is followed once the window (20 s at 100 Hz) has passed.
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
    /// Samples in the window (20 s at 100 Hz).
    std::size_t window = 2000;
    /// Once the window has filled, the period estimate moves at most this fraction per update
    /// (every 16 samples): crystals drift by ppm, radio stalls must not drag the estimate.
    double max_period_step = 2e-4;
    /// Known minimum latency from capture to host receive (serialisation of 22 bytes at 230400
    /// baud ≈ 0.95 ms), subtracted from the estimate, s.
    double link_latency_s = 22 * 10 / 230400.0;
  };
  DeviceClock() : DeviceClock(Options{}) {}
  /// Throws std::invalid_argument for a non-positive rate, a window below 16 or a negative latency.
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
  /// The window has filled once: the period estimate is settled (before, it may be far off).
  bool converged() const { return count_ >= opt_.window; }

 private:
  Options opt_;
  double period_;
  void estimate_period();
  void push_min(double n, double t);
  void rebuild_min();
  std::deque<std::pair<double, double>> win_;  // (n − n0, t − t0 seconds)
  std::deque<std::pair<double, double>> min_;  // sliding minimum of t − n·T: (n, value)
  bool started_ = false;
  std::uint64_t n0_ = 0;
  std::int64_t t0_ = 0;
  std::int64_t last_out_ = 0;
  std::uint64_t count_ = 0;
};

}  // namespace fires::pen_driver
