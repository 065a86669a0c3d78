// `fires sketch` end to end on a shortened charger session (tests/session/charger-3.yaml: the
// boundary and two crossing curves, one marked sharp): exit 0 after the graph ended by itself,
// every stroke accepted, the report's fields present and sane, every file in the output folder, the
// recording holding the blob, IMU and pen-event streams; bad input is refused with exit 2.
#include <doctest/doctest.h>

#include <filesystem>

#include "fires/recording/recording.hpp"
#include "fires/test/process.hpp"
#include "fires/test/support.hpp"

using namespace fires;
namespace fs = std::filesystem;

namespace {

void check_distances(const nlohmann::json& d, double mean_below_mm) {
  REQUIRE(d.is_object());
  for (const char* k : {"mean", "p95", "max"}) REQUIRE(d.contains(k));
  CHECK(d["mean"].get<double>() > 0);
  CHECK(d["mean"].get<double>() < mean_below_mm);
  CHECK(d["p95"].get<double>() >= d["mean"].get<double>() * 0.5);
  CHECK(d["max"].get<double>() >= d["p95"].get<double>());
  CHECK(d["max"].get<double>() < 20);  // mm: the surface is on the object (150 mm across), not elsewhere
}

void check_latency(const nlohmann::json& l, std::size_t samples) {
  REQUIRE(l.is_object());
  for (const char* k : {"p50", "p95", "max"}) REQUIRE(l.contains(k));
  CHECK(l["samples"].get<std::size_t>() == samples);
  CHECK(l["p50"].get<double>() > 0);
  CHECK(l["p95"].get<double>() >= l["p50"].get<double>());
  CHECK(l["max"].get<double>() < 5000);  // ms, even on a loaded machine
}

}  // namespace

TEST_CASE("fires sketch: a three-stroke charger session ends by itself with its surface, files and report") {
  test::TempDir dir;
  const std::string out = dir / "session";
  const auto r = test::run_tool("fires",
                                {"sketch", "--session", test::source("tests/session/charger-3.yaml"), "--out", out,
                                 "--headless", "--graph", test::source("config/sim-session.yaml"), "--json"},
                                180);
  CAPTURE(r.output);
  REQUIRE(r.code == 0);
  const auto rep = test::last_json_line(r.output);
  CHECK(rep["session"] == "charger-3");
  CHECK(rep["strokes"] == 3);
  CHECK(rep["stroke_budget"] == 3);
  CHECK(rep["releases"] == 3);
  CHECK(rep["accepted"] == 3);
  CHECK(rep["rejected"].empty());
  // Boundary + two crossing curves: 4 faces; the third curve came marked sharp from the pen button.
  CHECK(rep["network"]["F"] == 4);
  CHECK(rep["network"]["curves"] == 3);
  CHECK(rep["network"]["sharp_curves"] == 1);
  CHECK(rep["network"]["boundary_loops"] == 1);
  CHECK(rep["genus"] == 0);
  CHECK(rep["surface"]["F"].get<int>() > 1000);
  CHECK(rep["surface"]["boundary_loops"] == 1);
  // Three strokes make four large patches over the rounded top: a coarse surface (measured mean
  // 1.9 mm surface → truth, 3.0 mm truth → surface; the full session's 16 faces give 0.5 mm).
  check_distances(rep["surface_to_truth_mm"], 5.0);
  check_distances(rep["truth_to_surface_mm"], 5.0);
  check_distances(rep["true_curves_surface_to_truth_mm"], 5.0);
  check_latency(rep["release_to_surface_ms"], 3);
  check_latency(rep["release_to_snapshot_ms"], 3);
  check_latency(rep["release_to_curve_ms"], 3);
  check_latency(rep["release_to_network_ms"], 3);
  for (const char* part : {"smoother", "editor", "reconstruction", "render_png"})
    CHECK(rep["latency_parts_ms"][part]["samples"] == 3);
  CHECK(rep["release_to_network_ms"]["p50"].get<double>() >= rep["release_to_curve_ms"]["p50"].get<double>());
  CHECK(rep["release_to_snapshot_ms"]["max"].get<double>() >= rep["release_to_surface_ms"]["p50"].get<double>());
  // The one printed line.
  CHECK(r.output.find("fires sketch: charger-3: 3 strokes, 3 accepted, 0 rejected") != std::string::npos);

  for (const char* f : {"iss-session.json", "surface.obj", "network.obj", "final.png", "surface-1.png", "recording.db",
                        "report.json", "true-curves-surface.obj"}) {
    CAPTURE(f);
    CHECK(fs::is_regular_file(fs::path(out) / f));
    CHECK(fs::file_size(fs::path(out) / f) > 0);
  }
  for (const auto& e : fs::directory_iterator(dir.path()))
    CHECK(e.path().filename().string().find(".partial-") == std::string::npos);
  // The recording: blobs, IMU and pen events (and no camera frames without --record-frames).
  recording::RecordingReader rec(out + "/recording.db");
  const auto summary = rec.summarize();
  auto messages = [&](const std::string& topic) -> std::uint64_t {
    for (const auto& t : summary.topics)
      if (t.topic.decl.name == topic) return t.messages;
    return 0;
  };
  CHECK(messages("blobleft/blobs") > 100);
  CHECK(messages("blobright/blobs") > 100);
  CHECK(messages("pen/imu") > 500);
  CHECK(messages("pen/events") >= 6);
  CHECK(messages("camleft/frames") == 0);
  CHECK(summary.closed_cleanly);
}

TEST_CASE("fires sketch: an unknown session or a bad session file is refused with exit 2 and one sentence") {
  test::TempDir dir;
  auto r = test::run_tool("fires", {"sketch", "--session", "teapot", "--out", dir / "s"}, 30);
  CHECK(r.code == 2);
  CHECK(r.output.find("no session 'teapot'") != std::string::npos);
  const std::string bad = dir / "bad.yaml";
  std::string text = test::read_file(test::source("tests/session/charger-3.yaml"));
  text.replace(text.find("stroke_budget: 3"), 16, "stroke_budget: 4");
  test::write_file(bad, text);
  r = test::run_tool("fires", {"sketch", "--session", bad, "--out", dir / "s"}, 30);
  CHECK(r.code == 2);
  CHECK(r.output.find("bad.yaml:") != std::string::npos);
  CHECK(r.output.find("stroke_budget of 4") != std::string::npos);
  CHECK_FALSE(fs::exists(dir / "s"));
}

TEST_CASE("the session graphs of the simulated rig, the Minoru rig and the Wiimote pair pass fires validate") {
  for (const char* g : {"config/sim-session.yaml", "config/minoru-session.yaml", "config/wiimote-session.yaml"}) {
    CAPTURE(g);
    const auto r = test::run_tool("fires", {"validate", test::source(g)}, 30);
    CHECK(r.code == 0);
    CHECK(r.output.find(": OK (") != std::string::npos);
  }
}
