// VisionHold, the fuser's reorder window: vision poses wait for the IMU stream to pass their time,
// at most max_wait_s; no wait when the IMU is ahead or absent; released in arrival order.
#include <doctest/doctest.h>

#include <algorithm>

#include "fires/kalman_fuser/vision_hold.hpp"

using fires::kalman_fuser::VisionHold;
using fires::kalman_fuser::VisionHoldParams;

namespace {
constexpr std::int64_t ms = 1'000'000;
}

TEST_CASE("vision hold: a pose waits for the IMU sample at or after its time, then goes at once") {
  VisionHold<int> h(VisionHoldParams{0.03});
  CHECK(h.vision(1000 * ms, 1014 * ms, 1).empty());  // no IMU yet: it may be in transit
  CHECK(h.imu(1005 * ms, 1015 * ms) == std::vector<int>{1});
  CHECK(h.vision(1033 * ms, 1047 * ms, 2).empty());           // the newest IMU sample (1005) is before 1033
  CHECK(h.vision(1040 * ms, 1054 * ms, 3).empty());           // queued behind pose 2
  CHECK(h.deadline() == 1077 * ms);                           // pose 2's arrival + 30 ms
  CHECK(h.imu(1035 * ms, 1056 * ms) == std::vector<int>{2});  // 1035 ≥ 1033: pose 2 due, pose 3 not
  CHECK(h.imu(1040 * ms, 1058 * ms) == std::vector<int>{3});  // exactly its time counts
  CHECK(h.vision(1070 * ms, 1084 * ms, 4).empty());
  CHECK(h.expire(1100 * ms).empty());                 // waited 16 ms of 30
  CHECK(h.expire(1114 * ms) == std::vector<int>{4});  // the IMU stalled: released by the limit
  CHECK(h.timed_out() == 1);
  REQUIRE(h.waits().size() == 4);
  CHECK(h.waits()[0] == doctest::Approx(0.001));
  CHECK(h.waits()[1] == doctest::Approx(0.009));
  CHECK(h.waits()[2] == doctest::Approx(0.004));
  CHECK(h.waits()[3] == doctest::Approx(0.030));
  // The IMU gone: every pose waits the full limit; the end of the streams releases the rest.
  CHECK(h.vision(1300 * ms, 1314 * ms, 5).empty());
  CHECK(h.expire(1344 * ms) == std::vector<int>{5});
  CHECK(h.vision(1333 * ms, 1347 * ms, 6).empty());
  CHECK(h.drain() == std::vector<int>{6});
  CHECK_FALSE(h.deadline());
}

TEST_CASE("vision hold: the released sequence does not depend on how IMU and vision interleave") {
  // Vision every 33 ms (arriving 14 ms after its time), IMU every 10 ms; two interleavings.
  auto run = [](std::int64_t imu_lag) {
    VisionHold<std::int64_t> h(VisionHoldParams{0.05});
    std::vector<std::pair<std::int64_t, std::int64_t>> events;  // (arrival, +t vision / -t imu)
    for (std::int64_t t = 0; t < 1000 * ms; t += 33 * ms) events.push_back({t + 14 * ms, t + 1});
    for (std::int64_t t = 0; t < 1000 * ms; t += 10 * ms) events.push_back({t + imu_lag, -(t + 1)});
    std::sort(events.begin(), events.end());
    // What each pose saw: the IMU samples that had arrived when it was released.
    std::vector<std::pair<std::int64_t, std::int64_t>> seen;
    std::int64_t newest = -1;
    for (const auto& [arrival, e] : events) {
      std::vector<std::int64_t> out;
      if (e < 0) {
        newest = -e - 1;
        out = h.imu(newest, arrival);
      } else {
        out = h.vision(e - 1, arrival, e - 1);
      }
      for (auto v : out) seen.push_back({v, newest});
    }
    for (auto v : h.drain()) seen.push_back({v, newest});
    return seen;
  };
  const auto fast = run(1 * ms), slow = run(25 * ms);  // IMU 1 ms or 25 ms behind its time
  REQUIRE(fast.size() == slow.size());
  for (std::size_t i = 0; i < fast.size(); ++i) {
    CAPTURE(i);
    CHECK(fast[i].first == slow[i].first);
    // Both had the IMU up to the pose's time: the fuser consumes the same samples before it.
    CHECK(fast[i].second >= fast[i].first);
    CHECK(slow[i].second >= slow[i].first);
    CHECK(slow[i].second - slow[i].first < 10 * ms);  // ... and waited for no more than the next one
  }
}
