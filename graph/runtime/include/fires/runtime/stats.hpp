// fires/runtime/stats.hpp — counters and rolling percentiles for per-topic statistics.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace fires::runtime {

/// Keeps the last `capacity` samples; percentiles are computed over them on demand.
class RollingSamples {
 public:
  explicit RollingSamples(std::size_t capacity = 2048) : capacity_(capacity) { data_.reserve(capacity); }

  void add(double v) {
    if (data_.size() < capacity_) {
      data_.push_back(v);
    } else {
      data_[next_] = v;
      next_ = (next_ + 1) % capacity_;
    }
    max_ = std::max(max_, v);
    ++count_;
  }

  /// q in [0, 1]; 0 when empty.
  double percentile(double q) const {
    if (data_.empty()) return 0;
    scratch_ = data_;
    const auto k = static_cast<std::size_t>(q * static_cast<double>(scratch_.size() - 1) + 0.5);
    std::nth_element(scratch_.begin(), scratch_.begin() + static_cast<std::ptrdiff_t>(k), scratch_.end());
    return scratch_[k];
  }
  /// Maximum over all samples ever added.
  double max() const { return count_ ? max_ : 0; }
  std::size_t count() const { return count_; }
  bool empty() const { return count_ == 0; }

 private:
  std::size_t capacity_;
  std::vector<double> data_;
  mutable std::vector<double> scratch_;
  std::size_t next_ = 0;
  std::size_t count_ = 0;
  double max_ = 0;
};

/// Message/byte counters with a rate over the interval between two snapshots.
struct TrafficCounter {
  std::uint64_t messages = 0;
  std::uint64_t bytes = 0;
  std::uint64_t drops = 0;
  std::uint64_t rejected = 0;

  double rate_hz = 0;
  double bandwidth_bps = 0;

  /// Updates rate_hz/bandwidth_bps from the counts since the previous call. Calls closer than
  /// 100 ms to the previous one keep the current rate (the heartbeat and the _stats timer fire
  /// together; a microsecond interval would read as a rate of 0).
  void snapshot(std::int64_t now) {
    if (last_ns_ != 0 && now - last_ns_ < 100'000'000) return;
    if (last_ns_ != 0 && now > last_ns_) {
      const double dt = static_cast<double>(now - last_ns_) * 1e-9;
      rate_hz = static_cast<double>(messages - last_messages_) / dt;
      bandwidth_bps = static_cast<double>(bytes - last_bytes_) / dt;
    }
    last_ns_ = now;
    last_messages_ = messages;
    last_bytes_ = bytes;
  }

 private:
  std::int64_t last_ns_ = 0;
  std::uint64_t last_messages_ = 0;
  std::uint64_t last_bytes_ = 0;
};

}  // namespace fires::runtime
