// The interaction contract (docs/interaction.md) with a scripted pen, real processes: fires-pen-sim
// plays tests/sketch/motions/pen-contract.yaml (strokes and mode-button presses) over its pty,
// fires-pen-driver turns the button packets into PenEvents with the default button_actions,
// fires-curve-smoother brackets the strokes (poses: fires-test-pose-player, the same motion's true
// pose), fires-iss-editor edits the network. The pen alone selects every tool (short and long
// presses), confirms too early, completes a glue whose halves are picked by pointing (taps), undoes
// it, redoes it (long press), undoes it again, and marks a chord sharp while drawing it; the test
// checks every network the editor published and its diagnostics.
#include <doctest/doctest.h>
#include <signal.h>
#include <unistd.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "fires/motion/motion.hpp"
#include "fires/runtime/clock.hpp"
#include "fires/test/process.hpp"
#include "fires/test/support.hpp"

using namespace fires;
using nlohmann::json;

namespace {
json read_report(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  if (s.str().empty()) return json::object();
  try {
    return json::parse(s.str());
  } catch (const json::exception&) {
    return json::object();
  }
}

std::vector<std::string> texts_with_code(const json& r, const std::string& code) {
  std::vector<std::string> out;
  for (const auto& d : r["diagnostics"])
    if (d["code"] == code) out.push_back(d["text"]);
  return out;
}
bool applied_text_has(const json& r, const std::string& text) {
  for (const auto& t : texts_with_code(r, "applied"))
    if (t.find(text) != std::string::npos) return true;
  return false;
}
}  // namespace

TEST_CASE("interaction contract: a scripted pen selects every tool, glues by pointing, undoes, redoes, marks sharp") {
  test::TempDir tmp;
  const std::string motion = test::source("tests/sketch/motions/pen-contract.yaml");
  const std::string tty = tmp / "pen.tty", report = tmp / "report.json";
  std::vector<std::string> argv{test::bin("fires"), "launch", test::source("tests/sketch/graphs/pen-contract.yaml"),
                                "--namespace", test::unique_namespace("pencontract")};
  for (const std::string& kv : {"pensim.motion=" + motion, "poses.motion=" + motion, "pensim.link=" + tty,
                                "pen.device=" + tty, "observer.report=" + report})
    argv.insert(argv.end(), {"--set", kv});
  const double duration = motion::PenMotion::load(motion).duration();
  test::Running launch(argv);
  REQUIRE(launch.wait_for_output("graph ready", 40));
  // The motion runs on the launch's epoch; wait for its end plus the smoother's end grace.
  const std::int64_t deadline = runtime::now_ns() + static_cast<std::int64_t>((duration + 3.0) * 1e9);
  while (runtime::now_ns() < deadline && launch.running()) ::usleep(200000);
  launch.signal(SIGINT);
  const int code = launch.wait_exit(20);
  CAPTURE(launch.output());
  CHECK(code == 0);
  const json r = read_report(report);
  REQUIRE(r.contains("networks"));
  CAPTURE(r["networks"].dump());
  CAPTURE(r["diagnostics"].dump());

  // Every tool, selected by the pen's buttons (the editor's "tool" diagnostics, in order): ten short
  // presses of button 1, a long one (previous), a long press of button 2 (navigate), next (wraps to
  // insert), two short presses to glue, two long presses back to insert.
  const std::vector<std::string> tools{"insert", "hole",      "glue",   "skin",     "mirror", "align",
                                       "delete", "sharpness", "select", "navigate", "select", "navigate",
                                       "insert", "hole",      "glue",   "hole",     "insert"};
  std::vector<std::string> expected_tool_texts;
  for (const auto& t : tools) expected_tool_texts.push_back("tool: " + t);
  CHECK(texts_with_code(r, "tool") == expected_tool_texts);

  // The networks, in order: (revision, V, E, F, border edges, sharp edges). A circle's boundary is
  // split at thirds from its first point (world +x here); split points that are neither corners nor
  // crossings are dissolved once every face keeps three sides (docs/iss.md, curve insertion).
  struct Net {
    int revision, V, E, F, border, sharp;
  };
  const std::vector<Net> expected{
      {0, 0, 0, 0, 0, 0},  // published at start
      {1, 3, 3, 1, 3, 0},  // disk 1
      {2, 6, 6, 2, 6, 0},  // disk 2
      {3, 6, 8, 4, 0, 0},  // glued by C1 and C2: one closed surface, no border edge
      {4, 6, 6, 2, 6, 0},  // undo (button 3, nothing collected)
      {5, 6, 8, 4, 0, 0},  // redo (button 3, long)
      {6, 6, 6, 2, 6, 0},  // undo
      {7, 7, 8, 3, 7, 1},  // the chord across disk 1 splits its face; marked sharp while drawing (button 2)
  };
  const auto& nets = r["networks"];
  REQUIRE(nets.size() == expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    CAPTURE(i);
    const auto& n = nets[i];
    CHECK(n["revision"] == expected[i].revision);
    CHECK(n["vertices"] == expected[i].V);
    CHECK(n["edges"] == expected[i].E);
    CHECK(n["faces"] == expected[i].F);
    CHECK(n["border_edges"] == expected[i].border);
    CHECK(n["sharp_edges"] == expected[i].sharp);
  }
  CHECK(nets[3]["euler"] == 2);  // the glued network: V − E + F of a sphere, no border
  REQUIRE(nets[7]["sharp_curve_ids"].size() == 1);
  CHECK(applied_text_has(r, "inserted curve " + std::to_string(nets[7]["sharp_curve_ids"][0].get<int>()) + ":"));

  // The diagnostics as docs/interaction.md §2 documents them.
  const auto collecting = texts_with_code(r, "collecting");
  REQUIRE(collecting.size() == 2);
  CHECK(collecting[0] == "glue: curve C1 kept; draw C2, the curve that separates the halves");
  const auto ignored = texts_with_code(r, "ignored");
  REQUIRE(ignored.size() == 1);  // the confirm after C1
  CHECK(ignored[0] == "not complete yet (glue: 1 of 2 curves, 0 of 2 halves)");
  CHECK(texts_with_code(r, "selected").size() == 2);  // the two taps
  const auto applied = texts_with_code(r, "applied");
  REQUIRE(applied.size() == 7);
  CHECK(applied[2].rfind("glue: ", 0) == 0);
  CHECK(applied[3].rfind("undo: ", 0) == 0);
  CHECK(applied[4].rfind("redo: ", 0) == 0);
  CHECK(applied[5].rfind("undo: ", 0) == 0);
  CHECK(applied[6].rfind("insert: ", 0) == 0);
  CHECK(texts_with_code(r, "cancelled").empty());
  for (const auto& d : r["diagnostics"]) CHECK(d["code"].get<std::string>().rfind("rejected", 0) != 0);

  // The smoother's curves: 2 circles, C1, C2, 2 taps, the chord; only the chord is sharp, and each
  // carries the tool the buttons had selected.
  const auto& curves = r["curves"];
  REQUIRE(curves.size() == 7);
  const char* curve_tools[] = {"Insert", "Insert", "Glue", "Glue", "Glue", "Glue", "Insert"};
  for (std::size_t i = 0; i < 7; ++i) {
    CAPTURE(i);
    CHECK(curves[i]["sharp"] == (i == 6));
    CHECK(curves[i]["tool"] == curve_tools[i]);
  }
  // The driver's events include every button action of the default mapping.
  std::string kinds;
  for (const auto& e : r["events"]) kinds += e["kind"].get<std::string>() + " ";
  for (const char* k : {"ToolSelected", "StrokeBegin", "StrokeEnd", "Confirm", "Cancel", "Redo", "SharpCorner"})
    CHECK(kinds.find(k) != std::string::npos);
}
