// config/sim-tracking.yaml for real: the simulated pen (firmware on a pty + driver) and the two
// synthetic Minoru cameras play one scripted stroke; the whole chain — blob detectors, stereo
// matcher, triangulator, LED identifier, Kalman fuser, curve smoother, recorder — runs as
// separate processes under the launcher. The recorded smoothed curve must lie within 2 mm RMS
// of the true tip path (the scripted motion evaluated while the draw button is held).
#include <doctest/doctest.h>
#include <signal.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "fires/motion/motion.hpp"
#include "fires/runtime/clock.hpp"
#include "fires/test/process.hpp"

using namespace fires;
using namespace fires::launch;
using namespace fires::runtime;
using nlohmann::json;

namespace {

// A stroke at 0.6 m: two straight edges drawn at 8 cm/s after a 2 s hold (the pen streams its IMU
// about 1.2 s after power-on).
const char* kStroke = R"(start: {tip: [0.0, 0.03, 0.6], axis: [0.2, -0.9, -0.4], roll: 0}
segments:
  - hold: 2.0
  - polyline: {points: [[-0.04, 0.03, 0.6], [0.04, 0.03, 0.6], [0.04, -0.03, 0.62]], speed: 0.08, draw: true}
  - hold: 1.0
)";

double segment_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double L2 = ab.squaredNorm();
  const double t = L2 > 0 ? std::clamp((p - a).dot(ab) / L2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

std::vector<json> read_lines(const std::string& path) {
  std::vector<json> out;
  std::ifstream f(path);
  for (std::string line; std::getline(f, line);)
    if (!line.empty()) out.push_back(json::parse(line));
  return out;
}

}  // namespace

TEST_CASE("sim-tracking: a scripted stroke becomes a smoothed curve within 2 mm RMS of the true tip path") {
  test::TempDir tmp;
  const std::string motion = tmp / "stroke.yaml", curves = tmp / "curves.jsonl", tty = tmp / "pen.tty";
  test::write_file(motion, kStroke);
  const auto ns = test::unique_namespace("track");
  std::vector<std::string> argv = {test::bin("fires"), "launch", test::source("config/sim-tracking.yaml"),
                                   "--namespace", ns};
  for (const std::string& kv : {"camleft.motion=" + motion, "camright.motion=" + motion, "pensim.motion=" + motion,
                                "pensim.link=" + tty, "pen.device=" + tty, "recorder.path=" + curves})
    argv.insert(argv.end(), {"--set", kv});
  test::Running launch(argv);
  REQUIRE(launch.wait_for_output("graph ready", 40));

  // Wait for the recorder to write the stroke's curve.
  std::vector<json> lines;
  const std::int64_t deadline = now_ns() + 40'000'000'000;
  bool have_curve = false;
  while (!have_curve && now_ns() < deadline && launch.running()) {
    ::usleep(200000);
    lines = read_lines(curves);
    for (const auto& l : lines) have_curve = have_curve || l["type"] == "curve";
  }
  launch.signal(SIGINT);
  const int code = launch.wait_exit(20);
  CAPTURE(launch.output());
  REQUIRE(have_curve);
  CHECK(code == 0);
  lines = read_lines(curves);

  // The true tip path: the motion while the draw button is held.
  const motion::PenMotion m = motion::PenMotion::load(motion);
  std::vector<Eigen::Vector3d> path;
  for (double t = 0; t <= m.duration(); t += 0.001)
    if (m.buttons_at(t) & 1) path.push_back(m.at(t).tip);
  REQUIRE(path.size() > 100);
  double true_length = 0;
  for (std::size_t i = 1; i < path.size(); ++i) true_length += (path[i] - path[i - 1]).norm();

  int n_curves = 0;
  for (const auto& l : lines) {
    if (l["type"] != "curve") continue;
    ++n_curves;
    double se = 0, worst = 0;
    const auto& pts = l["points"];
    REQUIRE(pts.size() > 10);
    for (const auto& q : pts) {
      const Eigen::Vector3d p(q[0].get<double>(), q[1].get<double>(), q[2].get<double>());
      double d = 1e9;
      for (std::size_t i = 1; i < path.size(); i += 1) d = std::min(d, segment_distance(p, path[i - 1], path[i]));
      se += d * d;
      worst = std::max(worst, d);
    }
    const double rms = std::sqrt(se / static_cast<double>(pts.size()));
    MESSAGE("curve " << l["stroke_id"] << ": " << pts.size() << " points, length " << l["length"].get<double>() * 1e3
                     << " mm (true " << true_length * 1e3 << " mm), RMS distance to the true path " << rms * 1e3
                     << " mm, max " << worst * 1e3 << " mm, " << l["raw_samples"] << " poses");
    CHECK(rms <= 0.002);
    CHECK(l["length"].get<double>() == doctest::Approx(true_length).epsilon(0.1));
  }
  CHECK(n_curves == 1);
  // The raw stroke was recorded too, with its poses' confidences.
  int n_strokes = 0;
  for (const auto& l : lines)
    if (l["type"] == "stroke") ++n_strokes;
  CHECK(n_strokes == 1);
}
