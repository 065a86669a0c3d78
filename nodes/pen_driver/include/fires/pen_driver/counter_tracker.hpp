// fires/pen_driver/counter_tracker.hpp — unwraps the pen's 8-bit packet counter into a sample
// index and counts lost packets (wrap-aware).
//
// The counter advances by one per packet sent, so a step of d (mod 256) means d − 1 packets were
// lost. A step alone cannot tell 3 lost packets from 259; when the caller passes how many packet
// periods elapsed since the previous accepted packet, whole wraps are added back:
// gap = d + 256·max(0, round((elapsed − d)/256)). The hint only ever adds wraps, because radio
// stalls deliver packets in bunches (short arrival gaps across real losses). A stall also
// delays a packet without any loss, so callers subtract the longest stall they tolerate from the
// elapsed time first (the pen driver's `max_stall`); the estimate stays right while that
// allowance and the excess of a stall over it are each below 128 periods.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

namespace fires::pen_driver {

class CounterTracker {
 public:
  struct Step {
    /// Unwrapped index of this packet (the first accepted packet of a session has index 0).
    std::uint64_t index = 0;
    /// Packets lost between the previous accepted packet and this one.
    std::uint64_t lost = 0;
    /// Same counter as the previous packet with no time elapsed to explain a wrap: a repeat.
    bool duplicate = false;
  };

  /// elapsed_periods: time since the previous accepted packet in packet periods, NaN = unknown.
  Step next(std::uint8_t counter, double elapsed_periods = std::numeric_limits<double>::quiet_NaN()) {
    Step s;
    if (!started_) {
      started_ = true;
      last_ = counter;
      return s;
    }
    const std::uint64_t d = static_cast<std::uint8_t>(counter - last_);
    std::uint64_t wraps = 0;
    if (std::isfinite(elapsed_periods)) {
      const double k = std::nearbyint((elapsed_periods - static_cast<double>(d)) / 256.0);
      if (k > 0) wraps = static_cast<std::uint64_t>(k);
    }
    const std::uint64_t gap = d + 256 * wraps;
    if (gap == 0) {
      s.duplicate = true;
      s.index = index_;
      ++duplicates_;
      return s;
    }
    index_ += gap;
    last_ = counter;
    s.index = index_;
    s.lost = gap - 1;
    lost_ += s.lost;
    return s;
  }
  /// Forget the stream (new connection): the next packet starts a new session at index 0.
  void reset() {
    started_ = false;
    index_ = 0;
  }
  bool started() const { return started_; }
  std::uint64_t lost_total() const { return lost_; }
  std::uint64_t duplicates() const { return duplicates_; }

 private:
  bool started_ = false;
  std::uint8_t last_ = 0;
  std::uint64_t index_ = 0;
  std::uint64_t lost_ = 0;
  std::uint64_t duplicates_ = 0;
};

}  // namespace fires::pen_driver
