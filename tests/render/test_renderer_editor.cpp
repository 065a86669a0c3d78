// A Command from the renderer reaches the ISS editor (issue 16, "must show"), with real processes
// under `fires launch` (tests/render/graphs/renderer-editor.yaml): a curve source draws a square
// boundary and a chord; fires-renderer, headless, clicks through its own command panel by script — the same
// ImGui buttons and ray-cast picking a person's mouse drives — and publishes the Commands; the real
// fires-iss-editor acts on each as docs/interaction.md §2 says. The launch records the renderer's
// commands and the editor's network and diagnostics; the test reads them back and checks:
//  - select_tool Hole, then Insert → a `tool` diagnostic naming each tool;
//  - a click on a network curve → select_near at a point on that curve → `selected`;
//  - Apply sharpness → set_sharpness 1 → network revision 3 with exactly that curve sharp;
//  - Undo → revision 4, the network of revision 2 again (square and chord, no sharp curve);
//  - Undo → revision 5, the network of revision 1 (the square alone) again;
// and the renderer showed the editor's last diagnostic and network revision in its final frame.
#include <doctest/doctest.h>
#include <signal.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "fires/msgs/messages.hpp"
#include "fires/recording/recording.hpp"
#include "fires/runtime/clock.hpp"
#include "fires/test/process.hpp"
#include "fires/test/support.hpp"

using namespace fires;
using nlohmann::json;
namespace fs = std::filesystem;
namespace m = fires::msgs;

namespace {

struct NetworkState {
  std::uint64_t revision = 0;
  std::size_t vertices = 0, faces = 0;
  std::vector<std::uint64_t> curve_ids;
  std::vector<std::uint64_t> sharp_ids;
  std::vector<std::vector<Eigen::Vector3d>> curve_points;
};

NetworkState network_state(const m::PolylineMesh& n) {
  NetworkState s;
  s.revision = n.revision();
  s.vertices = n.network_vertices() ? n.network_vertices()->size() : 0;
  s.faces = n.faces() ? n.faces()->size() : 0;
  if (n.curves())
    for (const auto* c : *n.curves()) {
      s.curve_ids.push_back(c->id());
      if (c->sharp()) s.sharp_ids.push_back(c->id());
      std::vector<Eigen::Vector3d> pts;
      if (c->vertices() && n.vertices())
        for (const std::uint32_t i : *c->vertices())
          if (i < n.vertices()->size()) {
            const auto* v = n.vertices()->Get(i);
            pts.emplace_back(v->x(), v->y(), v->z());
          }
      s.curve_points.push_back(std::move(pts));
    }
  return s;
}

double distance_to(const std::vector<Eigen::Vector3d>& polyline, const Eigen::Vector3d& p) {
  double best = 1e9;
  for (const auto& q : polyline) best = std::min(best, (q - p).norm());
  return best;
}

// Messages of `topic` in the recording so far (0 while it is being created).
std::uint64_t recorded(const std::string& path, const std::string& topic) {
  try {
    if (!std::filesystem::exists(path)) return 0;
    recording::RecordingReader reader(path);
    const auto* t = reader.find_topic(topic);
    return t ? reader.count({t->id}, 0, INT64_MAX) : 0;
  } catch (const recording::RecordingError&) {
    return 0;
  }
}

}  // namespace

TEST_CASE("renderer panel -> Command -> fires-iss-editor: tool, select_near, set_sharpness, undo act on the network") {
  test::TempDir tmp;
  const std::string rec = tmp / "session.db", out = tmp / "renderer";
  {
    test::Running launch({test::bin("fires"), "launch", test::source("tests/render/graphs/renderer-editor.yaml"),
                          "--namespace", test::unique_namespace("rview"), "--record", rec, "--record-topic",
                          "renderer/commands", "--record-topic", "editor/network", "--record-topic",
                          "editor/diagnostics", "--set", "renderer.out_dir=" + out});
    // Done when the recording holds the script's six commands and the editor's sixth network
    // (revision 5): polled, as the nodes' log lines reach the launcher's pipe only when it flushes.
    bool finished = false;
    const std::int64_t deadline = runtime::now_ns() + 120'000'000'000;
    while (!finished && runtime::now_ns() < deadline && launch.running()) {
      ::usleep(250000);
      finished = recorded(rec, "renderer/commands") >= 6 && recorded(rec, "editor/network") >= 5;
    }
    CAPTURE(launch.output());
    REQUIRE(finished);
    ::usleep(500000);  // the last diagnostics travel on their own socket
    launch.signal(SIGINT);
    const int code = launch.wait_exit(60);
    CAPTURE(launch.output());
    REQUIRE(code == 0);
    // The renderer stopped by itself (the graph's stop_timeout is wide for this), after its last
    // frame was written: the log line comes after final.png and final.json are renamed into place.
    CHECK(launch.output().find("did not stop within") == std::string::npos);
    CHECK(launch.output().find("last frame written in") != std::string::npos);
  }
  REQUIRE_MESSAGE(fs::exists(fs::path(out) / "final.png"), "the renderer wrote no final.png");
  REQUIRE_MESSAGE(fs::exists(fs::path(out) / "final.json"), "the renderer wrote no final.json");

  recording::RecordingReader reader(rec);
  const auto* t_commands = reader.find_topic("renderer/commands");
  const auto* t_network = reader.find_topic("editor/network");
  const auto* t_diag = reader.find_topic("editor/diagnostics");
  REQUIRE(t_commands);
  REQUIRE(t_network);
  REQUIRE(t_diag);
  std::vector<m::CommandT> commands;
  std::vector<NetworkState> networks;
  std::vector<std::pair<std::string, std::string>> diagnostics;  // code, text
  auto cursor = reader.read({t_commands->id, t_network->id, t_diag->id}, 0, INT64_MAX);
  for (recording::MessageView v; cursor.next(v);) {
    if (v.topic == t_commands->id)
      flatbuffers::GetRoot<m::Command>(v.payload.data())->UnPackTo(&commands.emplace_back());
    else if (v.topic == t_network->id)
      networks.push_back(network_state(*flatbuffers::GetRoot<m::PolylineMesh>(v.payload.data())));
    else {
      const auto* d = flatbuffers::GetRoot<m::Diagnostic>(v.payload.data());
      diagnostics.emplace_back(d->code() ? d->code()->str() : "", d->text() ? d->text()->str() : "");
    }
  }
  std::string diag_text;
  for (const auto& [code, text] : diagnostics) diag_text += code + ": " + text + "\n";
  CAPTURE(diag_text);

  // The renderer's commands, in the order of the script, numbered by the renderer.
  REQUIRE(commands.size() == 6);
  const m::CommandKind kinds[] = {m::CommandKind::SelectTool,   m::CommandKind::SelectTool, m::CommandKind::SelectNear,
                                  m::CommandKind::SetSharpness, m::CommandKind::Undo,       m::CommandKind::Undo};
  for (std::size_t i = 0; i < commands.size(); ++i) {
    CAPTURE(i);
    CHECK(commands[i].kind == kinds[i]);
    CHECK(commands[i].command_id == i + 1);
    CHECK(commands[i].time_ns > 0);
  }
  CHECK(commands[0].tool == m::Tool::Hole);
  CHECK(commands[1].tool == m::Tool::Insert);
  REQUIRE(commands[2].point);
  REQUIRE(commands[3].point);
  CHECK(commands[3].value == doctest::Approx(1.0));

  // The editor's answers: a `tool` diagnostic per tool, the pick, the edits.
  const auto has = [&](const std::string& code, const std::string& part) {
    return std::any_of(diagnostics.begin(), diagnostics.end(),
                       [&](const auto& d) { return d.first == code && d.second.find(part) != std::string::npos; });
  };
  CHECK(has("tool", "tool: hole"));
  CHECK(has("tool", "tool: insert"));
  CHECK(has("selected", "selected curve"));
  CHECK(has("applied", "sharpness"));
  CHECK(has("applied", "undo"));

  // Networks: 0 (start, empty), 1 (the square), 2 (+ the chord), 3 (one curve sharp), 4 = 2, 5 = 1.
  // By revision: the start-up network (0) may be published before the recorder subscribed.
  std::map<std::uint64_t, NetworkState> by_revision;
  for (const auto& n : networks) by_revision[n.revision] = n;
  for (std::uint64_t r = 1; r <= 5; ++r) REQUIRE(by_revision.count(r) == 1);
  CHECK(by_revision.rbegin()->first == 5);
  networks.assign(6, {});
  for (const auto& [r, n] : by_revision) networks[r] = n;
  const NetworkState &square = networks[1], &before = networks[2], &sharp = networks[3];
  CHECK(networks[0].curve_ids.empty());
  CHECK(square.faces == 1);
  CHECK(before.faces == 2);
  REQUIRE(before.curve_ids.size() > square.curve_ids.size());
  CHECK(before.sharp_ids.empty());
  // The click picked a polyline of the network: select_near's point lies on it (within 2 mm).
  const Eigen::Vector3d near(commands[2].point->x(), commands[2].point->y(), commands[2].point->z());
  double pick_distance = 1e9;
  std::size_t picked = 0;
  for (std::size_t c = 0; c < before.curve_points.size(); ++c)
    if (const double d = distance_to(before.curve_points[c], near); d < pick_distance) pick_distance = d, picked = c;
  CHECK(pick_distance < 0.002);
  // set_sharpness made the picked curve sharp (every polyline of it), and only that one.
  const std::uint64_t picked_id = before.curve_ids[picked];
  CHECK(sharp.curve_ids == before.curve_ids);
  std::size_t sharp_polylines = 0;
  for (std::size_t c = 0; c < sharp.curve_ids.size(); ++c) {
    const bool is_sharp = std::count(sharp.sharp_ids.begin(), sharp.sharp_ids.end(), sharp.curve_ids[c]) > 0;
    CHECK(is_sharp == (sharp.curve_ids[c] == picked_id));
    sharp_polylines += is_sharp;
  }
  CHECK(sharp_polylines >= 1);
  CHECK(sharp_polylines < sharp.curve_ids.size());
  // Undo, undo: the previous networks again.
  for (const auto& [now, was] : {std::pair{4, 2}, std::pair{5, 1}}) {
    CAPTURE(now);
    CHECK(networks[now].curve_ids == networks[was].curve_ids);
    CHECK(networks[now].sharp_ids.empty());
    CHECK(networks[now].vertices == networks[was].vertices);
    CHECK(networks[now].faces == networks[was].faces);
  }

  // The renderer showed what the editor said: its final frame has the last network and diagnostic.
  const json final_shot = json::parse(std::ifstream(fs::path(out) / "final.json"));
  CAPTURE(final_shot.dump());
  CHECK(final_shot["network_revision"] == 5);
  CHECK(final_shot["diagnostic"].get<std::string>().find("undo") != std::string::npos);
  CHECK(final_shot["tool"] == "Insert");
}
