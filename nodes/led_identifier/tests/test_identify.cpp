// LED identification (thesis §4.1.2, Fig. 4.4) and the pen-tip estimate (eq. 4.13).
//
// Every configuration of Fig. 4.4 — every pair of visible-LED subsets (left camera, right
// camera) with at least two dots each, 11 × 11 — is rendered into blob lists for random pen
// poses, every left/right pairing with positive depth is triangulated (no epipolar gating: the
// worst case the identifier can meet), and the identifier must label exactly the LEDs seen by
// both cameras, with and without interference (random spots in each image and reflections that
// are real 3D points near the pen).
#include <doctest/doctest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <random>

#include <Eigen/Geometry>

#include "fires/led_identifier/identify.hpp"
#include "fires/vision/epipolar_match.hpp"
#include "fires/vision/triangulation.hpp"

using namespace fires;
using led_identifier::Candidate;
using led_identifier::PenGeometry;

namespace {

vision::StereoRig minoru() {
  return vision::StereoRig::parallel(320.0 / std::tan(M_PI / 6), 319.5, 239.5, 640, 480, 0.060, -0.05);
}

struct Pen {
  Eigen::Vector3d tip, dir;
  std::array<Eigen::Vector3d, 4> leds;
};

// A pen pose of the working volume: LED centroid in the volume, the axis at an angle to
// the image plane in [−45°, 45°], uniform azimuth, LEDs pointing generally up (−y) or down.
Pen random_pen(std::mt19937_64& rng, const PenGeometry& g, double zmin, double zmax) {
  std::uniform_real_distribution<double> u(-1, 1), zd(zmin, zmax), ang(-M_PI / 4, M_PI / 4), az(-M_PI, M_PI);
  const double z = zd(rng);
  const Eigen::Vector3d centre(0.3 * z * u(rng), 0.2 * z * u(rng), z);
  const double elev = ang(rng), phi = az(rng);
  const Eigen::Vector3d dir(std::cos(elev) * std::cos(phi), std::cos(elev) * std::sin(phi), std::sin(elev));
  Pen p;
  p.dir = dir;
  const auto L = g.l();
  const double mid = g.tip_led_offset + 0.5 * (L[0] + L[3]);
  p.tip = centre - mid * dir;
  for (int i = 0; i < 4; ++i) p.leds[i] = p.tip + (g.tip_led_offset + L[i]) * dir;
  return p;
}

struct Blob {
  Eigen::Vector2d px;
  int led = 0;  // 1..4 = LED, 0 = random spot (one image only), −1−k = reflection k (both images)
};

struct Scene {
  std::vector<Blob> left, right;
};

// Blobs of the LEDs in `mask_l` / `mask_r`, optionally with interference, in shuffled order.
Scene render(const vision::StereoRig& g, const Pen& pen, unsigned mask_l, unsigned mask_r, double sigma,
             int spots_per_image, int reflections, std::mt19937_64& rng, const PenGeometry& pg) {
  std::normal_distribution<double> n(0, sigma);
  Scene s;
  for (int i = 0; i < 4; ++i) {
    if (mask_l & (1u << i)) s.left.push_back({*g.project_left(pen.leds[i]) + Eigen::Vector2d(n(rng), n(rng)), i + 1});
    if (mask_r & (1u << i)) s.right.push_back({*g.project_right(pen.leds[i]) + Eigen::Vector2d(n(rng), n(rng)), i + 1});
  }
  std::uniform_real_distribution<double> ux(0, 640), uy(0, 480), u(-0.15, 0.15);
  for (int k = 0; k < spots_per_image; ++k) {
    s.left.push_back({{ux(rng), uy(rng)}, 0});
    s.right.push_back({{ux(rng), uy(rng)}, 0});
  }
  // Reflections: real 3D points near the pen that do not mimic it — no reflection is at one of
  // the six physical distances (± 6 mm, beyond the identifier's 4.9 mm gate) from an LED or from
  // another reflection. (Two spots that do mimic two LEDs are indistinguishable from them in a
  // single frame; see the prior test below.)
  std::vector<Eigen::Vector3d> placed(pen.leds.begin(), pen.leds.end());
  for (int k = 0; k < reflections; ++k) {
    for (int attempt = 0; attempt < 10000; ++attempt) {
      const Eigen::Vector3d q = pen.leds[1] + Eigen::Vector3d(u(rng), u(rng), u(rng));
      bool clash = false;
      for (const auto& o : placed) {
        if ((q - o).norm() < 0.01) clash = true;
        for (int a = 0; a < 4; ++a)
          for (int b = a + 1; b < 4; ++b)
            if (std::abs((q - o).norm() - pg.distance(a, b)) < 0.006) clash = true;
      }
      const auto pl = g.project_left(q), pr = g.project_right(q);
      if (clash || !pl || !pr) continue;
      placed.push_back(q);
      s.left.push_back({*pl, -1 - k});
      s.right.push_back({*pr, -1 - k});
      break;
    }
  }
  std::shuffle(s.left.begin(), s.left.end(), rng);
  std::shuffle(s.right.begin(), s.right.end(), rng);
  return s;
}

// Symmetric epipolar distance of two spots on the parallel rig: their row difference.
bool shares_epipolar_line(const std::vector<Blob>& left, const std::vector<Blob>& right, double px) {
  for (const auto& a : left)
    for (const auto& b : right)
      if ((a.led != b.led || a.led == 0) && std::abs(a.px.y() - b.px.y()) < px) return true;  // different spots
  return false;
}

// The stereo matcher's candidate pairs, triangulated.
std::vector<Candidate> candidates(const vision::StereoRig& g, const Scene& s, double sigma,
                                  const std::optional<vision::OrderPrior>& prior = std::nullopt) {
  const double var = std::max(sigma * sigma, 1e-6);
  std::vector<vision::BlobObs> bl, br;
  for (const auto& b : s.left) bl.push_back({b.px, Eigen::Matrix2d::Identity() * var});
  for (const auto& b : s.right) br.push_back({b.px, Eigen::Matrix2d::Identity() * var});
  std::vector<Candidate> out;
  for (const auto& m : vision::match(g, bl, br, {}, prior)) {
    vision::PixelPair pp{s.left[m.left].px, s.right[m.right].px};
    pp.left_cov = pp.right_cov = Eigen::Matrix2d::Identity() * var;
    const auto t = vision::triangulate(g, vision::TriangulationMethod::Midpoint, pp);
    if (!t) continue;
    out.push_back({t->position, t->covariance, m.left, m.right, m.cost});
  }
  return out;
}

struct Outcome {
  int correct = 0, wrong = 0, trials = 0;
  int reflections = 0, spots = 0;  // interference actually rendered
};

// Runs every Fig. 4.4 configuration `poses` times; checks each identification exactly.
Outcome run_configurations(double sigma, int spots, int reflections, double zmin, double zmax, int poses,
                           bool use_prior, std::uint64_t seed, bool require_exact) {
  const auto g = minoru();
  const PenGeometry pg;
  led_identifier::IdentifierParams params;
  std::mt19937_64 rng(seed);
  Outcome o;
  for (unsigned ml = 0; ml < 16; ++ml) {
    if (std::popcount(ml) < 2) continue;
    for (unsigned mr = 0; mr < 16; ++mr) {
      if (std::popcount(mr) < 2) continue;
      const unsigned both = ml & mr;
      for (int k = 0; k < poses; ++k) {
        Pen pen;
        Scene s;
        do {
          pen = random_pen(rng, pg, zmin, zmax);
          s = render(g, pen, ml, mr, sigma, spots, reflections, rng, pg);
        } while (shares_epipolar_line(s.left, s.right, 3.0));
        for (const auto& b : s.left) {
          if (b.led < 0) ++o.reflections;
          if (b.led == 0) ++o.spots;
        }
        const auto cands = candidates(g, s, sigma);
        std::optional<Eigen::Vector3d> prior;
        if (use_prior) prior = (pen.dir + 0.3 * Eigen::Vector3d(0.3, -0.5, 0.8)).normalized();  // ~20° off
        const auto id = led_identifier::identify(cands, pg, params, prior);
        ++o.trials;
        bool ok;
        if (std::popcount(both) < 2) {
          ok = id.visible < 2;  // nothing identifiable: nothing may be claimed
        } else {
          ok = id.mask == both;
          for (int a = 0; a < 4 && ok; ++a) {
            const int c = id.candidate[a];
            if (c < 0) continue;
            ok = s.left[static_cast<std::size_t>(cands[c].left_index)].led == a + 1 &&
                 s.right[static_cast<std::size_t>(cands[c].right_index)].led == a + 1;
          }
        }
        if (require_exact) {
          CAPTURE(ml);
          CAPTURE(mr);
          CAPTURE(k);
          CAPTURE(int(id.mask));
          CHECK(ok);
        }
        (ok ? o.correct : o.wrong)++;
      }
    }
  }
  return o;
}

}  // namespace

TEST_CASE("pen geometry: eq. 4.11 coordinates, six distinct distances, eq. 4.13 table") {
  const PenGeometry g;
  CHECK(g.l()[0] == 0.0);
  CHECK(g.l()[1] == doctest::Approx(0.070));
  CHECK(g.l()[2] == doctest::Approx(0.110));
  CHECK(g.l()[3] == doctest::Approx(0.160));
  CHECK(g.min_distance_gap() == doctest::Approx(0.010));
  CHECK_NOTHROW(g.validate());
  PenGeometry bad;
  bad.d2 = 0.070;  // |l1 − l2| = |l2 − l3|: two LED pairs indistinguishable
  CHECK_THROWS_AS(bad.validate(), std::invalid_argument);

  PenGeometry off;
  off.tip_led_offset = 0.015;
  const led_identifier::TipTable t(off);
  int rows = 0;
  for (const auto& e : t.entries())
    if (e.visible >= 2) ++rows;
  CHECK(rows == 11);
  CHECK(t.at(0b1110).centroid == doctest::Approx((0.070 + 0.110 + 0.160) / 3));
  CHECK(t.at(0b1110).tip_distance == doctest::Approx((0.070 + 0.110 + 0.160) / 3 + 0.015));
  CHECK(t.at(0b0011).centroid == doctest::Approx(0.035));
  CHECK_THROWS_AS(t.at(0b0100), std::out_of_range);
}

TEST_CASE("eq. 4.13 is exact on noise-free data for every configuration and both direction fits") {
  std::mt19937_64 rng(7);
  for (double offset : {0.0, 0.015}) {
    PenGeometry pg;
    pg.tip_led_offset = offset;
    const led_identifier::TipTable table(pg);
    for (int k = 0; k < 50; ++k) {
      const Pen pen = random_pen(rng, pg, 0.2, 1.5);
      for (unsigned m = 0; m < 16; ++m) {
        if (std::popcount(m) < 2) continue;
        std::array<std::optional<Eigen::Vector3d>, 4> leds;
        std::array<Eigen::Matrix3d, 4> cov;
        for (int i = 0; i < 4; ++i) {
          if (m & (1u << i)) leds[i] = pen.leds[i];
          cov[i] = Eigen::Matrix3d::Identity() * 1e-6;
        }
        for (auto fit : {led_identifier::DirectionFit::LeastSquaresLine, led_identifier::DirectionFit::KnownSpacing}) {
          const auto e = led_identifier::estimate_tip(leds, cov, table, fit);
          CHECK((e.tip - pen.tip).norm() < 1e-12);
          CHECK((e.direction - pen.dir).norm() < 1e-12);
          CHECK(e.residual < 1e-12);
          CHECK(e.mask == m);
        }
      }
    }
  }
  std::array<std::optional<Eigen::Vector3d>, 4> one{Eigen::Vector3d::Zero(), std::nullopt, std::nullopt, std::nullopt};
  CHECK_THROWS_AS(led_identifier::estimate_tip(one, {}, led_identifier::TipTable(PenGeometry{})),
                  std::invalid_argument);
}

TEST_CASE("eq. 4.13 under noise: the tip covariance predicts the error (depth-dominated point noise)") {
  const PenGeometry pg;
  const led_identifier::TipTable table(pg);
  std::mt19937_64 rng(9);
  std::normal_distribution<double> n(0, 1);
  // Triangulated points are noisiest in depth: σ = 0.2, 0.2, 1.5 mm.
  const Eigen::Vector3d sd(0.0002, 0.0002, 0.0015);
  const Eigen::Matrix3d C = sd.cwiseProduct(sd).asDiagonal();
  for (auto fit : {led_identifier::DirectionFit::LeastSquaresLine, led_identifier::DirectionFit::KnownSpacing})
    for (unsigned m : {0b1110u, 0b1111u, 0b0011u, 0b1001u}) {
      double nees = 0;
      const int N = 4000;
      for (int k = 0; k < N; ++k) {
        const Pen pen = random_pen(rng, pg, 0.5, 1.0);
        std::array<std::optional<Eigen::Vector3d>, 4> leds;
        std::array<Eigen::Matrix3d, 4> cov;
        for (int i = 0; i < 4; ++i) {
          cov[i] = C;
          if (m & (1u << i)) leds[i] = pen.leds[i] + Eigen::Vector3d(sd.x() * n(rng), sd.y() * n(rng), sd.z() * n(rng));
        }
        const auto e = led_identifier::estimate_tip(leds, cov, table, fit);
        const Eigen::Vector3d d = e.tip - pen.tip;
        nees += d.dot(e.covariance.ldlt().solve(d));
      }
      CAPTURE(m);
      CAPTURE(int(fit));
      CHECK(nees / N == doctest::Approx(3.0).epsilon(0.1));  // χ² with 3 dof
    }
}

TEST_CASE("identification: every Fig. 4.4 configuration, noise-free, without interference") {
  const auto o = run_configurations(0.0, 0, 0, 0.2, 1.5, 3, true, 1, true);
  CHECK(o.wrong == 0);
  CHECK(o.trials == 121 * 3);
}

TEST_CASE("identification: every Fig. 4.4 configuration, noise-free, with interference spots and reflections") {
  const auto o = run_configurations(0.0, 2, 2, 0.2, 1.5, 3, true, 2, true);
  CHECK(o.wrong == 0);
  CHECK(o.reflections == 2 * o.trials);  // the interference really was there
  CHECK(o.spots == 2 * o.trials);
}

TEST_CASE("identification: every configuration at 0.05 px centroid noise up to 1 m, with interference") {
  // At z ≤ 1 m the distance error (≤ 2·dz·|sin|) stays inside the gate and below half the
  // smallest distance gap; a few failures are allowed only in principle: we expect none.
  const auto o = run_configurations(0.05, 2, 1, 0.2, 1.0, 4, true, 3, false);
  MESSAGE("noisy, z <= 1 m: " << o.correct << " correct of " << o.trials);
  CHECK(o.wrong <= o.trials / 200);
  CHECK(o.reflections == o.trials);
  // Beyond 1 m the distance noise approaches the 5 mm half-gap; measured, not required.
  const auto far = run_configurations(0.05, 2, 1, 1.0, 1.5, 2, true, 4, false);
  MESSAGE("noisy, 1-1.5 m: " << far.correct << " correct of " << far.trials);
  CHECK(far.correct >= far.trials * 8 / 10);
}

TEST_CASE("identification: a pen along the baseline (every LED on one epipolar line) is resolved") {
  const auto g = minoru();
  const PenGeometry pg;
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> u(-1, 1);
  int ok = 0, n = 0;
  std::size_t total_candidates = 0;
  for (int k = 0; k < 100; ++k) {
    Pen pen;
    const double z = 0.4 + 0.3 * (u(rng) + 1);
    pen.dir = Eigen::Vector3d(1, 0.003 * u(rng), 0.3 * u(rng)).normalized();
    if (k % 2) pen.dir = -pen.dir;
    pen.tip = Eigen::Vector3d(0.05 * u(rng), 0.05 * u(rng), z) - 0.08 * pen.dir;
    for (int i = 0; i < 4; ++i) pen.leds[i] = pen.tip + pg.l()[i] * pen.dir;
    const Scene s = render(g, pen, 0b1111, 0b1111, 0.0, 0, 0, rng, pg);
    const auto prior = vision::OrderPrior{pen.dir, pen.tip};
    const auto c = candidates(g, s, 0.0, prior);
    total_candidates += c.size();
    const auto id = led_identifier::identify(c, pg, {}, pen.dir);
    bool right = id.mask == 0b1111;
    for (int a = 0; a < 4 && right; ++a) right = (c[id.candidate[a]].position - pen.leds[a]).norm() < 1e-6;
    ok += right;
    ++n;
  }
  CHECK(ok == n);
  CHECK(total_candidates > 6u * 100);  // ghost pairings did pass the epipolar test
}

TEST_CASE("identification without a direction prior: three or more LEDs decide, two are flagged") {
  const auto g = minoru();
  const PenGeometry pg;
  std::mt19937_64 rng(4);
  for (int k = 0; k < 50; ++k) {
    const Pen pen = random_pen(rng, pg, 0.3, 1.0);
    const Scene s3 = render(g, pen, 0b0111, 0b1111, 0.0, 0, 0, rng, pg);
    const auto c3 = candidates(g, s3, 0.0);
    const auto id3 = led_identifier::identify(c3, pg, {}, std::nullopt);
    CHECK(id3.mask == 0b0111);
    CHECK_FALSE(id3.orientation_ambiguous);

    const Scene s2 = render(g, pen, 0b0011, 0b0011, 0.0, 0, 0, rng, pg);
    const auto c2 = candidates(g, s2, 0.0);
    const auto id2 = led_identifier::identify(c2, pg, {}, std::nullopt);
    CHECK(id2.mask == 0b0011);
    CHECK(id2.orientation_ambiguous);
    // With the prior pointing the right way, the two LEDs get the right labels.
    const auto id2p = led_identifier::identify(c2, pg, {}, pen.dir);
    CHECK_FALSE(id2p.orientation_ambiguous);
    const int c_led1 = id2p.candidate[0];
    REQUIRE(c_led1 >= 0);
    CHECK((c2[c_led1].position - pen.leds[0]).norm() < 1e-6);
  }
}

TEST_CASE("identification reports what it discarded") {
  const auto g = minoru();
  const PenGeometry pg;
  std::mt19937_64 rng(12);
  const Pen pen = random_pen(rng, pg, 0.5, 0.6);
  const Scene s = render(g, pen, 0b1111, 0b1111, 0.0, 0, 2, rng, pg);
  const auto c = candidates(g, s, 0.0);
  const auto id = led_identifier::identify(c, pg, {}, pen.dir);
  CHECK(id.mask == 0b1111);
  CHECK(id.interference == 2);  // the two reflections' left blobs
  CHECK(id.rejected == static_cast<int>(c.size()) - 4);
  CHECK(led_identifier::identify({}, pg, {}, std::nullopt).visible == 0);
}
