// The LED identifier stage: Params{} are the node's defaults, a frame of four exact LED points
// gives a valid pose (eq. 4.13 tip, pitch, confidence), the tracking prior follows the previous
// frame's direction within track_prior, and bad params fail with one sentence.
#include <doctest/doctest.h>

#include <cmath>
#include <string>
#include <vector>

#include "fires/led_identifier/led_identifier.hpp"

using namespace fires::led_identifier;

namespace {
std::vector<Candidate> pen(const Eigen::Vector3d& tip, const Eigen::Vector3d& dir, const PenGeometry& g = {}) {
  std::vector<Candidate> c;
  for (int i = 0; i < 4; ++i)
    c.push_back(
        {tip + g.l()[static_cast<std::size_t>(i)] * dir.normalized(), Eigen::Matrix3d::Identity() * 1e-8, i, i, 0.0});
  return c;
}
}  // namespace

TEST_CASE("LED identifier stage: pose of a frame, tracking prior, parameters") {
  std::vector<std::string> names;
  Params defaults;
  defaults.visit([&](const char* n, auto&, const char* doc) {
    names.emplace_back(n);
    CHECK(std::string(doc).size() > 10);
  });
  CHECK(names == std::vector<std::string>{"d1", "d2", "d3", "tip_led_offset", "abs_tolerance", "sigma_gate",
                                          "max_tolerance", "orientation_penalty", "direction_fit", "track_prior",
                                          "world_up"});

  LedIdentifier id(defaults);
  const Eigen::Vector3d tip(0.02, 0.05, 0.6), dir = Eigen::Vector3d(0.1, -1, 0.2).normalized();
  const Pose p = id.process({1'000'000'000, pen(tip, dir), std::nullopt});
  REQUIRE(p.valid);
  CHECK(p.id.mask == 0b1111);
  CHECK(p.leds.size() == 4);
  CHECK((p.tip.tip - tip).norm() < 1e-9);
  CHECK((p.tip.direction - dir).norm() < 1e-9);
  CHECK(p.pitch == doctest::Approx(std::asin(dir.dot(Eigen::Vector3d(0, -1, 0)))));
  CHECK(p.confidence > 0.5);
  CHECK(p.confidence < 1.0);

  // Two LEDs (1 and 2) do not say which end is the tip: within track_prior the previous frame's
  // direction decides against a wrong prior given with the frame ...
  auto two = pen(tip, dir);
  two.resize(2);
  const Pose q = id.process({1'100'000'000, two, Eigen::Vector3d(-dir)});
  REQUIRE(q.valid);
  CHECK(q.tip.direction.dot(dir) > 0.99);
  // ... and after it the given prior does.
  const Pose r = id.process({2'000'000'000, two, Eigen::Vector3d(-dir)});
  REQUIRE(r.valid);
  CHECK(r.tip.direction.dot(dir) < -0.99);
  // Nothing identifiable: not valid, confidence 0.
  const Pose none = id.process({2'100'000'000, {}, std::nullopt});
  CHECK_FALSE(none.valid);
  CHECK(none.confidence == 0.0);

  Params bad = defaults;
  bad.pen.d2 = bad.pen.d3;  // two equal pairwise distances
  CHECK_THROWS_WITH_AS(LedIdentifier{bad}, doctest::Contains("equal pairwise distances"), std::invalid_argument);
  bad = defaults;
  bad.direction_fit = "spline";
  CHECK_THROWS_AS(LedIdentifier{bad}, std::invalid_argument);
  bad = defaults;
  bad.world_up.setZero();
  CHECK_THROWS_WITH_AS(LedIdentifier{bad}, doctest::Contains("world_up"), std::invalid_argument);
}
