// Synthetic rig: exact pixel-integrated spots, the sensor noise model, frame clock and
// desynchronisation, scene visibility (occluders, emission cone, reflections, lamps), and the
// Wiimote camera emulation (must-show: 4 LEDs → 4 blob reports quantised as the real camera).
#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <set>

#include "fires/vision/synthetic_camera.hpp"
#include "fires/vision/wiimote.hpp"
#include "fires/test/support.hpp"

using namespace fires;
using namespace fires::vision;

namespace {
Rig minoru() { return Rig::load(test::source("config/rigs/minoru-sim.yaml")); }
Rig wiimote() { return Rig::load(test::source("config/rigs/wiimote-sim.yaml")); }

/// A pen lying across the view at depth z (axis mostly +x): all four LEDs visible, well apart.
motion::PenState pen_at(const Eigen::Vector3d& tip, const Eigen::Vector3d& axis = {1, -0.2, 0.1}) {
  motion::PenState s;
  const auto pose = motion::pose_from_axis(tip, axis, 0.0);
  s.tip = pose.tip;
  s.orientation = pose.orientation;
  return s;
}
}  // namespace

TEST_CASE("a rendered spot integrates the Gaussian over each pixel: its centroid and flux are exact") {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(0, 1);
  for (const double sigma : {0.5, 0.6, 1.2, 3.0}) {
    double worst = 0;
    for (int i = 0; i < 50; ++i) {
      const Spot s{{20 + u(rng), 20 + u(rng)}, sigma, 1000};
      std::vector<float> img(48 * 48, 0.f);
      SpotRenderer::accumulate(s, img.data(), 48, 48, 48);
      double sw = 0, sx = 0, sy = 0;
      for (int y = 0; y < 48; ++y)
        for (int x = 0; x < 48; ++x) {
          const double v = img[static_cast<std::size_t>(y * 48 + x)];
          sw += v;
          sx += v * x;
          sy += v * y;
        }
      CHECK(sw == doctest::Approx(1000).epsilon(1e-4));
      worst = std::max(worst, (Eigen::Vector2d(sx / sw, sy / sw) - s.centre).norm());
    }
    CAPTURE(sigma);
    // The only error left is the sampling (aliasing) term of a pixel grid: (√2/π)·e^(−2π²σ²).
    CHECK(worst < 1.5 * M_SQRT2 / M_PI * std::exp(-2 * M_PI * M_PI * sigma * sigma) + 1e-5);
  }
}

TEST_CASE("sensor noise: background, read noise, shot noise, rounding and 8-bit saturation") {
  const Rig rig = minoru();
  SpotRenderer r(640, 480, rig.sensor, 5);
  std::vector<std::uint8_t> img(640 * 480);
  r.render({}, img.data(), 640);
  double s = 0, s2 = 0;
  for (auto v : img) {
    s += v;
    s2 += static_cast<double>(v) * v;
  }
  const double n = static_cast<double>(img.size());
  const double mean = s / n, var = s2 / n - mean * mean;
  CHECK(mean == doctest::Approx(10.0).epsilon(0.002));
  CHECK(var == doctest::Approx(4.0 + 1.0 / 12).epsilon(0.02));  // read noise + rounding
  // Shot noise: a broad flat-topped spot, the variance of its centre pixel over many frames.
  const Spot broad{{320, 240}, 20.0, 2 * M_PI * 400 * 150};  // ≈ 150 DN at the centre
  std::vector<double> vals;
  double expected = 0;
  {
    std::vector<float> sig(640 * 480, 0.f);
    SpotRenderer::accumulate(broad, sig.data(), 640, 480, 640);
    expected = sig[240 * 640 + 320];
  }
  for (int k = 0; k < 400; ++k) {
    r.render({broad}, img.data(), 640);
    for (int dy = -2; dy <= 2; ++dy)
      for (int dx = -2; dx <= 2; ++dx) vals.push_back(img[static_cast<std::size_t>((240 + dy) * 640 + 320 + dx)]);
  }
  double m = 0, v2 = 0;
  for (double v : vals) m += v;
  m /= static_cast<double>(vals.size());
  for (double v : vals) v2 += (v - m) * (v - m);
  v2 /= static_cast<double>(vals.size() - 1);
  CHECK(m == doctest::Approx(10 + expected).epsilon(0.01));
  CHECK(v2 == doctest::Approx(4.0 + 1.0 / 12 + expected / rig.sensor.electrons_per_dn).epsilon(0.1));
  // Saturation: a very bright LED clips at 255 and never wraps.
  r.render({{{100.3, 100.6}, 1.2, 2e5}}, img.data(), 640);
  int saturated = 0;
  for (auto v : img) saturated += v == 255;
  CHECK(saturated >= 9);
  CHECK(img[100 * 640 + 100] == 255);
}

TEST_CASE("frame clock: exposure offsets desynchronise the cameras on the common motion clock") {
  FrameClock c{1'000'000'000, 30, 0.004, 0.3};
  CHECK(c.exposure_start_ns(0) == 1'000'000'000 + 10'000'000);
  CHECK(c.exposure_start_ns(3) == 1'000'000'000 + 110'000'000);
  CHECK(c.latest_complete(1'000'000'000) == -1);
  CHECK(c.latest_complete(c.complete_ns(0) - 1) == -1);
  CHECK(c.latest_complete(c.complete_ns(0)) == 0);
  CHECK(c.latest_complete(c.complete_ns(41) + 5) == 41);
  FrameClock early{0, 100, 0.002, -0.4};
  CHECK(early.first_frame() == 1);
  CHECK(early.exposure_start_ns(1) == 6'000'000);

  const Rig rig = minoru();
  const auto motion = motion::PenMotion::builtin("circle");
  const motion::MotionClock mc{5'000'000'000, 2.0};
  SyntheticCamera left(rig, 0, Scene{}, motion, mc), right(rig, 1, Scene{}, motion, mc);
  const auto fl = left.frame(12), fr = right.frame(12);
  const double period = 1.0 / rig.fps;
  CHECK(fr.exposure_start_ns - fl.exposure_start_ns == std::llround(0.3 * period * 1e9));
  CHECK(fl.state.t == doctest::Approx((12 * period + 0.002) * 2.0));  // time_scale 2
  CHECK(fr.state.t == doctest::Approx(((12 + 0.3) * period + 0.002) * 2.0));
  // Both render from the same motion: at the same instant they agree on the pen.
  const auto s = motion.at(fl.state.t);
  CHECK((fl.state.tip - s.tip).norm() < 1e-12);
  // Ground truth pixels are the camera model's projections of the LED centres.
  for (int i = 0; i < 4; ++i)
    if (fl.views[0].led_pixels[static_cast<std::size_t>(i)])
      CHECK((*fl.views[0].led_pixels[static_cast<std::size_t>(i)] -
             *left.model().project(left.pose().to_camera(fl.state.leds()[static_cast<std::size_t>(i)])))
                .norm() < 1e-12);
}

TEST_CASE("scene: occluders, emission cone, reflections and lamps") {
  const Rig rig = minoru();
  const auto& cam = rig.cameras[0].model;
  const auto& pose = rig.cameras[0].pose;
  const auto state = pen_at({-0.08, 0.0, 0.6});
  const auto leds = state.leds();
  Scene scene;
  auto v = view_scene(cam, pose, rig.spot, scene, state);
  CHECK(v.visible == 0xF);
  CHECK(v.spots.size() == 4);
  // σ ∝ 1/depth, flux ∝ 1/range².
  const double z = pose.to_camera(leds[0]).z();
  CHECK(v.spots[0].spot.sigma == doctest::Approx(1.2 * 0.5 / z));
  CHECK(v.spots[0].spot.flux == doctest::Approx(2000 * 0.25 / leds[0].squaredNorm()));

  // An occluder on the left camera's line of sight to LED 2, near the pen.
  scene.occluders.push_back({leds[1] * 0.9, 0.005});
  v = view_scene(cam, pose, rig.spot, scene, state);
  CHECK(v.visible == 0b1101);
  CHECK_FALSE(v.led_pixels[1]);
  const auto vr = view_scene(rig.cameras[1].model, rig.cameras[1].pose, rig.spot, scene, state);
  CHECK(vr.visible == 0xF);  // the right camera looks past it
  scene.occluders.clear();

  // LEDs shining within 60° of pen +z, which points up (world −y) for a level pen, while the
  // camera sees the pen from the side (−z): none visible.
  scene.emission = {{0, 0, 1}, 60};
  const auto away = pen_at({-0.08, 0, 0.6}, {1, 0, 0});
  CHECK((away.orientation * Eigen::Vector3d::UnitZ() - Eigen::Vector3d(0, -1, 0)).norm() < 1e-9);
  v = view_scene(cam, pose, rig.spot, scene, away);
  CHECK(v.visible == 0);
  scene.emission = {{0, 0, 0}, 90};

  // A mirror below the pen (a table at y = +0.1, normal up = −y) reflects LED 1 only.
  scene.reflections.push_back({{0, 0.1, 0}, {0, -1, 0}, 0.4, {0}});
  scene.lamps.push_back({{0.15, -0.1, 1.2}, 3000, 1.5});
  v = view_scene(cam, pose, rig.spot, scene, state);
  REQUIRE(v.spots.size() == 6);
  const auto& refl = v.spots[4];
  CHECK(refl.source == SpotSource::Reflection);
  CHECK(refl.index == 0);
  const Eigen::Vector3d mirror(leds[0].x(), 0.2 - leds[0].y(), leds[0].z());
  CHECK((refl.world - mirror).norm() < 1e-12);
  CHECK((refl.spot.centre - *cam.project(pose.to_camera(mirror))).norm() < 1e-9);
  CHECK(refl.spot.flux == doctest::Approx(0.4 * 2000 * 0.25 / mirror.squaredNorm()));
  CHECK(v.spots[5].source == SpotSource::Lamp);
  CHECK(v.spots[5].spot.sigma == doctest::Approx(1.5 * 1.2 * 0.5 / 1.2));

  const Scene f = Scene::load(test::source("config/scenes/interference.yaml"));
  CHECK_FALSE(f.lamps.empty());
  CHECK_FALSE(f.reflections.empty());
  CHECK_THROWS_WITH_AS(Scene::parse("lamps:\n  - {flux_dn: 3}\n", "s.yaml"),
                       doctest::Contains("s.yaml:2: needs 'position'"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(Scene::parse("reflections:\n  - {point: [0,0,0], normal: [0,-1,0], leds: [5]}\n", "s.yaml"),
                       doctest::Contains("LED numbers are 1..4"), std::invalid_argument);
}

TEST_CASE("wiimote-sim: 4 LEDs give 4 blob reports quantised like the real camera") {
  const Rig rig = wiimote();
  REQUIRE(rig.is_wiimote());
  const auto& cam = rig.cameras[0].model;
  const auto& pose = rig.cameras[0].pose;
  WiimoteCamera wm(rig, 0, 3);
  CHECK(wm.scale() == 8);
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> ux(-0.2, 0.05), uy(-0.1, 0.1), uz(0.5, 1.0);
  double sq = 0, sq_mm = 0;
  int n = 0, frames = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const auto state = pen_at({ux(rng), uy(rng), uz(rng)});
    const auto view = view_scene(cam, pose, rig.spot, Scene{}, state);
    if (view.visible != 0xF) continue;
    std::vector<Spot> spots;
    for (const auto& s : view.spots) spots.push_back(s.spot);
    const auto reports = wm.observe(spots);
    ++frames;
    REQUIRE(reports.size() == 4);
    std::set<int> slots;
    for (const auto& r : reports) {
      slots.insert(r.slot);
      CHECK(r.x >= 0);
      CHECK(r.x <= 1023);
      CHECK(r.y >= 0);
      CHECK(r.y <= 767);
      CHECK(r.size >= 1);
      CHECK(r.size <= 15);
      // The report is the 1/8-pixel cell of the on-board centroid.
      CHECK(r.x == static_cast<int>(std::floor((r.sensor_centroid.x() + 0.5) * 8)));
      CHECK(r.y == static_cast<int>(std::floor((r.sensor_centroid.y() + 0.5) * 8)));
      // Nearest LED.
      double best = 1e9;
      int bi = 0;
      for (int i = 0; i < 4; ++i) {
        const double d = (Eigen::Vector2d(r.x, r.y) - *view.led_pixels[static_cast<std::size_t>(i)]).norm();
        if (d < best) best = d, bi = i;
      }
      CHECK(best < 8.0);  // within one sensor pixel
      sq += best * best;
      const double depth = pose.to_camera(view.leds[static_cast<std::size_t>(bi)]).z();
      const double mm = best / cam.fx * depth * 1000;
      sq_mm += mm * mm;
      ++n;
    }
    CHECK(slots.size() == 4);
  }
  REQUIRE(frames > 100);
  std::printf(
      "wiimote-sim: %d reports in %d frames, error vs truth RMS %.2f report px (%.2f sensor px), %.2f mm lateral at "
      "0.5-1 m\n",
      n, frames, std::sqrt(sq / n), std::sqrt(sq / n) / 8, std::sqrt(sq_mm / n));

  // Slots: a blob keeps its slot when another one disappears; a fifth source is not reported.
  WiimoteCamera w2(rig, 0, 4);
  const auto state = pen_at({-0.1, 0, 0.7});
  auto view = view_scene(cam, pose, rig.spot, Scene{}, state);
  std::vector<Spot> spots;
  for (const auto& s : view.spots) spots.push_back(s.spot);
  const auto first = w2.observe(spots);
  REQUIRE(first.size() == 4);
  std::vector<Spot> three = {spots[0], spots[2], spots[3]};
  const auto second = w2.observe(three);
  REQUIRE(second.size() == 3);
  std::set<int> remaining;
  for (const auto& r : second) remaining.insert(r.slot);
  int lost_slot = -1;
  for (const auto& r : first)
    if (std::abs(r.x - spots[1].centre.x()) < 8 && std::abs(r.y - spots[1].centre.y()) < 8) lost_slot = r.slot;
  REQUIRE(lost_slot >= 0);
  CHECK_FALSE(remaining.count(lost_slot));
  auto five = spots;
  five.push_back({{900, 600}, 2.7, 400});
  CHECK(w2.observe(five).size() == 4);
  // Moving an LED by less than 1/8 sensor px mostly leaves its report unchanged: reports move in steps.
  WiimoteCamera w3(rig, 0, 5);
  std::set<int> xs;
  for (int i = 0; i < 40; ++i) {
    const auto r = w3.observe({{{500.0 + 0.1 * i, 300.0}, 5.0, 600}}, false);
    REQUIRE(r.size() == 1);
    xs.insert(r[0].x);
  }
  CHECK(xs.size() >= 2);
  CHECK(xs.size() <= 8);
}
