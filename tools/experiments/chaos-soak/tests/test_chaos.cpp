// The chaos soak's logic on its own: schedule, recovery tracking, percentiles, counts check.
#include <doctest/doctest.h>

#include <algorithm>
#include <map>
#include <stdexcept>

#include "fires/chaos/chaos.hpp"

using namespace fires::chaos;

namespace {
const std::vector<std::string> kNodes = {"matcher",  "triangulator", "identifier",  "fuser",
                                         "smoother", "recorder",     "fires_record"};
constexpr std::int64_t kS = 1'000'000'000;
}  // namespace

TEST_CASE("the schedule is seeded, spaced, faults every node and both kinds") {
  ScheduleOptions o;
  o.seconds = 600;
  o.nodes = kNodes;
  const auto a = make_schedule(o);
  CHECK(a.size() == 61);  // floor((600 - 6 - 15) / 9.5) + 1
  CHECK(a == make_schedule(o));
  o.seed = 2;
  CHECK_FALSE(a == make_schedule(o));
  std::map<std::string, int> per_node;
  int stops = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ++per_node[a[i].node];
    stops += a[i].kind == FaultKind::Stop;
    CHECK(a[i].at_s >= 6);
    CHECK(a[i].at_s <= 600 - 15);
    if (i) CHECK(a[i].at_s - a[i - 1].at_s == doctest::Approx(9.5));
    // The same node comes back only after all the others: 7 × 9.5 s > the 60 s restart window.
    if (i >= kNodes.size()) CHECK(a[i].node == a[i - kNodes.size()].node);
  }
  CHECK(per_node.size() == kNodes.size());
  for (const auto& [n, k] : per_node) CHECK(k >= 8);
  CHECK(stops > 5);
  CHECK(stops < 40);

  // A short run: every kind present even when the draw gave only one.
  o.seconds = 45;
  o.spacing_s = 7;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    o.seed = seed;
    const auto s = make_schedule(o);
    REQUIRE(s.size() == 4);
    CHECK(std::any_of(s.begin(), s.end(), [](const PlannedFault& f) { return f.kind == FaultKind::Stop; }));
    CHECK(std::any_of(s.begin(), s.end(), [](const PlannedFault& f) { return f.kind == FaultKind::Kill; }));
  }
  o.nodes.clear();
  CHECK_THROWS_AS(make_schedule(o), std::invalid_argument);
}

TEST_CASE("recovery is the first valid pose captured after the fault") {
  RecoveryTracker t;
  t.fault("fuser", FaultKind::Kill, 10 * kS);
  t.pose(10 * kS + 50'000'000, 10 * kS - 10'000'000, true);     // captured before the fault: in flight
  t.pose(10 * kS + 600'000'000, 10 * kS + 500'000'000, false);  // not valid
  CHECK_FALSE(t.recovered());
  t.node_output("fuser", 10 * kS + 700'000'000);
  t.pose(10 * kS + 800'000'000, 10 * kS + 700'000'000, true);
  CHECK(t.recovered());
  t.curve(14 * kS, 11 * kS);  // a stroke begun after the recovery
  t.curve(15 * kS, 9 * kS);   // overlapped the fault
  t.fault("matcher", FaultKind::Stop, 20 * kS);
  CHECK_THROWS_AS(t.fault("x", FaultKind::Kill, 21 * kS), std::logic_error);
  t.give_up();
  t.fault("smoother", FaultKind::Kill, 30 * kS);
  t.pose(31 * kS, 30 * kS + 1, true);
  t.curve(40 * kS, 35 * kS);
  t.curve(41 * kS, 36 * kS);
  const auto& f = t.faults();
  REQUIRE(f.size() == 3);
  CHECK(*f[0].recovery_s() == doctest::Approx(0.8));
  CHECK(*f[0].node_back_ns == 10 * kS + 700'000'000);
  CHECK_FALSE(f[1].recovery_s());
  CHECK(*f[2].recovery_s() == doctest::Approx(1.0));
  CHECK(t.curves_after_each() == std::vector<int>{1, 0, 2});
  CHECK(t.curves_after_last_fault() == 2);
  CHECK(t.curves() == 4);
  CHECK(t.curves_received_before(15 * kS) == 1);
  CHECK(t.curves_received_before(0) == 0);

  const auto kills = summarize(f, FaultKind::Kill);
  CHECK(kills.n == 2);
  CHECK(*kills.p50 == doctest::Approx(0.8));
  CHECK(*kills.max == doctest::Approx(1.0));
  const auto stops = summarize(f, FaultKind::Stop);
  CHECK(stops.n == 1);
  CHECK_FALSE(stops.p95);  // the one stop never recovered
}

TEST_CASE("nearest-rank percentiles") {
  CHECK_FALSE(percentile({}, 0.5));
  std::vector<double> v;
  for (int i = 1; i <= 20; ++i) v.push_back(i);
  CHECK(*percentile(v, 0.5) == 10);
  CHECK(*percentile(v, 0.95) == 19);
  CHECK(*percentile(v, 1.0) == 20);
  CHECK(*percentile({3.0}, 0.95) == 3.0);
}

TEST_CASE("counts are consistent when stored + lost + overflow == published == the publisher's count") {
  std::vector<TopicAccount> t(3);
  t[0] = {"camleft/frames", 900, 100, 0, 1000, 1000};
  t[1] = {"fuser/pose", 500, 3, 0, std::nullopt, std::nullopt};  // publisher restarted
  t[2] = {"pen/imu", 2000, 0, 1, 2001, std::nullopt};
  auto c = check_counts(t);
  CHECK(c.consistent);
  CHECK(c.checked == 2);
  CHECK(c.unknown == 1);
  t[2].lost = 5;
  c = check_counts(t);
  CHECK_FALSE(c.consistent);
  REQUIRE(c.problems.size() == 1);
  CHECK(c.problems[0] == "pen/imu: stored 2000 + lost 5 + overflow 1 != published 2001");
  t[2].lost = 0;
  t[0].publisher_messages = 999;
  CHECK_FALSE(check_counts(t).consistent);
}
