// Must-show: synthetic rig blob centroids vs projected ground truth (RMS ≤ 0.05 px, 99th
// percentile reported) at the default noise of config/rigs/minoru-sim.yaml for LEDs at 0.5–1 m;
// interference spots ≥ 3 px from an LED come out as extra blobs, not merged.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "fires/motion/motion.hpp"
#include "fires/vision/blob_detector.hpp"
#include "fires/vision/rig.hpp"
#include "fires/vision/spot_renderer.hpp"
#include "fires/vision/synthetic_camera.hpp"
#include "fires/test/support.hpp"

using namespace fires;
using namespace fires::vision;

namespace {

struct Stats {
  std::vector<double> err;  // |centroid − truth|, px
  std::vector<double> ex, ey;
  int missed = 0, extra = 0;
  double rms() const {
    double s = 0;
    for (double e : err) s += e * e;
    return std::sqrt(s / std::max<std::size_t>(1, err.size()));
  }
  double percentile(double q) const {
    auto v = err;
    std::sort(v.begin(), v.end());
    return v.empty() ? 0 : v[std::min(v.size() - 1, static_cast<std::size_t>(q * v.size()))];
  }
};

/// Random poses with the tip 0.5–0.84 m deep and the pen across the view, so every LED lies at
/// 0.5–1 m and LEDs are ≥ ~20 px apart.
motion::PenMotion random_motion(int poses, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ux(-0.12, 0.02), uy(-0.08, 0.08), uz(0.5, 0.84), ua(-0.5, 0.5);
  auto pose = [&] {
    const Eigen::Vector3d tip(ux(rng), uy(rng), uz(rng));
    const Eigen::Vector3d axis(1.0, ua(rng), ua(rng));
    return motion::pose_from_axis(tip, axis, ua(rng));
  };
  motion::MotionBuilder b(pose());
  for (int i = 0; i < poses; ++i) b.move_to(pose(), 0.2);
  return b.build();
}

}  // namespace

TEST_CASE("minoru-sim: blob centroids match the projected LED centres (RMS ≤ 0.05 px at 0.5–1 m)") {
  const Rig rig = Rig::load(test::source("config/rigs/minoru-sim.yaml"));
  const auto motion = random_motion(40, 7);
  BlobDetector det(BlobDetectorParams{.electrons_per_dn = rig.sensor.electrons_per_dn});
  Stats all, near, far;
  double cov_ratio_sum = 0;
  int cov_n = 0, frames = 0;
  for (std::size_t cam = 0; cam < 2; ++cam) {
    SyntheticCamera sc(rig, cam, Scene{}, motion, {0, 1.0});
    std::vector<std::uint8_t> img(640 * 480);
    const auto last = static_cast<std::uint64_t>(motion.duration() * rig.fps);
    for (std::uint64_t k = 0; k < last; ++k) {
      const auto f = sc.render(k, img.data(), 640);
      const auto d = det.detect(img.data(), 640, 480, 640);
      ++frames;
      const auto& view = f.views[cam];
      int matched = 0;
      for (int i = 0; i < 4; ++i) {
        const auto& truth = view.led_pixels[static_cast<std::size_t>(i)];
        if (!truth) continue;
        // Keep LEDs fully inside the image (a clipped spot has a clipped centroid).
        if (!sc.model().in_image(*truth, 6)) continue;
        const double depth = sc.pose().to_camera(view.leds[static_cast<std::size_t>(i)]).z();
        REQUIRE(depth > 0.45);
        REQUIRE(depth < 1.05);
        const DetectedBlob* best = nullptr;
        for (const auto& b : d.blobs)
          if (!best || (b.centroid - *truth).norm() < (best->centroid - *truth).norm()) best = &b;
        if (!best || (best->centroid - *truth).norm() > 1.5) {
          ++all.missed;
          continue;
        }
        ++matched;
        const Eigen::Vector2d e = best->centroid - *truth;
        for (Stats* s : {&all, depth < 0.75 ? &near : &far}) {
          s->err.push_back(e.norm());
          s->ex.push_back(e.x());
          s->ey.push_back(e.y());
        }
        cov_ratio_sum += e.squaredNorm() / best->covariance.trace();
        ++cov_n;
      }
      int visible = 0;
      for (const auto& p : view.led_pixels) visible += p.has_value();
      all.extra += std::max(0, static_cast<int>(d.blobs.size()) - visible);
    }
  }
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < all.ex.size(); ++i) {
    mx += all.ex[i];
    my += all.ey[i];
  }
  mx /= static_cast<double>(all.ex.size());
  my /= static_cast<double>(all.ey.size());
  std::printf("blob accuracy (minoru-sim, default noise): %zu LED centroids in %d frames\n", all.err.size(), frames);
  std::printf("  all 0.5-1 m : RMS %.4f px  p99 %.4f px  max %.4f px  bias (%.4f, %.4f) px\n", all.rms(),
              all.percentile(0.99), all.percentile(1.0), mx, my);
  std::printf("  0.50-0.75 m : RMS %.4f px  p99 %.4f px  (n=%zu)\n", near.rms(), near.percentile(0.99),
              near.err.size());
  std::printf("  0.75-1.00 m : RMS %.4f px  p99 %.4f px  (n=%zu)\n", far.rms(), far.percentile(0.99), far.err.size());
  std::printf("  missed %d, extra blobs %d, mean(err²)/trace(reported cov) = %.2f\n", all.missed, all.extra,
              cov_ratio_sum / cov_n);
  REQUIRE(all.err.size() > 1500);
  CHECK(all.missed == 0);
  CHECK(all.extra == 0);
  CHECK(all.rms() <= 0.05);
  CHECK(near.rms() <= 0.05);
  CHECK(far.rms() <= 0.05);
  CHECK(std::abs(mx) < 0.005);
  CHECK(std::abs(my) < 0.005);
  // The reported covariance describes the scatter (within a factor 1.5).
  CHECK(cov_ratio_sum / cov_n == doctest::Approx(1.0).epsilon(0.5));
}

TEST_CASE("interference spots ≥ 3 px from an LED are extra blobs, not merged") {
  const Rig rig = Rig::load(test::source("config/rigs/minoru-sim.yaml"));
  BlobDetector det(BlobDetectorParams{.electrons_per_dn = rig.sensor.electrons_per_dn});
  SpotRenderer r(640, 480, rig.sensor, 99);
  std::vector<std::uint8_t> img(640 * 480);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u01(0, 1);
  // LED at 0.5 m (σ 1.2 px, the hardest case: widest spot) and at 1 m (σ 0.6 px).
  for (const double depth : {0.5, 1.0}) {
    const double sigma = rig.spot.sigma_at(depth), flux = rig.spot.flux_at(depth);
    for (const double ratio : {1.0, 0.5, 0.3}) {
      for (const double sep : {3.0, 3.5, 4.0, 5.0, 7.0}) {
        int found_two = 0;
        const int trials = 40;
        Stats led_err, other_err;
        for (int t = 0; t < trials; ++t) {
          const Eigen::Vector2d led(200 + 200 * u01(rng), 150 + 150 * u01(rng));
          const double ang = 2 * M_PI * u01(rng);
          const Eigen::Vector2d other = led + sep * Eigen::Vector2d(std::cos(ang), std::sin(ang));
          r.render({{led, sigma, flux}, {other, sigma, flux * ratio}}, img.data(), 640);
          const auto d = det.detect(img.data(), 640, 480, 640);
          if (d.blobs.size() != 2) continue;
          // Brightest first: blobs[0] is the LED unless the pair is equally bright.
          auto a = d.blobs[0].centroid, b = d.blobs[1].centroid;
          if ((a - led).norm() + (b - other).norm() > (b - led).norm() + (a - other).norm()) std::swap(a, b);
          if ((a - led).norm() < 1.0 && (b - other).norm() < 1.0) ++found_two;
          led_err.err.push_back((a - led).norm());
          other_err.err.push_back((b - other).norm());
        }
        std::printf(
            "interference: LED σ %.2f px, spot at %.1f× flux %.1f px away: 2 blobs %d/%d; "
            "error RMS LED %.3f, spot %.3f px (max %.3f, %.3f)\n",
            sigma, ratio, sep, found_two, trials, led_err.rms(), other_err.rms(), led_err.percentile(1),
            other_err.percentile(1));
        CHECK_MESSAGE(found_two == trials, "depth " << depth << " ratio " << ratio << " separation " << sep);
        // The LED keeps a usable centroid next to the interference.
        CHECK_MESSAGE(led_err.rms() < 0.1, "depth " << depth << " ratio " << ratio << " separation " << sep);
      }
    }
  }
}
