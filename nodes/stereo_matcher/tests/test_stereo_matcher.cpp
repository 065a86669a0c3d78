// The stereo matcher stage: camera desynchronisation compensation on the blob tracks (thesis
// §4.1.3), the later camera's untracked blobs, and the node's pairing and prior policy.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include <Eigen/Geometry>

#include "fires/stereo_matcher/blob_tracker.hpp"
#include "fires/stereo_matcher/stereo_matcher.hpp"
#include "fires/vision/triangulation.hpp"
#include "rigs.hpp"

using namespace fires;
using vision::BlobObs;

using vision::test_rigs::minoru;
using vision::test_rigs::pen_at;
using vision::test_rigs::PenLeds;

TEST_CASE("blob tracks bring the later camera to the earlier one's instant") {
  const auto g = minoru();
  // The pen moves at 0.4 m/s along a gentle arc at 0.6 m; the right camera is exposed 14 ms after
  // the left at 30 Hz.
  auto leds_at = [](double t) {
    const Eigen::Vector3d tip(0.1 * std::sin(2.0 * t), -0.02 + 0.15 * t, 0.6 + 0.05 * std::sin(1.5 * t));
    return pen_at(tip, {0.2, -1.0, -0.3});
  };
  stereo_matcher::BlobTracker right;
  const double T = 1.0 / 30, offset = 0.014;
  double se_raw = 0, se_aligned = 0;
  int count = 0;
  for (int k = 0; k < 60; ++k) {
    const double tl = k * T, tr = tl + offset;
    const PenLeds Lr = leds_at(tr), Ll = leds_at(tl);
    std::vector<Eigen::Vector2d> pr;
    for (const auto& p : Lr.p) pr.push_back(*g.project_right(p));
    right.update(tr, pr);
    if (k < 2) continue;
    const auto aligned = right.at(tl);
    for (int i = 0; i < 4; ++i) {
      CHECK(right.tracked()[i]);
      const Eigen::Vector2d truth = *g.project_right(Ll.p[i]);
      se_raw += (pr[i] - truth).squaredNorm();
      se_aligned += (aligned[i] - truth).squaredNorm();
      ++count;
      // And in 3D: triangulating left(t_l) with aligned right vs raw right.
      const Eigen::Vector2d lp = *g.project_left(Ll.p[i]);
      const auto good = vision::triangulate(g, vision::TriangulationMethod::Midpoint, {lp, aligned[i]});
      REQUIRE(good);
      CHECK((good->position - Ll.p[i]).norm() < 0.0015);
    }
  }
  const double raw = std::sqrt(se_raw / count), al = std::sqrt(se_aligned / count);
  MESSAGE("right-camera offset 14 ms: " << raw << " px raw, " << al << " px after alignment");
  CHECK(raw > 2.0);
  CHECK(al < 0.05 * raw);
}

TEST_CASE("blob tracker: no association across a gap or beyond the gate") {
  stereo_matcher::BlobTracker tr({.gate_px = 10, .max_interval_s = 0.1});
  tr.update(0.0, {{100, 100}, {200, 100}});
  tr.update(0.033, {{103, 100}, {260, 100}});
  CHECK(tr.tracked()[0]);
  CHECK_FALSE(tr.tracked()[1]);  // moved 60 px: a different spot
  CHECK(tr.velocities()[0].x() == doctest::Approx(3 / 0.033));
  tr.update(0.5, {{104, 100}});
  CHECK_FALSE(tr.tracked()[0]);  // 0.47 s gap
  CHECK(tr.at(0.6)[0] == Eigen::Vector2d(104, 100));
}

TEST_CASE("later camera: an untracked blob that may have moved more than max_untracked_shift_px is not matched") {
  stereo_matcher::BlobTracker later;
  later.update(0.0, {{100, 100}});
  later.update(1.0 / 30, {{103, 100}, {300, 200}});  // blob 0 tracked, blob 1 new
  REQUIRE(later.tracked() == std::vector<bool>{true, false});
  const double t = 1.0 / 30;
  // 300 px/s over 1 ms: the new blob may have moved 0.3 px ≤ 0.5 px — both kept.
  CHECK(stereo_matcher::matchable_later_blobs(later, 2, t - 0.001, 300, 0.5) == std::vector<int>{0, 1});
  // Over 10 ms it may have moved 3 px > 0.5 px — only the tracked blob is kept.
  CHECK(stereo_matcher::matchable_later_blobs(later, 2, t - 0.010, 300, 0.5) == std::vector<int>{0});
  // Around the limit: 300 px/s · 5 ms = 1.5 px, kept with 1.51 px allowed, dropped with 1.49 px.
  CHECK(stereo_matcher::matchable_later_blobs(later, 2, t - 0.005, 300, 1.51) == std::vector<int>{0, 1});
  CHECK(stereo_matcher::matchable_later_blobs(later, 2, t - 0.005, 300, 1.49) == std::vector<int>{0});
  // Same instant: nothing moved. Blobs beyond the tracker's frame count as tracked (no variance).
  CHECK(stereo_matcher::matchable_later_blobs(later, 3, t, 300, 0.0) == std::vector<int>{0, 1, 2});
  // First frame of a camera: every blob untracked.
  stereo_matcher::BlobTracker fresh;
  fresh.update(0.0, {{10, 10}, {20, 20}});
  CHECK(stereo_matcher::matchable_later_blobs(fresh, 2, -0.014, 300, 0.5).empty());
  CHECK(stereo_matcher::matchable_later_blobs(fresh, 2, -0.014, 30, 0.5) == std::vector<int>{0, 1});  // 0.42 px
}

namespace {
// A frame of the pen's four LEDs seen by one camera of the parallel rig at exposure mid-point t_ns.
stereo_matcher::BlobFrame frame_of(const vision::StereoRig& g, bool left, const PenLeds& L, std::uint64_t k,
                                   std::int64_t t_ns) {
  stereo_matcher::BlobFrame f{k, t_ns, t_ns, {}};
  for (const auto& p : L.p)
    f.blobs.push_back({left ? *g.project_left(p) : *g.project_right(p), Eigen::Matrix2d::Identity() * 0.01});
  return f;
}
}  // namespace

TEST_CASE("stereo matcher stage: Params{} are the node's defaults, pairing policy, prior sources") {
  std::vector<std::string> names;
  stereo_matcher::Params defaults;
  defaults.visit([&](const char* n, auto&, const char* doc) {
    names.emplace_back(n);
    CHECK(std::string(doc).size() > 10);
  });
  CHECK(names.size() == 16);
  CHECK(names.front() == "calibration");
  CHECK(names.back() == "world_up");
  CHECK(defaults.match.max_epipolar_px == 2.0);
  CHECK(defaults.world_up == Eigen::Vector3d(0, -1, 0));

  const auto g = minoru();
  stereo_matcher::StereoMatcher m(g, defaults);
  const PenLeds L = pen_at({0.0, 0.05, 0.6}, {0.2, -1.0, 0.3});
  const std::int64_t t0 = 5'000'000'000, period = 33'333'333, offset = 10'000'000;  // right 10 ms later
  // The first left frame waits; the right one 1 ms later completes the pair (no period known yet:
  // 20 ms allowed). Its blobs have no tracks yet, but 300 px/s · 1 ms = 0.3 px ≤ 0.5 px: matched.
  CHECK_FALSE(m.add_frame(stereo_matcher::Side::Left, frame_of(g, true, L, 0, t0)));
  auto r = m.add_frame(stereo_matcher::Side::Right, frame_of(g, false, L, 0, t0 + 1'000'000));
  REQUIRE(r);
  CHECK(r->t_ref_ns == t0);
  CHECK(r->time_offset_s == doctest::Approx(0.001));
  CHECK(r->source_ns == t0);
  CHECK(r->prior_source == stereo_matcher::PriorSource::Default);  // no pose, no IMU: LEDs above the tip
  REQUIRE(r->prior);
  CHECK(r->prior->direction == Eigen::Vector3d(0, -1, 0));
  CHECK(r->unaligned == 4);  // the right camera's first frame: no tracks yet
  CHECK(r->dropped == 0);
  for (int i = 0; i < 4; ++i)
    CHECK(std::count_if(r->matches.begin(), r->matches.end(),
                        [&](const auto& x) { return x.left == i && x.right == i; }) == 1);
  // The same two frames through the building blocks give the same matches.
  stereo_matcher::StereoMatcher blocks(g, defaults, t0);
  const auto fl = frame_of(g, true, L, 0, t0), fr = frame_of(g, false, L, 0, t0 + 1'000'000);
  blocks.track(stereo_matcher::Side::Left, fl);
  blocks.track(stereo_matcher::Side::Right, fr);
  const auto direct = blocks.match_pair(fl, fr, r->prior, r->prior_source);
  REQUIRE(direct.matches.size() == r->matches.size());
  for (std::size_t i = 0; i < direct.matches.size(); ++i) {
    CHECK(direct.matches[i].left == r->matches[i].left);
    CHECK(direct.matches[i].right == r->matches[i].right);
    CHECK(direct.matches[i].cost == doctest::Approx(r->matches[i].cost));
  }

  // Second frame: the left period is measured; a right frame 25 ms late (> 0.55 periods) leaves the
  // left frame unpaired ...
  CHECK_FALSE(m.add_frame(stereo_matcher::Side::Left, frame_of(g, true, L, 1, t0 + period)));
  CHECK_FALSE(m.add_frame(stereo_matcher::Side::Right, frame_of(g, false, L, 1, t0 + period + 25'000'000)));
  CHECK(m.unpaired() == 1);
  // ... and pairs with the next left frame, 8 ms after it: the right camera is the earlier one now.
  r = m.add_frame(stereo_matcher::Side::Left, frame_of(g, true, L, 2, t0 + 2 * period));
  REQUIRE(r);
  CHECK(r->left_index == 2);
  CHECK(r->right_index == 1);
  CHECK(r->t_ref_ns == t0 + period + 25'000'000);
  CHECK(r->unaligned == 0);  // the left blobs are tracked: moved back to the right exposure
  // A left frame superseded before a right frame came counts too.
  CHECK_FALSE(m.add_frame(stereo_matcher::Side::Left, frame_of(g, true, L, 3, t0 + 3 * period)));
  CHECK_FALSE(m.add_frame(stereo_matcher::Side::Left, frame_of(g, true, L, 4, t0 + 4 * period)));
  CHECK(m.unpaired() == 2);
  r = m.add_frame(stereo_matcher::Side::Right, frame_of(g, false, L, 4, t0 + 4 * period + offset));
  REQUIRE(r);
  CHECK(r->left_index == 4);
  CHECK(r->unaligned == 0);
  CHECK(r->matches.size() >= 4);
  // A blob appearing in the later camera 10 ms after the earlier exposure may have moved 3 px: dropped.
  auto f5 = frame_of(g, false, L, 5, t0 + 5 * period + offset);
  f5.blobs.push_back({{100, 400}, Eigen::Matrix2d::Identity() * 0.01});
  CHECK_FALSE(m.add_frame(stereo_matcher::Side::Left, frame_of(g, true, L, 5, t0 + 5 * period)));
  r = m.add_frame(stereo_matcher::Side::Right, f5);
  REQUIRE(r);
  CHECK(r->unaligned == 1);
  CHECK(r->dropped == 1);

  // Priors: the fuser's pose while recent, else the IMU pitch (sign), else none without the default.
  stereo_matcher::PriorSource src;
  m.set_pose({0, 1, 0}, {0, 0, 0.7}, t0);
  CHECK(m.prior(t0 + 200'000'000, src)->direction == Eigen::Vector3d(0, 1, 0));
  CHECK(src == stereo_matcher::PriorSource::Pose);
  m.set_imu_pitch(-0.5, t0 + 500'000'000);
  CHECK(m.prior(t0 + 600'000'000, src)->direction == Eigen::Vector3d(0, 1, 0));  // pitch < 0: LEDs below
  CHECK(src == stereo_matcher::PriorSource::Imu);
  m.set_imu_pitch(0.05, t0 + 600'000'000);  // nearly level: the pitch says nothing
  CHECK(m.prior(t0 + 600'000'000, src)->direction == Eigen::Vector3d(0, -1, 0));
  CHECK(src == stereo_matcher::PriorSource::Default);
  stereo_matcher::Params no_default = defaults;
  no_default.default_prior_up = false;
  CHECK_FALSE(stereo_matcher::StereoMatcher(g, no_default).prior(t0, src));
  CHECK(src == stereo_matcher::PriorSource::None);

  stereo_matcher::Params bad = defaults;
  bad.world_up.setZero();
  CHECK_THROWS_WITH_AS(stereo_matcher::StereoMatcher(g, bad), doctest::Contains("world_up must not be zero"),
                       std::invalid_argument);
  bad = defaults;
  bad.max_pair_offset = -1;
  CHECK_THROWS_WITH_AS(stereo_matcher::StereoMatcher(g, bad), doctest::Contains("max_pair_offset"),
                       std::invalid_argument);
}

TEST_CASE("push pairs in exposure order: the same pairs, tracks and priors however the two cameras interleave") {
  const auto g = minoru();
  const stereo_matcher::Params p;
  const std::int64_t t0 = 7'000'000'000, period = 33'333'333, offset = 10'000'000;
  constexpr int kFrames = 40;
  // A moving pen, the right camera exposed 10 ms after the left; frame 17 of the right camera lost.
  std::vector<std::pair<stereo_matcher::Side, stereo_matcher::BlobFrame>> left, right;
  for (int k = 0; k < kFrames; ++k) {
    const std::int64_t tl = t0 + k * period, tr = tl + offset;
    auto pen = [&](std::int64_t t) {
      const double s = static_cast<double>(t - t0) * 1e-9;
      return pen_at({0.08 * std::sin(2.0 * s), 0.05 - 0.1 * s, 0.6}, {0.2, -1.0, 0.3});
    };
    left.push_back({stereo_matcher::Side::Left, frame_of(g, true, pen(tl), k, tl)});
    if (k != 17) right.push_back({stereo_matcher::Side::Right, frame_of(g, false, pen(tr), k, tr)});
  }
  auto imu_pitch = [&](stereo_matcher::StereoMatcher& m, std::int64_t t) { m.set_imu_pitch(t % 2 ? 0.6 : -0.6, t); };
  // Reference: one frame at a time in exposure order (the order a live run usually delivers).
  std::vector<std::pair<stereo_matcher::Side, stereo_matcher::BlobFrame>> in_order;
  std::merge(left.begin(), left.end(), right.begin(), right.end(), std::back_inserter(in_order),
             [](const auto& a, const auto& b) { return a.second.mid_ns < b.second.mid_ns; });
  auto run = [&](const std::vector<std::pair<stereo_matcher::Side, stereo_matcher::BlobFrame>>& arrivals,
                 std::vector<std::size_t>* immediate) {
    stereo_matcher::StereoMatcher m(g, p);
    std::vector<stereo_matcher::PairResult> out;
    std::int64_t next_imu = t0 - 100'000'000, fed_to = next_imu;
    for (const auto& [side, f] : arrivals) {
      // IMU samples every 5 ms up to the newest frame arrived, pitch sign alternating: only the
      // sample at or before a pair's instant may decide its prior.
      fed_to = std::max(fed_to, f.mid_ns);
      for (; next_imu <= fed_to; next_imu += 5'000'001) imu_pitch(m, next_imu);
      const auto r = m.push(side, f);
      if (immediate) immediate->push_back(r.size());
      out.insert(out.end(), r.begin(), r.end());
    }
    const auto rest = m.drain();
    out.insert(out.end(), rest.begin(), rest.end());
    return out;
  };
  std::vector<std::size_t> per_arrival;
  const auto ref = run(in_order, &per_arrival);
  REQUIRE(ref.size() == kFrames - 1);  // every left frame but the one whose right partner was lost
  // No added wait in exposure order: each pair comes out at the arrival of its right frame — once
  // the left camera's period is known (the first pair waits for the second left frame).
  CHECK(per_arrival[1] == 0);
  CHECK(per_arrival[2] == 1);
  for (std::size_t i = 3; i < in_order.size(); ++i)
    CHECK(per_arrival[i] == (in_order[i].first == stereo_matcher::Side::Right ? 1u : 0u));

  auto same = [&](const std::vector<stereo_matcher::PairResult>& got) {
    REQUIRE(got.size() == ref.size());
    for (std::size_t i = 0; i < ref.size(); ++i) {
      CAPTURE(i);
      CHECK(got[i].left_index == ref[i].left_index);
      CHECK(got[i].right_index == ref[i].right_index);
      CHECK(got[i].t_ref_ns == ref[i].t_ref_ns);
      CHECK(got[i].prior_source == ref[i].prior_source);
      CHECK(got[i].prior->direction == ref[i].prior->direction);
      REQUIRE(got[i].right.size() == ref[i].right.size());
      for (std::size_t b = 0; b < ref[i].right.size(); ++b) CHECK(got[i].right[b].px == ref[i].right[b].px);  // exact
      REQUIRE(got[i].matches.size() == ref[i].matches.size());
      for (std::size_t k = 0; k < ref[i].matches.size(); ++k) CHECK(got[i].matches[k].cost == ref[i].matches[k].cost);
    }
  };
  // The right camera's messages two frames late; the left camera's late instead; random merges that
  // keep each camera's own order.
  for (int shift : {2, -2}) {
    CAPTURE(shift);
    std::vector<std::pair<stereo_matcher::Side, stereo_matcher::BlobFrame>> late;
    const auto& first = shift > 0 ? left : right;
    const auto& second = shift > 0 ? right : left;
    const std::size_t lag = static_cast<std::size_t>(std::abs(shift));
    for (std::size_t i = 0; i < first.size() + lag; ++i) {
      if (i < first.size()) late.push_back(first[i]);
      if (i >= lag && i - lag < second.size()) late.push_back(second[i - lag]);
    }
    for (std::size_t i = first.size() + lag; i - lag < second.size(); ++i) late.push_back(second[i - lag]);
    REQUIRE(late.size() == in_order.size());
    same(run(late, nullptr));
  }
  std::mt19937 rng(17);
  for (int trial = 0; trial < 5; ++trial) {
    std::vector<std::pair<stereo_matcher::Side, stereo_matcher::BlobFrame>> mixed;
    std::size_t a = 0, b = 0;
    while (a < left.size() || b < right.size()) {
      // At most 3 frames (100 ms) ahead of the other camera: within the queue's bound.
      const bool take_left = b == right.size() || (a < left.size() && a < b + 3 && (a + 3 <= b || rng() % 2));
      mixed.push_back(take_left ? left[a++] : right[b++]);
    }
    same(run(mixed, nullptr));
  }
}
