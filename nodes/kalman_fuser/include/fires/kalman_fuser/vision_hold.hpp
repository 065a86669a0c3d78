// fires/kalman_fuser/vision_hold.hpp — a bounded reorder window in front of PenFuser: vision poses
// wait until the IMU stream has passed their time, so the fuser sees both inputs in time order
// whatever order their messages arrive in.
//
// Why: PenFuser::add_vision(t) consumes the buffered IMU samples up to t; an IMU sample at or
// before t that arrives after that vision pose is "late" and only corrects the tilt. Which samples
// are late depended on the arrival interleaving (the IMU is normally ~1 ms behind its time and a
// vision pose ~14 ms, but a loaded machine delays the pen link by tens of ms), so two runs over the
// same messages — a live run and its replay — fused differently.
//
// Rule: a vision pose at t is released once an IMU sample at or after t has arrived (each stream
// is in time order, so every sample before t is in), or after `max_wait_s` of waiting (the IMU is
// late by more than that, stalled or absent: the only case where the result still depends on
// timing). Poses are released in arrival order. It also waits while the IMU is absent (before the
// pen connects, during a dropout): releasing at once then would make the first samples after it
// late or not depending on their transport time. What it costs: the wait, measured per pose
// (waits()) — 0 while the IMU is ahead of the vision, as it normally is.
//
//   VisionHold<Pose> hold({.max_wait_s = 0.03});
//   for (auto& v : hold.imu(t_imu, now)) fuse(v);      // on each IMU sample
//   for (auto& v : hold.vision(t, now, pose)) fuse(v); // on each vision pose
//   for (auto& v : hold.expire(now)) fuse(v);          // at hold.deadline()
#pragma once

#include <cstdint>
#include <deque>
#include <limits>
#include <optional>
#include <stdexcept>
#include <utility>
#include <vector>

namespace fires::kalman_fuser {

struct VisionHoldParams {
  /// Longest a vision pose waits for the IMU, s (0: no wait, arrival order).
  double max_wait_s = 0.05;
  void validate() const {
    if (!(max_wait_s >= 0 && max_wait_s <= 1)) throw std::invalid_argument("imu_wait must be in [0, 1] s");
  }
};

template <class V>
class VisionHold {
 public:
  explicit VisionHold(VisionHoldParams p = {}) : p_(p) { p_.validate(); }

  /// An IMU sample at t_ns (the time the fuser uses for it) arrived at now_ns: the poses now due.
  std::vector<V> imu(std::int64_t t_ns, std::int64_t now_ns) {
    if (t_ns > newest_imu_ns_) newest_imu_ns_ = t_ns;
    return release(now_ns);
  }
  /// A vision pose at t_ns arrived at now_ns (CLOCK_MONOTONIC): the poses now due, perhaps this one.
  std::vector<V> vision(std::int64_t t_ns, std::int64_t now_ns, V v) {
    held_.push_back({t_ns, now_ns, std::move(v)});
    return release(now_ns);
  }
  /// The poses that have waited max_wait_s at now_ns (and any due behind them).
  std::vector<V> expire(std::int64_t now_ns) { return release(now_ns); }
  /// Every held pose (the end of the streams).
  std::vector<V> drain() {
    std::vector<V> out;
    for (auto& h : held_) out.push_back(std::move(h.v));
    held_.clear();
    return out;
  }
  /// When the oldest held pose's wait ends (CLOCK_MONOTONIC ns), if one is held.
  std::optional<std::int64_t> deadline() const {
    if (held_.empty()) return std::nullopt;
    return held_.front().arrival_ns + static_cast<std::int64_t>(p_.max_wait_s * 1e9);
  }
  /// Per released pose (the first kMaxWaits), how long it waited, s; and how many were released
  /// by the time limit.
  static constexpr std::size_t kMaxWaits = 1'000'000;
  const std::vector<double>& waits() const { return waits_; }
  std::uint64_t timed_out() const { return timed_out_; }
  /// Of those, the ones released while the IMU was streaming (its newest sample at most 0.1 s
  /// before the pose), i.e. late rather than absent.
  std::uint64_t timed_out_late() const { return timed_out_late_; }

 private:
  struct Held {
    std::int64_t t_ns, arrival_ns;
    V v;
  };

  std::vector<V> release(std::int64_t now_ns) {
    std::vector<V> out;
    while (!held_.empty()) {
      const Held& h = held_.front();
      const bool imu_passed = newest_imu_ns_ >= h.t_ns;
      const bool waited = now_ns - h.arrival_ns >= static_cast<std::int64_t>(p_.max_wait_s * 1e9);
      if (!imu_passed && !waited) break;
      if (!imu_passed) {
        ++timed_out_;
        // The IMU was streaming (a sample within 0.1 s before the pose), only late: the case in
        // which the result depends on timing. Otherwise it was absent (pen not connected).
        if (h.t_ns - newest_imu_ns_ <= 100'000'000) ++timed_out_late_;
      }
      if (waits_.size() < kMaxWaits) waits_.push_back(static_cast<double>(now_ns - h.arrival_ns) * 1e-9);
      out.push_back(std::move(held_.front().v));
      held_.pop_front();
    }
    return out;
  }

  VisionHoldParams p_;
  std::deque<Held> held_;
  std::int64_t newest_imu_ns_ = std::numeric_limits<std::int64_t>::min() / 2;
  std::vector<double> waits_;
  std::uint64_t timed_out_ = 0, timed_out_late_ = 0;
};

}  // namespace fires::kalman_fuser
