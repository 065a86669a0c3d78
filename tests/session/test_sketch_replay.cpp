// `fires sketch --replay`: a shortened charger session (tests/session/charger-3.yaml) run live,
// then re-run from its recording.db with the pen driver and both blob detectors replaced by the
// recorded IMU, pen events and blobs and without the pen simulator and cameras. The replay must
// give the live run's network and surface: every recorded stage (matches, points, poses, strokes,
// curves, networks, surfaces) byte-identical once the replay's clock offset is taken out, so the
// surfaces are 0 m apart (the must-show bound is 1e-9 m). That holds while the IMU is at most the
// fuser's imu_wait (50 ms) behind the vision poses in both runs; the fuser logs how many poses it
// released by that limit while the IMU was streaming, and when that happened in either run the
// machine was too loaded for the claim — then only the weaker measured bound is checked.
#include <doctest/doctest.h>

#include <filesystem>
#include <regex>

#include "fires/test/process.hpp"
#include "fires/test/support.hpp"

using namespace fires;
namespace fs = std::filesystem;

namespace {

/// "(N of them while the IMU was streaming, late)" from the fuser's exit log, or -1.
long late_releases(const std::string& log_dir) {
  const std::string text = test::read_file(log_dir + "/fuser.log");
  std::smatch m;
  static const std::regex re(R"(\((\d+) of them while the IMU was streaming, late\))");
  return std::regex_search(text, m, re) ? std::stol(m[1]) : -1;
}

void check_no_wal(const std::string& dir) {
  CAPTURE(dir);
  CHECK(fs::is_regular_file(dir + "/recording.db"));
  CHECK_FALSE(fs::exists(dir + "/recording.db-wal"));
  CHECK_FALSE(fs::exists(dir + "/recording.db-shm"));
}

}  // namespace

TEST_CASE("fires sketch --replay re-runs a live session from its recording: the same network and surface") {
  test::TempDir dir;
  const std::string live = dir / "live", replay = dir / "replay", live_logs = dir / "live-logs",
                    replay_logs = dir / "replay-logs";
  const std::string session = test::source("tests/session/charger-3.yaml"),
                    graph = test::source("config/sim-session.yaml");
  const auto a = test::run_tool(
      "fires",
      {"sketch", "--session", session, "--out", live, "--headless", "--graph", graph, "--log-dir", live_logs, "--json"},
      180);
  CAPTURE(a.output);
  REQUIRE(a.code == 0);
  const auto live_rep = test::last_json_line(a.output);
  check_no_wal(live);  // the report read the recording after the recorder closed it

  const auto b = test::run_tool("fires",
                                {"sketch", "--session", session, "--out", replay, "--headless", "--graph", graph,
                                 "--replay", live + "/recording.db", "--log-dir", replay_logs, "--json"},
                                180);
  CAPTURE(b.output);
  REQUIRE(b.code == 0);
  const auto rep = test::last_json_line(b.output);
  check_no_wal(replay);
  check_no_wal(live);  // the replay read it too

  // The replaced nodes' sources did not run: no pen simulator, no cameras.
  for (const char* node : {"pensim", "camleft", "camright"}) {
    CAPTURE(node);
    CHECK_FALSE(fs::exists(replay_logs + "/" + node + ".log"));
    CHECK(fs::exists(live_logs + "/" + node + ".log"));
  }
  const std::string derived = test::read_file(replay + "/replay-graph.yaml");
  CHECK(derived.find("fires-camera-capture") == std::string::npos);
  CHECK(derived.find("fires-pen-sim") == std::string::npos);

  REQUIRE(rep.contains("replay"));
  const auto& r = rep["replay"];
  CHECK(r["network_same_counts"] == true);
  CHECK(rep["network"] == live_rep["network"]);
  CHECK(rep["accepted"] == live_rep["accepted"]);
  REQUIRE(r["surface_same_topology"] == true);
  // The sources themselves are replayed unchanged (instants moved by one offset).
  for (const char* topic : {"blobleft/blobs", "blobright/blobs", "pen/imu", "pen/events"}) {
    CAPTURE(topic);
    CHECK(r["stages"][topic]["first_difference"].is_null());
    CHECK(r["stages"][topic]["identical"].get<long>() > 5);
  }

  const long late_live = late_releases(live_logs), late_replay = late_releases(replay_logs);
  REQUIRE(late_live >= 0);
  REQUIRE(late_replay >= 0);
  const double vertex_m = r["surface_max_vertex_distance_m"].get<double>();
  const double surface_m = r["surface_to_live_surface_max_m"].get<double>();
  MESSAGE("replay vs live: max vertex distance " << vertex_m << " m, surface to surface " << surface_m
                                                 << " m; poses released by the IMU wait limit while it streamed: live "
                                                 << late_live << ", replay " << late_replay);
  if (late_live == 0 && late_replay == 0) {
    for (const auto& [topic, s] : r["stages"].items()) {
      CAPTURE(topic);
      CHECK(s["first_difference"].is_null());
      CHECK(s["live"] == s["replay"]);
      CHECK(s["identical"] == s["live"]);
    }
    CHECK(vertex_m <= 1e-9);
    CHECK(surface_m <= 1e-9);
  } else {
    // Timing decided some fusions differently: the worst seen so (load average ~10, a 30 ms wait)
    // was 0.57 mm between the surfaces, 1.5 mm at a vertex, with the same network.
    // Seen under the sanitizers (nodes several times slower): 19 such poses in each run, surfaces
    // 2 µm apart (another sanitizer run had none and was identical).
    MESSAGE("the IMU was later than imu_wait in a run: checking the measured bound, not identity");
    CHECK(surface_m < 3e-3);
  }
}
