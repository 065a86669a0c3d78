// Driver ↔ simulator over a real pty, three real processes (simulator, driver node, this
// test's sink node): 60 s at 100 Hz bit-identical with zero loss; faults accounted exactly;
// disconnect and reappear; pitch/roll at rest match the true pose.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "fires/pen_driver/tilt.hpp"
#include "pen_harness.hpp"

using namespace fires;
using namespace fires::runtime;
using namespace fires::launch;
using namespace fires::test::pen;
using nlohmann::json;

namespace {

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

bool same_raw(const msgs::ImuSampleT& s, const json& rec) {
  const auto a = raw3(rec["accel"]), g = raw3(rec["gyro"]), m = raw3(rec["mag"]);
  return s.counter == rec["counter"].get<int>() && s.accel_raw->x() == a[0] && s.accel_raw->y() == a[1] &&
         s.accel_raw->z() == a[2] && s.gyro_raw->x() == g[0] && s.gyro_raw->y() == g[1] && s.gyro_raw->z() == g[2] &&
         s.mag_raw->x() == m[0] && s.mag_raw->y() == m[1] && s.mag_raw->z() == m[2];
}

/// Pitch/roll of the true pose (from the logged orientation) for records at rest.
pen_driver::PitchRoll true_tilt(const json& rec) {
  const auto& q = rec["q"];
  const Eigen::Quaterniond o(q[0].get<double>(), q[1].get<double>(), q[2].get<double>(), q[3].get<double>());
  return pen_driver::pitch_roll_from_orientation(o, Eigen::Vector3d(0, -1, 0));
}

/// The pen holds still (a hold segment): no tip velocity, no rotation, 1 g of specific force.
bool at_rest(const json& rec) {
  const Eigen::Vector3d f(rec["f"][0].get<double>(), rec["f"][1].get<double>(), rec["f"][2].get<double>());
  const Eigen::Vector3d w(rec["w"][0].get<double>(), rec["w"][1].get<double>(), rec["w"][2].get<double>());
  const Eigen::Vector3d v(rec["v"][0].get<double>(), rec["v"][1].get<double>(), rec["v"][2].get<double>());
  return std::abs(f.norm() - 9.80665) < 1e-9 && w.norm() < 1e-9 && v.norm() < 1e-12;
}

double angle_diff(double a, double b) { return std::abs(std::remainder(a - b, 2 * 3.141592653589793)); }

}  // namespace

TEST_CASE("60 s at 100 Hz (accelerated ×10) decode bit-identical to the ground truth with zero loss") {
  // 100 packets per simulated second, 10 simulated seconds per wall second (UART included): 6000
  // packets in 6 s; transmission jitter up to 20 ms (simulated) exercises the device clock.
  PenRig rig({"--time-scale", "10", "--init-time", "0.1", "--motion", "tour", "--seed", "3", "--jitter", "0.02"},
             "rate_hz: 1000");
  const bool done = rig.wait_until([&] { return rig.got.imu_count >= 6000; }, 40);
  rig.stop();
  CAPTURE(rig.driver_output);
  CAPTURE(rig.sim_output);
  REQUIRE(done);
  CHECK(rig.driver_exit == 0);
  CHECK(rig.sim_exit == 0);
  const auto& L = rig.truth.imu;
  REQUIRE(L.size() >= 6000);
  std::lock_guard lk(rig.got.mu);
  const auto& S = rig.got.imu;
  std::size_t identical = 0, lost = 0;
  std::vector<double> dev_err, rx_err;
  for (std::size_t k = 0; k < 6000; ++k) {
    const auto& s = *S[k];
    CHECK(s.sample_index == k);
    CHECK(s.session == 1);
    lost += s.lost_before;
    if (L[k]["fate"] == "ok" && same_raw(s, L[k])) ++identical;
    // SI values are the counts times the parts' scales (default axes).
    CHECK(s.accel->x() == doctest::Approx(s.accel_raw->x() * 9.80665 / 1024));
    CHECK(s.gyro->z() == doctest::Approx(s.gyro_raw->z() * 0.070 * 3.141592653589793 / 180));
    CHECK(s.mag->y() == doctest::Approx(s.mag_raw->y() * 1e-7));
    if (k >= 500) {
      const double sample_ns = L[k]["sample_ns"].get<double>();
      dev_err.push_back((static_cast<double>(s.device_ns) - sample_ns) * 1e-6);
      rx_err.push_back((static_cast<double>(s.host_receive_ns) - sample_ns) * 1e-6);
    }
  }
  // The longest wait between two packets at the driver, for reading a failure: a stall longer than
  // the driver's max_stall (pen_harness.cpp) reads as 256+ lost packets.
  std::int64_t longest_gap_ns = 0;
  for (std::size_t k = 1; k < 6000; ++k)
    longest_gap_ns = std::max(longest_gap_ns, S[k]->host_receive_ns - S[k - 1]->host_receive_ns);
  MESSAGE("longest wait between packets at the driver: " << longest_gap_ns * 1e-9 << " s");
  CHECK(identical == 6000);
  CHECK(lost == 0);
  // Device clock: the sample instants are recovered far more tightly than the receive times.
  const double dev_spread = percentile(dev_err, 0.99) - percentile(dev_err, 0.01);
  const double rx_spread = percentile(rx_err, 0.99) - percentile(rx_err, 0.01);
  // Smoothness: consecutive estimates step by the 1 ms wall period.
  std::vector<double> step_err;
  for (std::size_t k = 501; k < 6000; ++k)
    step_err.push_back(std::abs(static_cast<double>(S[k]->device_ns - S[k - 1]->device_ns) * 1e-6 - 1.0));
  MESSAGE("device_ns − sample instant: median " << percentile(dev_err, 0.5) << " ms, p1..p99 spread " << dev_spread
                                                << " ms; host receive spread " << rx_spread << " ms; step error p99 "
                                                << percentile(step_err, 0.99) << " ms");
  // (The machine is shared: the receive spread includes scheduling delays of both processes, and
  // a stall costs the device clock too; the deterministic accuracy test is test_pen_driver.)
  // A stall of the simulator itself (both processes share 2 cores with the rest of the suite) is a
  // real lateness of the device that no clock model can remove: seen at 1.05 ms against a 3.65 ms
  // receive spread under a parallel build; quiet runs give 0.3–0.7 ms against 3.8–7.6 ms. So the
  // bounds hold on a machine that did not stall these processes: a receive spread below 20 ms.
  // Beyond it the stalls are the machine's (23.9 ms device spread at load 13.7; 495 against 508 ms
  // under ASan at load 14, the simulator late): reported, not judged. The clock model's accuracy
  // on its own is test_pen_driver's (simulated time, deterministic).
  const bool quiet = rx_spread < 20;
  const double step_p99 = percentile(step_err, 0.99), dev_median = percentile(dev_err, 0.5);
  if (quiet) {
    CHECK(dev_spread < rx_spread / 3);
    CHECK(dev_spread < 10);
    CHECK(step_p99 < 0.1);
    CHECK(std::abs(dev_median) < 2.0);
  } else {
    const std::string why = "device clock not judged: receive spread " + std::to_string(rx_spread) + " ms (stalls)";
    WARN_MESSAGE(dev_spread < rx_spread / 3, why);
    WARN_MESSAGE(dev_spread < 10, why);
    WARN_MESSAGE(step_p99 < 0.1, why);
    WARN_MESSAGE(std::abs(dev_median) < 2.0, why);
  }
  // Pitch/roll from the accelerometer (α_a, eq. 4.19) against the true pose where the pen rests.
  int rest = 0;
  for (std::size_t k = 0; k < 6000; ++k) {
    if (!at_rest(L[k])) continue;
    ++rest;
    const auto t = true_tilt(L[k]);
    CHECK(std::abs(S[k]->pitch - t.pitch) < 0.02);
    CHECK(angle_diff(S[k]->roll, t.roll) < 0.02 / std::max(0.2, std::cos(t.pitch)));
  }
  CHECK(rest > 500);
  // Protocol: BT_START first, BT_STOP on the driver's clean shutdown; the host set 230400 8N1 raw.
  const auto& C = rig.truth.commands;
  REQUIRE(C.size() >= 2);
  CHECK(C.front()["name"] == "BT_START");
  CHECK(C.front()["accepted"] == true);
  CHECK(C.back()["name"] == "BT_STOP");
  CHECK(C.back()["accepted"] == true);
  bool termios_ok = false;
  for (const auto& e : rig.truth.other)
    if (e["ev"] == "termios") termios_ok = e["ok"] == true && e["raw"] == true && e["settings"] == "230400 8N1 raw";
  CHECK(termios_ok);
  REQUIRE(!rig.got.link.empty());
  const auto& st = *rig.got.link.back();
  CHECK(st.checksum_errors == 0);
  CHECK(st.lost_packets == 0);
  CHECK(st.resyncs == 0);
  CHECK(st.discarded_bytes == 0);
  CHECK(st.imu_packets >= 6000);
  // The device clock's rate estimate: judged like the clock above (855 Hz after a simulator stall
  // under ASan at load 15, receive spread 758 ms).
  if (quiet)
    CHECK(st.device_rate_hz == doctest::Approx(1000).epsilon(0.01));
  else
    WARN_MESSAGE(st.device_rate_hz == doctest::Approx(1000).epsilon(0.01),
                 "device clock rate not judged: receive spread " << rx_spread << " ms (stalls)");
}

TEST_CASE("faults (1 % drops, 1e-4 bit flips, 5 garbage bursts, duplicated bytes) are accounted exactly") {
  PenRig rig({"--time-scale",  "10",   "--init-time",     "0.1",  "--motion",    "figure-eight", "--seed",   "7",
              "--drop-rate",   "0.01", "--bit-flip-rate", "1e-4", "--dup-rate",  "1e-4",         "--bursts", "5",
              "--burst-every", "1100", "--burst-min",     "10",   "--burst-max", "100"},
             "rate_hz: 1000");
  const bool done = rig.wait_until([&] { return rig.got.last_index >= 6000; }, 40);
  rig.stop();
  CAPTURE(rig.driver_output);
  REQUIRE(done);
  CHECK(rig.driver_exit == 0);  // no crash
  CHECK(rig.sim_exit == 0);
  const auto& L = rig.truth.imu;
  std::lock_guard lk(rig.got.mu);
  const auto& S = rig.got.imu;
  REQUIRE(!S.empty());
  // The driver's sample 0 is the first packet that reached it intact.
  std::size_t n0 = 0;
  while (n0 < L.size() && (L[n0]["fate"] == "dropped" || L[n0]["fate"] == "damaged")) ++n0;
  REQUIRE(n0 < L.size());
  REQUIRE(same_raw(*S[0], L[n0]));
  const std::uint64_t n_last = n0 + S.back()->sample_index;
  REQUIRE(n_last < L.size());
  std::uint64_t drops = 0, burst_destroyed = 0, flip_or_dup = 0, undetectable = 0, ok = 0;
  std::set<int> bursts_seen;
  for (std::uint64_t n = n0 + 1; n <= n_last; ++n) {
    const auto fate = L[n]["fate"].get<std::string>();
    if (fate == "dropped")
      ++drops;
    else if (fate == "undetectable")
      ++undetectable;
    else if (fate == "damaged") {
      if (L[n].contains("burst")) {
        ++burst_destroyed;
        bursts_seen.insert(L[n]["burst"].get<int>());
      } else {
        ++flip_or_dup;
      }
    } else {
      ++ok;
    }
  }
  std::uint64_t driver_lost = 0;
  std::set<std::uint64_t> received;
  std::size_t mismatched = 0;
  for (const auto& s : S) {
    driver_lost += s->lost_before;
    received.insert(n0 + s->sample_index);
    const auto& rec = L[n0 + s->sample_index];
    if (!(rec["fate"] == "ok" && same_raw(*s, rec))) ++mismatched;  // a corrupted packet got through
  }
  MESSAGE("packets " << (n_last - n0 + 1) << ": dropped " << drops << ", destroyed by " << bursts_seen.size()
                     << " bursts " << burst_destroyed << ", flips/dups " << flip_or_dup << ", undetectable "
                     << undetectable << "; driver lost " << driver_lost);
  CHECK(undetectable == 0);  // for this seed no damage fools the XOR (the log would say so)
  CHECK(mismatched == 0);    // every corrupted packet rejected, every accepted one bit-identical
  CHECK(driver_lost == drops + burst_destroyed + flip_or_dup);
  CHECK(S.size() == ok + 1);  // every intact packet in the range arrived
  CHECK(bursts_seen.size() == 5);
  CHECK(drops > 30);
  CHECK(flip_or_dup > 30);
  // No good packet after a burst is lost: the first intact packet after each burst arrived.
  for (int b : bursts_seen) {
    std::uint64_t last_hit = 0;
    for (std::uint64_t n = n0; n <= n_last; ++n)
      if (L[n].contains("burst") && L[n]["burst"] == b) last_hit = n;
    std::uint64_t next_ok = last_hit + 1;
    while (next_ok <= n_last && L[next_ok]["fate"] != "ok") ++next_ok;
    CAPTURE(b);
    CHECK(received.count(next_ok) == 1);
  }
  REQUIRE(!rig.got.link.empty());
  const auto& st = *rig.got.link.back();
  CHECK(st.lost_packets == driver_lost);
  CHECK(st.checksum_errors > 0);
  CHECK(st.resyncs > 0);
  CHECK(st.discarded_bytes > 0);
}

TEST_CASE("disconnect and reappear: the driver reconnects, re-sends BT_START and reports the gap") {
  // The link drops at t = 15 s (simulated) and a new pty appears 5 s later (0.5 s wall).
  PenRig rig({"--time-scale", "10", "--init-time", "0.1", "--motion", "static", "--seed", "5", "--disconnect-at", "15",
              "--reappear-after", "5"},
             "rate_hz: 1000, reconnect_min: 0.05, reconnect_max: 0.2");
  const bool done = rig.wait_until([&] { return rig.got.session >= 2 && rig.got.session_count >= 1000; }, 40);
  rig.stop();
  CAPTURE(rig.driver_output);
  REQUIRE(done);
  CHECK(rig.driver_exit == 0);
  std::lock_guard lk(rig.got.mu);
  // Events: connected, disconnected, reconnected with the gap.
  std::vector<const msgs::PenEventT*> link_events;
  for (const auto& e : rig.got.events)
    if (e->kind == msgs::PenEventKind::Connected || e->kind == msgs::PenEventKind::Disconnected)
      link_events.push_back(e.get());
  REQUIRE(link_events.size() == 3);
  CHECK(link_events[0]->kind == msgs::PenEventKind::Connected);
  CHECK(link_events[0]->session == 1);
  CHECK(link_events[1]->kind == msgs::PenEventKind::Disconnected);
  CHECK(link_events[2]->kind == msgs::PenEventKind::Connected);
  CHECK(link_events[2]->session == 2);
  const double gap = link_events[2]->gap_s;
  MESSAGE("reported gap " << gap << " s (link away 0.5 s wall)");
  CHECK(gap > 0.45);  // the link was away 0.5 s: never shorter
  // Retries every reconnect_max (0.2 s) once the backoff has grown: ~0.5–0.7 s idle. The margin is
  // for a descheduled driver on a loaded machine (a retry that runs late lengthens the gap).
  CHECK(gap < 2.0);
  // The simulator saw BT_START twice, the second after the link reappeared.
  std::vector<const json*> starts;
  for (const auto& c : rig.truth.commands)
    if (c["name"] == "BT_START" && c["accepted"] == true) starts.push_back(&c);
  REQUIRE(starts.size() == 2);
  const json* reappear = nullptr;
  for (const auto& e : rig.truth.other)
    if (e["ev"] == "reappear") reappear = &e;
  REQUIRE(reappear);
  CHECK((*starts[1])["ns"].get<std::int64_t>() > (*reappear)["ns"].get<std::int64_t>());
  bool host_lost_to_idle = false;
  for (const auto& s : rig.truth.states)
    if (s["from"] == "streaming" && s["to"] == "idle" && s["cause"] == "host disconnected") host_lost_to_idle = true;
  CHECK(host_lost_to_idle);
  // Both sessions are gap-free and bit-identical: session 1 from the first packet, session 2
  // from the first packet after the second BT_START.
  const auto& L = rig.truth.imu;
  std::size_t m0 = 0;
  while (m0 < L.size() && L[m0]["sample_ns"].get<std::int64_t>() < (*starts[1])["ns"].get<std::int64_t>()) ++m0;
  std::size_t s1 = 0, s2 = 0, bad = 0, tilt_bad = 0;
  for (const auto& s : rig.got.imu) {
    const std::size_t n = s->session == 1 ? s->sample_index : m0 + s->sample_index;
    (s->session == 1 ? s1 : s2)++;
    if (s->lost_before != 0 || n >= L.size() || !same_raw(*s, L[n])) ++bad;
    if (n < L.size()) {
      const auto t = true_tilt(L[n]);
      if (std::abs(s->pitch - t.pitch) > 0.02 || angle_diff(s->roll, t.roll) > 0.05) ++tilt_bad;
    }
  }
  CHECK(bad == 0);
  CHECK(tilt_bad == 0);  // static pen: α_a matches the true pitch/roll on every packet
  CHECK(s1 > 1000);
  CHECK(s2 >= 1000);
  REQUIRE(!rig.got.link.empty());
  CHECK(rig.got.link.back()->reconnects == 1);
  CHECK(rig.got.link.back()->last_gap_s == doctest::Approx(gap));
}
