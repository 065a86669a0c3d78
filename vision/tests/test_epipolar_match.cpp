// Epipolar matching (thesis §4): gating with the blob covariances, ordering along the pen, 0–4
// blobs per camera plus interference.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include <Eigen/Geometry>

#include "fires/vision/epipolar_match.hpp"
#include "fires/vision/triangulation.hpp"
#include "rigs.hpp"

using namespace fires;
using vision::BlobObs;

using vision::test_rigs::minoru;
using vision::test_rigs::pen_at;
using vision::test_rigs::PenLeds;

TEST_CASE("matcher: true pairs pass with their epipolar chi2, far pairs and bad depths are rejected") {
  const auto g = minoru();
  std::mt19937_64 rng(1);
  std::normal_distribution<double> n(0, 0.1);
  vision::MatcherParams mp;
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
    const auto m = vision::match(g, bl, br, mp);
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
      const auto m = vision::match(g, bl, br, {});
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
    const vision::OrderPrior prior{(L.dir + std::tan(15 * M_PI / 180) * off).normalized(),
                                   L.p[0] + Eigen::Vector3d(0.02, 0, 0)};
    const auto m = vision::match(g, bl, br, {}, prior);
    for (const auto& x : m)
      if (x.left == x.right) {
        CHECK(x.order_left == perm[static_cast<std::size_t>(x.left)]);  // rank = LED index
        CHECK(x.order_right == x.order_left);
      }
  }
  CHECK(vision::rank_along({{3, 0}, {1, 0}, {2, 0}}, {1, 0}) == std::vector<int>{2, 0, 1});
}
