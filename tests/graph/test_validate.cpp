// `fires validate` on one failing graph per error kind (tests/graph/fixtures/*.yaml): exit 2,
// the expected sentence at the expected line. Each fixture states what it expects in its header.
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <regex>

#include "fires/launch/process.hpp"
#include "fires/test/process.hpp"

using namespace fires;
using namespace fires::launch;
namespace fs = std::filesystem;

TEST_CASE("every failing fixture reports its problem at its line") {
  const auto dir = test::source("tests/graph/fixtures");
  int checked = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() != ".yaml") continue;
    std::ifstream f(e.path());
    std::string l1, l2;
    std::getline(f, l1);
    std::getline(f, l2);
    REQUIRE_MESSAGE(l1.starts_with("# expect-line: "), e.path().string() << " has no '# expect-line:' header");
    REQUIRE_MESSAGE(l2.starts_with("# expect: "), e.path().string() << " has no '# expect:' header");
    const std::string line = l1.substr(15), expect = l2.substr(10);
    const auto r = run_capture({test::bin("fires"), "validate", e.path().string()}, 30);
    CAPTURE(e.path().string());
    CAPTURE(r.err);
    CHECK(r.exit_code() == 2);
    // The expected problem, at FILE:LINE:COL.
    const std::string prefix = e.path().string() + ":" + line + ":";
    bool found = false;
    std::istringstream lines(r.err);
    for (std::string s; std::getline(lines, s);)
      if (s.starts_with(prefix) && s.find("error: " + expect) != std::string::npos) found = true;
    CHECK_MESSAGE(found, "expected '" << prefix << "... error: " << expect << "'");
    ++checked;
  }
  CHECK(checked >= 15);
}

TEST_CASE("the shipped graphs validate") {
  // The replay examples read the recording their header comment makes (/tmp/fires-demo.db): they
  // are validated against a fresh recording of the demo graph, in a copy naming that file.
  test::TempDir tmp;
  const std::string demo_db = tmp / "fires-demo.db";
  const auto rec = run_capture({test::bin("fires"), "launch", test::source("config/demo.yaml"), "--namespace",
                                test::unique_namespace("val"), "--record", demo_db, "--duration", "1"},
                               60);
  CAPTURE(rec.err);
  REQUIRE(rec.exit_code() == 0);
  int replay_graphs = 0;
  for (const auto& e : fs::directory_iterator(test::source("config"))) {
    if (e.path().extension() != ".yaml") continue;
    std::string path = e.path().string();
    std::string text = test::read_file(path);
    if (const auto at = text.find("/tmp/fires-demo.db"); at != std::string::npos) {
      ++replay_graphs;
      for (auto k = at; k != std::string::npos; k = text.find("/tmp/fires-demo.db", k)) text.replace(k, 18, demo_db);
      path = tmp / e.path().filename().string();
      test::write_file(path, text);
    }
    const auto r = run_capture({test::bin("fires"), "validate", path}, 30);
    CAPTURE(path);
    CAPTURE(r.err);
    CHECK(r.exit_code() == 0);
    CHECK(r.out.find(": OK (") != std::string::npos);
  }
  CHECK(replay_graphs >= 2);
  // Without its recording a replay graph is one clear error naming the file.
  test::write_file(tmp / "replay-missing.yaml",
                   std::regex_replace(test::read_file(test::source("config/replay-demo.yaml")),
                                      std::regex("/tmp/fires-demo\\.db"), tmp / "missing.db"));
  const auto r = run_capture({test::bin("fires"), "validate", tmp / "replay-missing.yaml"}, 30);
  CHECK(r.exit_code() == 2);
  CHECK(r.err.find("missing.db: no such file") != std::string::npos);
}

TEST_CASE("validate and launch refuse a missing file and bad options with exit 2") {
  auto r = run_capture({test::bin("fires"), "validate", "/nonexistent/graph.yaml"}, 10);
  CHECK(r.exit_code() == 2);
  CHECK(r.err.find("cannot open the graph file") != std::string::npos);
  r = run_capture({test::bin("fires"), "validate"}, 10);
  CHECK(r.exit_code() == 2);
  r = run_capture({test::bin("fires"), "frobnicate"}, 10);
  CHECK(r.exit_code() == 2);
  CHECK(r.err.find("unknown command 'frobnicate'") != std::string::npos);
  r = run_capture({test::bin("fires"), "launch", test::source("tests/graph/fixtures/unknown-param.yaml")}, 10);
  CHECK(r.exit_code() == 2);
  CHECK(r.err.find("nothing was started") != std::string::npos);
  r = run_capture({test::bin("fires"), "launch", test::source("config/demo.yaml"), "--set", "nosuch.x=1"}, 10);
  CHECK(r.exit_code() == 2);
  CHECK(r.err.find("no node 'nosuch'") != std::string::npos);
  for (const char* tool : {"fires", "fires-demo-counter", "fires-demo-relay", "fires-demo-sink"}) {
    r = run_capture({test::bin(tool), "--help"}, 10);
    CAPTURE(tool);
    CHECK(r.exit_code() == 0);
    CHECK(r.out.size() > 100);
  }
  r = run_capture({test::bin("fires-demo-relay"), "--graph", test::source("config/demo.yaml"), "--id", "nosuch"}, 10);
  CHECK(r.exit_code() == 2);
  CHECK(r.err.find("has no node 'nosuch'") != std::string::npos);
  r = run_capture({test::bin("fires-demo-relay"), "--bogus"}, 10);
  CHECK(r.exit_code() == 2);
}
