// config/sim-sketch.yaml for real: the whole simulated sketching job — pen simulator and driver,
// two synthetic cameras, blob detection, matching, triangulation, LED identification, fusion,
// smoothing, recording, the ISS editor, the reconstructor and the headless renderer, each its own
// process under `fires launch` — plays tests/sketch/motions/sim-sketch-square.yaml (a square
// boundary, then two crossing chords). Two `fires tap` subscribers watch smoother/curves and
// editor/network: the editor must publish the expected network after each stroke, within 100 ms
// of the stroke's end as the chain defines it — the smoother's publish of the stroke's curve
// (both are publish times from the envelopes, CLOCK_MONOTONIC on one machine).
#include <doctest/doctest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <sstream>

#include "fires/motion/motion.hpp"
#include "fires/runtime/clock.hpp"
#include "fires/test/process.hpp"
#include "fires/test/support.hpp"

using namespace fires;
using nlohmann::json;

namespace {
/// The JSON lines a `fires tap` printed.
std::vector<json> tap_lines(test::Running& tap) {
  std::vector<json> out;
  std::istringstream in(tap.output());
  for (std::string line; std::getline(in, line);)
    if (line.rfind("{\"topic\"", 0) == 0) out.push_back(json::parse(line));
  return out;
}

/// Length of an array the tap printed whole or summarised ({"length": N, ...}).
std::size_t length(const json& v) {
  if (v.is_array()) return v.size();
  if (v.is_object() && v.contains("length")) return v["length"].get<std::size_t>();
  return 0;
}
}  // namespace

TEST_CASE("sim-sketch: a scripted pen draws a boundary and two curves; the editor publishes each network in 100 ms") {
  test::TempDir tmp;
  const std::string motion = test::source("tests/sketch/motions/sim-sketch-square.yaml");
  const std::string graph = test::source("config/sim-sketch.yaml"), tty = tmp / "pen.tty";
  const std::string ns = test::unique_namespace("simsketch");
  std::vector<std::string> argv{test::bin("fires"), "launch", graph, "--namespace", ns};
  for (const std::string& kv :
       {"pensim.motion=" + motion, "camleft.motion=" + motion, "camright.motion=" + motion, "pensim.link=" + tty,
        "pen.device=" + tty, "recorder.path=" + std::string(tmp / "curves.jsonl"),
        "editor.autosave=" + std::string(tmp / "session.json"), "renderer.out_dir=" + std::string(tmp / "view")})
    argv.insert(argv.end(), {"--set", kv});
  const double duration = motion::PenMotion::load(motion).duration();
  test::Running launch(argv);
  REQUIRE(launch.wait_for_output("graph ready", 60));
  const std::int64_t ready_ns = runtime::now_ns();
  auto tap = [&](const std::string& topic, const std::string& fields) {
    return std::make_unique<test::Running>(std::vector<std::string>{test::bin("fires"), "tap", topic, "--graph", graph,
                                                                    "--namespace", ns, "--fields", fields});
  };
  auto curves_tap = tap("smoother/curves", "stroke_id,end_ns,sharp");
  auto network_tap = tap("editor/network", "revision,network_vertices,curves,faces");
  // The motion started at the launch epoch (about when the graph was ready); wait for its end,
  // the smoother's end grace and the editor, or for the third network.
  const std::int64_t deadline = ready_ns + static_cast<std::int64_t>((duration + 8.0) * 1e9);
  auto networks_with_revision = [&](int rev) {
    for (const auto& l : tap_lines(*network_tap))
      if (l["data"]["revision"] == rev) return true;
    return false;
  };
  while (runtime::now_ns() < deadline && launch.running() && !networks_with_revision(3)) ::usleep(200000);
  ::usleep(300000);
  launch.signal(SIGINT);
  const int code = launch.wait_exit(30);
  for (auto* t : {curves_tap.get(), network_tap.get()}) {
    t->signal(SIGINT);
    t->wait_exit(5);
  }
  CAPTURE(launch.output());
  CHECK(code == 0);

  const auto curves = tap_lines(*curves_tap);
  std::vector<json> networks;
  for (const auto& l : tap_lines(*network_tap))
    if (l["data"]["revision"].get<int>() > 0) networks.push_back(l);  // revision 0: the start-up network
  CAPTURE(curves_tap->output());
  CAPTURE(network_tap->output());
  REQUIRE(curves.size() == 3);
  REQUIRE(networks.size() == 3);
  const int expected[3][3] = {{4, 4, 1}, {6, 7, 2}, {9, 12, 4}};  // (V, E, F): square, chord, crossing chord
  double worst_ms = 0;
  for (int i = 0; i < 3; ++i) {
    CAPTURE(i);
    const auto& n = networks[static_cast<std::size_t>(i)];
    CHECK(n["data"]["revision"] == i + 1);
    CHECK(length(n["data"]["network_vertices"]) == static_cast<std::size_t>(expected[i][0]));
    CHECK(length(n["data"]["curves"]) == static_cast<std::size_t>(expected[i][1]));
    CHECK(length(n["data"]["faces"]) == static_cast<std::size_t>(expected[i][2]));
    const auto& c = curves[static_cast<std::size_t>(i)];
    // Stroke end = the smoother's publish of the curve; the button's release (end_ns) comes
    // earlier by the smoother's wait for the stroke's last poses (end_grace, ≤ 0.25 s).
    const double after_curve_ms = (n["publish_ns"].get<std::int64_t>() - c["publish_ns"].get<std::int64_t>()) * 1e-6;
    const double after_release_ms =
        (n["publish_ns"].get<std::int64_t>() - c["data"]["end_ns"].get<std::int64_t>()) * 1e-6;
    MESSAGE("stroke " << i + 1 << ": network " << expected[i][0] << "/" << expected[i][1] << "/" << expected[i][2]
                      << " published " << after_curve_ms << " ms after the smoother's curve, " << after_release_ms
                      << " ms after the draw button's release");
    CHECK(after_curve_ms >= 0);
    worst_ms = std::max(worst_ms, after_curve_ms);
  }
  CHECK(worst_ms <= 100.0);
}
