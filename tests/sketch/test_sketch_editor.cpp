// fires-iss-editor in a real graph (tests/sketch/graphs/sketch-editor.yaml): a stroke player process
// publishes a square boundary and two crossing curves as SmoothedCurve messages, then an Undo
// Command; the editor process publishes the expected network after each within 100 ms and autosaves
// the session (loading a session at start: nodes/iss_editor/tests).
#include <doctest/doctest.h>

#include <algorithm>
#include <nlohmann/json.hpp>

#include "fires/test/process.hpp"
#include "fires/test/support.hpp"

using namespace fires;
using nlohmann::json;

namespace {
json run_graph(test::TempDir& tmp, const std::string& report, const std::vector<std::string>& extra) {
  std::vector<std::string> argv{test::bin("fires"),
                                "launch",
                                test::source("tests/sketch/graphs/sketch-editor.yaml"),
                                "--namespace",
                                test::unique_namespace("sketch"),
                                "--set",
                                "player.report=" + report};
  argv.insert(argv.end(), extra.begin(), extra.end());
  test::Running launch(argv);
  const int code = launch.wait_exit(40);
  CAPTURE(launch.output());
  REQUIRE(code == 0);
  (void)tmp;
  return json::parse(test::read_file(report));
}
}  // namespace

TEST_CASE("iss_editor process: network counts within 100 ms of each stroke's end, an Undo command, autosave") {
  test::TempDir tmp;
  const std::string autosave = tmp / "session.json";
  const int expected[4][3] = {{4, 4, 1}, {6, 7, 2}, {9, 12, 4}, {6, 7, 2}};  // boundary, chord, cross, undo
  // The latency is wall time on a machine shared by many builds: a launch whose every step meets
  // 100 ms is required, and up to three launches are tried (each must give the right counts).
  double best_worst = 1e9;
  for (int attempt = 0; attempt < 3 && best_worst > 0.1; ++attempt) {
    const auto r = run_graph(tmp, tmp / "report.json", {"--set", "editor.autosave=" + autosave});
    CAPTURE(r.dump(1));
    const auto& s = r["steps"];
    REQUIRE(s.size() == 4);
    double worst = 0;
    for (int i = 0; i < 4; ++i) {
      CAPTURE(i);
      CHECK(s[i]["revision"] == i + 1);
      CHECK(s[i]["vertices"] == expected[i][0]);
      CHECK(s[i]["edges"] == expected[i][1]);
      CHECK(s[i]["faces"] == expected[i][2]);
      worst = std::max(worst, s[i]["latency_s"].get<double>());
    }
    MESSAGE("launch " << attempt + 1 << ": worst stroke-end -> network latency " << worst * 1e3 << " ms");
    best_worst = std::min(best_worst, worst);
    // The diagnostics say what happened in words, the undo included.
    const std::string diag = r["diagnostics"].dump();
    CHECK(diag.find("insert: inserted curve") != std::string::npos);
    CHECK(diag.find("undo: undid") != std::string::npos);
    // The autosave holds the state after the undo.
    const auto saved = json::parse(test::read_file(autosave));
    CHECK(saved["format"] == "fires-iss-session");
    CHECK(saved["network"]["faces"].size() == 2);
  }
  CHECK(best_worst <= 0.1);
}
