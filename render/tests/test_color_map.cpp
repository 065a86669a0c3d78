// The colour map and the range rule of the false-colour modes (color_map.hpp).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "fires/render/color_map.hpp"

using namespace fires::render;

TEST_CASE("the map runs blue, cyan, green, yellow, red and clamps outside [0, 1]") {
  const ColorMap& m = ColorMap::rainbow();
  auto is = [&](double t, std::array<int, 3> rgb) {
    CAPTURE(t);
    CHECK(m.at_8bit(t) == rgb);
  };
  is(0, {0, 0, 255});
  is(0.25, {0, 255, 255});
  is(0.5, {0, 255, 0});
  is(0.75, {255, 255, 0});
  is(1, {255, 0, 0});
  is(-3, {0, 0, 255});
  is(7, {255, 0, 0});
  is(std::numeric_limits<double>::quiet_NaN(), {0, 0, 255});
  is(0.125, {0, 128, 255});
}

TEST_CASE("the shaders' closed form of the map is the map") {
  // renderer.cpp evaluates clamp((4t - 2, min(4t, 4 - 4t), 2 - 4t), 0, 1).
  for (int i = 0; i <= 1000; ++i) {
    const double t = i / 1000.0, x = 4 * t;
    const Color c = ColorMap::rainbow().at(t);
    CHECK(c.r == doctest::Approx(std::clamp(x - 2, 0.0, 1.0)).epsilon(1e-6));
    CHECK(c.g == doctest::Approx(std::clamp(std::min(x, 4 - x), 0.0, 1.0)).epsilon(1e-6));
    CHECK(c.b == doctest::Approx(std::clamp(2 - x, 0.0, 1.0)).epsilon(1e-6));
  }
}

TEST_CASE("robust range: 2nd and 98th percentiles, so one spike does not wash the map out") {
  std::vector<float> v;
  for (int i = 0; i <= 100; ++i) v.push_back(static_cast<float>(i));
  v.push_back(1e6f);
  v.push_back(std::numeric_limits<float>::quiet_NaN());
  const ScalarRange r = robust_range(v);
  CHECK(r.count == 102);
  CHECK_FALSE(r.constant);
  CHECK_FALSE(r.fixed);
  // 102 finite values: q(0.02) at 2.02 between order statistics 2 and 3.
  CHECK(r.lo == doctest::Approx(2.02));
  CHECK(r.hi == doctest::Approx(98.98));
  CHECK(r.fraction(r.lo) == 0);
  CHECK(r.fraction(1e6) == 1);
}

TEST_CASE("a field whose robust span is below 5 % of its magnitude is constant: one colour") {
  // A sphere's H up to discretisation noise (1.5 % spread, like the shared sphere.obj).
  std::vector<float> h;
  for (int i = 0; i < 500; ++i) h.push_back(static_cast<float>(2.84 + 0.044 * (i % 50) / 49.0));
  ScalarRange r = robust_range(h);
  CHECK(r.constant);
  CHECK(r.lo == doctest::Approx(r.median - std::abs(r.median)));
  CHECK(r.hi == doctest::Approx(r.median + std::abs(r.median)));
  for (float x : h) CHECK(std::abs(r.fraction(x) - 0.5) < 0.0125);  // within 1.25 % of the centre
  // Negative constant and zero fields.
  for (float& x : h) x = -x;
  r = robust_range(h);
  CHECK(r.constant);
  CHECK(r.hi == doctest::Approx(0).epsilon(1e-6));
  r = robust_range(std::vector<float>(10, 0.0f));
  CHECK(r.constant);
  CHECK(r.lo == -1);
  CHECK(r.hi == 1);
  r = robust_range({});
  CHECK(r.constant);
  CHECK(r.count == 0);
  // 6 % spread is not constant.
  std::vector<float> wide;
  for (int i = 0; i < 100; ++i) wide.push_back(static_cast<float>(1.0 + 0.06 * i / 99.0));
  CHECK_FALSE(robust_range(wide).constant);
}

TEST_CASE("a fixed range replaces the rule and needs finite MIN < MAX") {
  const ScalarRange r = fixed_range(1, 3);
  CHECK(r.fixed);
  CHECK(r.fraction(2) == 0.5);
  CHECK_THROWS_AS(fixed_range(3, 3), std::invalid_argument);
  CHECK_THROWS_AS(fixed_range(0, std::numeric_limits<double>::infinity()), std::invalid_argument);
}

TEST_CASE("negligible magnitudes count as zero: rounding noise around 0 is one colour, a real spread is not") {
  const std::vector<float> noise{1e-13f, -2e-13f, 3e-14f, 0.0f, -1e-13f, 2e-13f};
  const ScalarRange raw = robust_range(noise);  // without ε the noise spans the whole map
  CHECK(!raw.constant);
  RangeRule rule;
  rule.negligible = 1e-6;
  const ScalarRange r = robust_range(noise, rule);
  CHECK(r.constant);
  CHECK(r.lo == doctest::Approx(-1e-6).epsilon(1e-3));
  CHECK(r.hi == doctest::Approx(1e-6).epsilon(1e-3));
  for (const float v : noise) CHECK(std::abs(r.fraction(v) - 0.5) < 1e-6);
  const ScalarRange spread = robust_range({-1.0f, 0.0f, 1.0f, 2.0f}, rule);
  CHECK(!spread.constant);
  CHECK(spread.lo < -0.9);
}
