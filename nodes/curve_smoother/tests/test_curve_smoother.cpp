// The curve smoother stage: Params{} are the node's defaults; events bracket the poses into
// strokes with the selected tool, a finished stroke comes with its final curve, a too short one
// with the reason it was dropped, the preview follows `preview`, stop() ends the live stroke.
#include <doctest/doctest.h>

#include <string>
#include <vector>

#include "fires/curve_smoother/curve_smoother.hpp"

using namespace fires::curve_smoother;

namespace {
constexpr std::int64_t kMs = 1'000'000;

// A 10 cm line drawn in 1 s at 100 Hz from t0.
void draw_line(CurveSmoother& s, std::int64_t t0, int n = 100, double length = 0.1) {
  for (int i = 0; i <= n; ++i) s.on_pose({t0 + i * 10 * kMs, Eigen::Vector3d(length * i / n, 0.0, 0.6), 1.0, false});
}
}  // namespace

TEST_CASE("curve smoother stage: strokes, tools, dropped strokes, preview, stop") {
  std::vector<std::string> names;
  Params defaults;
  defaults.visit([&](const char* n, auto&, const char* doc) {
    names.emplace_back(n);
    CHECK(std::string(doc).size() > 10);
  });
  CHECK(names.size() == 16);
  CHECK(defaults.smoother.window_s == 0.08);
  CHECK(defaults.preview);

  CurveSmoother s(defaults);
  const std::int64_t t0 = 10'000 * kMs;
  s.on_event(Event::ToolSelected, 4, t0 - 100 * kMs);  // Glue
  s.on_event(Event::StrokeBegin, 0, t0);
  CHECK(s.recorder().drawing());
  bool previewed = false;
  for (int i = 0; i <= 100; ++i)
    previewed = s.on_pose({t0 + i * 10 * kMs, Eigen::Vector3d(0.001 * i, 0.0, 0.6), 1.0, false}) || previewed;
  CHECK(previewed);
  s.on_event(Event::StrokeEnd, 0, t0 + 1000 * kMs);
  s.on_pose({t0 + 1010 * kMs, Eigen::Vector3d(0.101, 0, 0.6), 1.0, false});  // a pose past the end: complete
  auto done = s.flush(t0 + 1010 * kMs);
  REQUIRE(done.size() == 1);
  CHECK(done[0].stroke.tool == 4);
  REQUIRE(done[0].curve);
  CHECK(done[0].curve->length == doctest::Approx(0.1).epsilon(0.05));
  CHECK(done[0].curve->tool == 4);

  // 2 mm is shorter than min_length 5 mm: dropped, with the reason.
  s.on_event(Event::StrokeBegin, 0, t0 + 2000 * kMs);
  draw_line(s, t0 + 2000 * kMs, 10, 0.002);
  s.on_event(Event::StrokeEnd, 0, t0 + 2100 * kMs);
  done = s.flush(t0 + 2100 * kMs + 300 * kMs);  // end_grace 0.25 s passed
  REQUIRE(done.size() == 1);
  CHECK_FALSE(done[0].curve);
  CHECK(done[0].dropped.find("mm long (minimum 5") != std::string::npos);

  // stop() ends the live stroke and finalises it; without `preview` the preview is not published.
  Params quiet = defaults;
  quiet.preview = false;
  CurveSmoother q(quiet);
  q.on_event(Event::StrokeBegin, 0, t0);
  bool any = false;
  for (int i = 0; i <= 100; ++i)
    any = q.on_pose({t0 + i * 10 * kMs, Eigen::Vector3d(0.001 * i, 0.0, 0.6), 1.0, false}) || any;
  CHECK_FALSE(any);
  done = q.stop(t0 + 1000 * kMs);
  REQUIRE(done.size() == 1);
  CHECK(done[0].curve);
  CHECK(done[0].stroke.tool == 1);  // Draw

  Params bad = defaults;
  bad.smoother.min_samples = 1;
  CHECK_THROWS_WITH_AS(CurveSmoother{bad}, doctest::Contains("min_samples"), std::invalid_argument);
}
