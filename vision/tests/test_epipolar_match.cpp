// Stereo matching (thesis §4): epipolar gating with the blob covariances, ordering along the
// pen, 0–4 blobs per camera plus interference, and camera desynchronisation compensation on the
// blob tracks.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include <Eigen/Geometry>

#include "fires/stereo_matcher/blob_tracker.hpp"
#include "fires/stereo_matcher/match.hpp"
#include "fires/triangulator/triangulate.hpp"

using namespace fires;
using stereo_matcher::BlobObs;

namespace {
triangulator::StereoGeometry minoru() {
  return triangulator::StereoGeometry::parallel(320.0 / std::tan(M_PI / 6), 319.5, 239.5, 640, 480, 0.060, -0.05);
}

struct PenLeds {
  Eigen::Vector3d dir;
  std::array<Eigen::Vector3d, 4> p;
};
PenLeds pen_at(const Eigen::Vector3d& tip, const Eigen::Vector3d& dir) {
  PenLeds L;
  L.dir = dir.normalized();
  const double l[4] = {0, 0.070, 0.110, 0.160};
  for (int i = 0; i < 4; ++i) L.p[i] = tip + l[i] * L.dir;
  return L;
}
}  // namespace

TEST_CASE("matcher: true pairs pass with their epipolar chi2, far pairs and bad depths are rejected") {
  const auto g = minoru();
  std::mt19937_64 rng(1);
  std::normal_distribution<double> n(0, 0.1);
  stereo_matcher::MatcherParams mp;
  mp.sigma_floor_px = 0;  // the test injects exactly the declared noise
  double chi2_sum = 0;
  int true_pairs = 0, found = 0;
  for (int k = 0; k < 300; ++k) {
    std::uniform_real_distribution<double> u(-1, 1);
    const double z = 0.3 + 0.6 * (u(rng) + 1);
    const PenLeds L = pen_at({0.2 * z * u(rng), 0.15 * z * u(rng), z}, {u(rng), -1.0, 0.5 * u(rng)});
    std::vector<BlobObs> bl, br;
    for (const auto& p : L.p) {
      bl.push_back({*g.project_left(p) + Eigen::Vector2d(n(rng), n(rng)), Eigen::Matrix2d::Identity() * 0.01});
      br.push_back({*g.project_right(p) + Eigen::Vector2d(n(rng), n(rng)), Eigen::Matrix2d::Identity() * 0.01});
    }
    const auto m = stereo_matcher::match(g, bl, br, mp);
    for (int i = 0; i < 4; ++i) {
      ++true_pairs;
      const auto it = std::find_if(m.begin(), m.end(), [&](const auto& x) { return x.left == i && x.right == i; });
      if (it == m.end()) continue;
      ++found;
      chi2_sum += it->chi2;
      CHECK(it->depth == doctest::Approx(L.p[i].z()).epsilon(0.05));
    }
    for (const auto& x : m) {
      CHECK(x.epipolar_px <= mp.max_epipolar_px);
      CHECK(x.depth >= mp.min_depth);
      CHECK(x.depth <= mp.max_depth);
    }
  }
  // A 5σ gate keeps virtually every true pair; the normalised distance is χ²(1): mean 1.
  CHECK(found >= true_pairs - 2);
  CHECK(chi2_sum / found == doctest::Approx(1.0).epsilon(0.15));
}

TEST_CASE("matcher: 0-4 blobs per camera plus interference") {
  const auto g = minoru();
  const PenLeds L = pen_at({0.01, 0.05, 0.6}, {0.3, -1.0, -0.2});
  std::vector<BlobObs> all_l, all_r;
  for (const auto& p : L.p) {
    all_l.push_back({*g.project_left(p)});
    all_r.push_back({*g.project_right(p)});
  }
  for (int nl = 0; nl <= 4; ++nl)
    for (int nr = 0; nr <= 4; ++nr) {
      std::vector<BlobObs> bl(all_l.begin(), all_l.begin() + nl), br(all_r.begin(), all_r.begin() + nr);
      // Interference: a spot off every epipolar line in each image, one on LED 1's line but at an
      // impossible depth (negative disparity), one on it at 5 m.
      bl.push_back({{600, 20}});
      br.push_back({{30, 460}});
      if (nl > 0) {
        br.push_back({{all_l[0].px.x() + 40, all_l[0].px.y()}});  // right of the left blob: behind
        br.push_back({{all_l[0].px.x() - 320.0 / std::tan(M_PI / 6) * 0.06 / 5.0, all_l[0].px.y()}});
      }
      const auto m = stereo_matcher::match(g, bl, br, {});
      const int expected = std::min(nl, nr);
      int correct = 0;
      for (const auto& x : m) {
        CHECK(x.left < static_cast<int>(bl.size()));
        CHECK(x.right < static_cast<int>(br.size()));
        if (x.left == x.right && x.left < expected) ++correct;
      }
      CAPTURE(nl);
      CAPTURE(nr);
      CHECK(correct == expected);
      // Only the LED pairs (and ghost pairings among LEDs on shared lines) survive.
      for (const auto& x : m) CHECK((x.left < nl && x.right < nr));
    }
}

TEST_CASE("matcher: ordering along the pen from the direction prior") {
  const auto g = minoru();
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < 100; ++k) {
    const Eigen::Vector3d dir(u(rng), u(rng), 0.4 * u(rng));
    const PenLeds L = pen_at({0.05 * u(rng), 0.05 * u(rng), 0.5 + 0.3 * u(rng)}, dir);
    std::vector<BlobObs> bl, br;
    std::vector<int> perm = {0, 1, 2, 3};
    std::shuffle(perm.begin(), perm.end(), rng);
    for (int i : perm) {
      bl.push_back({*g.project_left(L.p[i])});
      br.push_back({*g.project_right(L.p[i])});
    }
    // Prior 15° off the true direction, anchored 2 cm away from the tip.
    const Eigen::Vector3d off = L.dir.unitOrthogonal();
    const stereo_matcher::OrderPrior prior{(L.dir + std::tan(15 * M_PI / 180) * off).normalized(),
                                           L.p[0] + Eigen::Vector3d(0.02, 0, 0)};
    const auto m = stereo_matcher::match(g, bl, br, {}, prior);
    for (const auto& x : m)
      if (x.left == x.right) {
        CHECK(x.order_left == perm[static_cast<std::size_t>(x.left)]);  // rank = LED index
        CHECK(x.order_right == x.order_left);
      }
  }
  CHECK(stereo_matcher::rank_along({{3, 0}, {1, 0}, {2, 0}}, {1, 0}) == std::vector<int>{2, 0, 1});
}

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
      const auto good = triangulator::triangulate(g, triangulator::Method::Midpoint, {lp, aligned[i]});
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
