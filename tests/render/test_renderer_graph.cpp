// The renderer node fed by a replayed tracking run (issue 16, "must show"):
//  1. config/sim-tracking.yaml runs for real (simulated pen and cameras, the whole chain) on a
//     script of two strokes, recording the fused poses and the pen's events;
//  2. `fires replay` of that recording stands in for the fuser and the pen, feeding a real curve
//     smoother, a curve recorder and the renderer, headless and throttled to 5 fps;
//  3. the renderer wrote its snapshots; in the last one every finished curve (the recorder's) is
//     drawn where it projects, and the smoother's inputs dropped nothing.
#include <doctest/doctest.h>
#include <signal.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "fires/render/camera.hpp"
#include "fires/render/image.hpp"
#include "fires/render/view_json.hpp"
#include "fires/runtime/clock.hpp"
#include "fires/test/process.hpp"
#include "fires/test/support.hpp"

using namespace fires;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

// Two strokes at about 0.6 m, drawn at 8 cm/s with a pen-up move between them (the pen streams
// its IMU about 1.2 s after power-on, hence the first hold).
const char* kStrokes = R"(start: {tip: [0.0, 0.03, 0.6], axis: [0.2, -0.9, -0.4], roll: 0}
segments:
  - hold: 2.0
  - polyline: {points: [[-0.04, 0.03, 0.6], [0.04, 0.03, 0.6]], speed: 0.08, draw: true}
  - hold: 0.5
  - polyline: {points: [[0.04, -0.01, 0.6]], speed: 0.08, draw: false}
  - polyline: {points: [[-0.04, -0.01, 0.6], [-0.04, -0.04, 0.62]], speed: 0.08, draw: true}
  - hold: 1.0
)";

std::vector<json> read_lines(const std::string& path) {
  std::vector<json> out;
  std::ifstream f(path);
  for (std::string line; std::getline(f, line);)
    if (!line.empty()) out.push_back(json::parse(line));
  return out;
}

int count_type(const std::vector<json>& lines, const std::string& type) {
  int n = 0;
  for (const auto& l : lines) n += l["type"] == type;
  return n;
}

std::vector<json> wait_for_curves(test::Running& launch, const std::string& path, int n, double timeout_s) {
  const std::int64_t deadline = runtime::now_ns() + static_cast<std::int64_t>(timeout_s * 1e9);
  std::vector<json> lines;
  while (runtime::now_ns() < deadline && launch.running()) {
    ::usleep(200000);
    lines = read_lines(path);
    if (count_type(lines, "curve") >= n) break;
  }
  return lines;
}

json last_json_line(const std::string& text) {
  std::size_t end = text.size();
  while (end > 0) {
    const std::size_t begin = text.rfind('\n', end - 1);
    const std::string line =
        text.substr(begin == std::string::npos ? 0 : begin + 1, end - (begin == std::string::npos ? 0 : begin + 1));
    if (!line.empty() && line.front() == '{') return json::parse(line);
    if (begin == std::string::npos) break;
    end = begin;
  }
  return json::object();
}

}  // namespace

TEST_CASE("fires replay of a tracking run -> curve smoother -> renderer at 5 fps: every curve shown, no drops") {
  test::TempDir tmp;
  const std::string motion = tmp / "strokes.yaml", live_curves = tmp / "live.jsonl", tty = tmp / "pen.tty";
  const std::string rec = tmp / "tracking.db", curves = tmp / "curves.jsonl", out = tmp / "renderer";
  test::write_file(motion, kStrokes);

  // 1. The live tracking run, recording the fuser's poses and the pen's events.
  int live_n = 0;
  {
    std::vector<std::string> argv = {test::bin("fires"),
                                     "launch",
                                     test::source("config/sim-tracking.yaml"),
                                     "--namespace",
                                     test::unique_namespace("trk"),
                                     "--record",
                                     rec,
                                     "--record-topic",
                                     "fuser/pose",
                                     "--record-topic",
                                     "pen/events"};
    for (const std::string& kv : {"camleft.motion=" + motion, "camright.motion=" + motion, "pensim.motion=" + motion,
                                  "pensim.link=" + tty, "pen.device=" + tty, "recorder.path=" + live_curves})
      argv.insert(argv.end(), {"--set", kv});
    test::Running launch(argv);
    REQUIRE(launch.wait_for_output("graph ready", 60));
    const std::int64_t t0 = runtime::now_ns();
    live_n = count_type(wait_for_curves(launch, live_curves, 2, 40), "curve");
    MESSAGE("live tracking run: " << live_n << " curves of 2 strokes after " << (runtime::now_ns() - t0) * 1e-9
                                  << " s");
    ::usleep(500000);
    launch.signal(SIGINT);
    const int code = launch.wait_exit(30);
    CAPTURE(launch.output());
    REQUIRE(code == 0);
    REQUIRE(live_n >= 1);  // 2 on an idle machine; under heavy load the chain may lose a stroke
  }

  // 2. The recording replayed through a real smoother into the renderer, throttled to 5 fps.
  const std::string graph = tmp / "replay-renderer.yaml";
  test::write_file(graph,
                   // The renderer writes final.png/.json after SIGINT: the default stop_timeout (1.5 s)
                   // could kill it mid-write on a loaded machine (tests/render/graphs/renderer-editor.yaml).
                   "graph: replay-renderer\nstop_timeout: 30\nnodes:\n"
                   "  - {id: fuser, executable: fires, args: [replay, " +
                       rec + ", --node, fuser]," +
                       " outputs: {pose: PenPose}}\n"
                       "  - {id: pen, executable: fires, args: [replay, " +
                       rec + ", --node, pen]," +
                       " outputs: {events: PenEvent}}\n"
                       "  - id: smoother\n    executable: fires-curve-smoother\n"
                       "    inputs: {pose: fuser/pose, events: pen/events}\n"
                       "  - id: recorder\n    executable: fires-curve-recorder\n    params: {path: " +
                       curves +
                       "}\n    inputs: {curves: smoother/curves, strokes: smoother/strokes}\n"
                       "  - id: renderer\n    executable: fires-renderer\n"
                       "    params: {fps: 5, out_dir: " +
                       out +
                       ", width: 640, height: 480, snapshot_every: 1}\n"
                       "    inputs: {pose: fuser/pose, preview: smoother/preview, curves: smoother/curves, "
                       "events: pen/events}\n");
  json summary;
  std::vector<json> lines;
  {
    test::Running launch(
        {test::bin("fires"), "launch", graph, "--namespace", test::unique_namespace("view"), "--json"});
    REQUIRE(launch.wait_for_output("graph ready", 60));
    lines = wait_for_curves(launch, curves, live_n, 60);
    ::usleep(1500000);  // a few more frames at 5 fps
    launch.signal(SIGINT);
    const int code = launch.wait_exit(60);
    CAPTURE(launch.output());
    REQUIRE(code == 0);
    CHECK(launch.output().find("did not stop within") == std::string::npos);
    summary = last_json_line(launch.output());
  }
  CHECK(count_type(lines, "curve") == live_n);

  // The smoother's inputs dropped nothing while the renderer drew at 5 fps.
  int smoother_inputs = 0;
  std::uint64_t renderer_curves_in = 0;
  for (const auto& t : summary["topics"]) {
    if (t["node"] == "smoother" && t["direction"] == "in") {
      CAPTURE(t.dump());
      ++smoother_inputs;
      CHECK(t["drops"] == 0);
      CHECK(t["messages"].get<std::uint64_t>() > 0);
    }
    if (t["node"] == "renderer" && t["direction"] == "in") {
      CAPTURE(t.dump());
      CHECK(t["drops"] == 0);
      if (t["name"] == "curves") renderer_curves_in = t["messages"];
    }
  }
  CHECK(smoother_inputs == 2);
  CHECK(renderer_curves_in == static_cast<std::uint64_t>(live_n));

  // Snapshots written; the final one shows every finished curve where it projects.
  REQUIRE(fs::exists(fs::path(out) / "final.png"));
  REQUIRE(fs::exists(fs::path(out) / "final.json"));
  CHECK(fs::exists(fs::path(out) / "snapshot-0.png"));
  const json shot = json::parse(std::ifstream(fs::path(out) / "final.json"));
  CAPTURE(shot.dump());
  CHECK(shot["curves"].size() == static_cast<std::size_t>(live_n));
  CHECK(shot["events_dropped"] == 0);
  CHECK(shot["frames"].get<int>() <= 5 * 30);  // throttled
  if (const char* keep = std::getenv("FIRES_RENDER_TEST_OUT"))
    fs::copy_file(fs::path(out) / "final.png", fs::path(keep) / "renderer-replay.png",
                  fs::copy_options::overwrite_existing);
  const render::Image im = render::read_png((fs::path(out) / "final.png").string());
  const render::ViewParams v = render::view_params_from_json(shot);
  const auto& box = shot["status_box"];
  for (const auto& l : lines) {
    if (l["type"] != "curve") continue;
    int n = 0, hit = 0;
    for (const auto& q : l["points"]) {
      const Eigen::Vector3d px = v.project({q[0].get<double>(), q[1].get<double>(), q[2].get<double>()});
      const int x = static_cast<int>(std::floor(px.x())), y = static_cast<int>(std::floor(px.y()));
      if (x < 2 || y < 2 || x >= im.width - 2 || y >= im.height - 2) continue;
      if (px.x() < box[0].get<double>() + box[2].get<double>() + 2 &&
          px.y() < box[1].get<double>() + box[3].get<double>() + 2)
        continue;  // under the status text
      ++n;
      bool red = false;
      for (int dy = -1; dy <= 1 && !red; ++dy)
        for (int dx = -1; dx <= 1 && !red; ++dx) {
          const auto c = im.rgb(x + dx, y + dy);
          red = c[0] > 150 && c[1] < 100 && c[2] < 100;
        }
      hit += red;
    }
    CAPTURE(l["stroke_id"]);
    CHECK(n > 10);
    CHECK(hit >= 0.9 * n);
  }
}
