// The stop budget (docs/runtime.md, "Stopping"): SIGINT stops every node within the graph's
// stop_timeout (1.5 s), recorded with --record or not; a node still running at its end is killed,
// the launcher's summary names it and the launch exits 3, so a cut-off last output never looks
// like success. Real processes: the demo counter -> relay -> sink, the relay made to outlast the
// budget in its stop handler (stop_hang_s), and the real `fires record` node.
#include <doctest/doctest.h>
#include <signal.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "fires/runtime/clock.hpp"
#include "fires/test/process.hpp"
#include "fires/test/support.hpp"

using namespace fires;
using namespace fires::runtime;
using fires::test::last_json_line;
using nlohmann::json;

namespace {
std::string graph(const std::string& stop_timeout = "") {
  return "graph: stop-budget\n" + (stop_timeout.empty() ? "" : "stop_timeout: " + stop_timeout + "\n") +
         "nodes:\n"
         "  - id: counter\n"
         "    executable: fires-demo-counter\n"
         "    params: {rate_hz: 1000, count: 0}\n"
         "    outputs: {out: Counter}\n"
         "  - id: relay\n"
         "    executable: fires-demo-relay\n"
         "    inputs: {in: counter/out}\n"
         "    outputs: {out: Counter}\n"
         "  - id: sink\n"
         "    executable: fires-demo-sink\n"
         "    inputs: {in: relay/out}\n";
}

struct Stopped {
  int code = -1;
  double took_s = 0;  // SIGINT -> the launcher's exit
  std::string out;
  json summary;
};

// Launches the graph, lets it run for a second, sends SIGINT; checks that no node survived.
Stopped launch_and_interrupt(const std::string& graph, std::vector<std::string> extra) {
  std::vector<std::string> argv = {
      test::bin("fires"), "launch", graph, "--namespace", test::unique_namespace("stop"), "--json"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  test::Running launch(argv);
  REQUIRE_MESSAGE(launch.wait_for_output("starting sources", 30), launch.output());
  ::usleep(1'000'000);
  const auto pids = test::launcher_pids(launch.output());
  Stopped s;
  const auto t0 = now_ns();
  launch.signal(SIGINT);
  s.code = launch.wait_exit(40);
  s.took_s = ns_to_s(now_ns() - t0);
  s.out = launch.output();
  CAPTURE(s.out);
  for (const auto& [id, list] : pids)
    for (pid_t p : list) CHECK_MESSAGE(!test::pid_alive(p), id << " (pid " << p << ") survived");
  if (s.code >= 0) s.summary = last_json_line(s.out);
  MESSAGE("stopped in " << s.took_s << " s with exit code " << s.code);
  return s;
}

const json& node(const json& summary, const std::string& id) {
  for (const auto& n : summary["nodes"])
    if (n["id"] == id) return n;
  FAIL("no node " << id << " in the summary");
  throw;
}

const json& recorded(const json& info, const std::string& topic) {
  for (const auto& t : info["topics"])
    if (t["topic"] == topic) return t;
  FAIL("no topic " << topic << " in the recording");
  throw;
}

std::uint64_t published_by(const json& summary, const std::string& id) {
  for (const auto& t : summary["topics"])
    if (t["node"] == id && t["direction"] == "out" && t["name"] == "out") return t["messages"];
  FAIL("no output of " << id << " in the summary");
  throw;
}

// The rule (#13 §1): SIGINT stops everything within 2 s. A stop where every node stops by itself
// measured 0.01-0.6 s (Release and ASan, load 8-13): 1.4 s of margin.
constexpr double kStopRuleS = 2.0;
// A node hung at stop is killed at the budget's end: 1.5 s by construction (checked exactly through
// the summary's killed_after_s), then milliseconds of SIGKILL and reaping (measured 1.51-1.56 s).
// The wall-clock bound only shows that the launcher did not wait for the 30 s hang: once, at load
// 13, a stalled machine took the launcher 5.8 s, so it is wide.
constexpr double kHungStopS = 10.0;
constexpr const char* kHang = "relay.stop_hang_s=30";
}  // namespace

TEST_CASE("SIGINT stops a graph within 2 s with exit code 0 when every node stops by itself") {
  test::TempDir tmp;
  test::write_file(tmp / "g.yaml", graph());
  const auto s = launch_and_interrupt(tmp / "g.yaml", {});
  CAPTURE(s.out);
  CHECK(s.code == 0);
  CHECK(s.summary["exit_code"] == 0);
  CHECK(s.took_s < kStopRuleS);
  CHECK(s.out.find("killed after") == std::string::npos);
  for (const char* id : {"counter", "relay", "sink"}) CHECK(node(s.summary, id)["state"] == "finished");
}

TEST_CASE("a node that outlasts the stop budget is killed, named in the summary, and the launch exits 3") {
  test::TempDir tmp;
  test::write_file(tmp / "g.yaml", graph());
  const auto s = launch_and_interrupt(tmp / "g.yaml", {"--set", kHang});
  CAPTURE(s.out);
  CHECK(s.code == 3);
  CHECK(s.summary["exit_code"] == 3);
  CHECK(s.took_s < kHungStopS);
  CHECK(s.out.find("relay did not stop within 1.50 s; killing it") != std::string::npos);
  CHECK(s.out.find("[fires] relay killed after 1.50 s at stop: its last output may be incomplete") !=
        std::string::npos);
  const auto& relay = node(s.summary, "relay");
  CHECK(relay["state"] == "killed at stop");
  CHECK(relay["exit_code"] == 128 + SIGKILL);
  CHECK(relay["killed_after_s"].get<double>() >= 1.5);  // not earlier than the budget
  CHECK(relay["killed_after_s"].get<double>() < kHungStopS);
  for (const char* id : {"counter", "sink"}) CHECK(node(s.summary, id)["state"] == "finished");
}

TEST_CASE("SIGINT on a --record launch stops every process within 2 s, and the recording has its counts") {
  test::TempDir tmp;
  test::write_file(tmp / "g.yaml", graph());
  const std::string db = tmp / "rec.db";
  const auto s = launch_and_interrupt(tmp / "g.yaml", {"--record", db});
  CAPTURE(s.out);
  CHECK(s.code == 0);
  CHECK(s.took_s < kStopRuleS);
  CHECK(s.out.find("killed after") == std::string::npos);
  CHECK(node(s.summary, "fires_record")["state"] == "finished");
  CHECK(node(s.summary, "fires_record")["exit_code"] == 0);
  const auto info = test::run_tool("fires", {"info", db, "--json"}, 30);
  REQUIRE_MESSAGE(info.code == 0, info.output);
  const json j = last_json_line(info.output);
  CHECK(j["closed_cleanly"] == true);
  for (const char* id : {"counter", "relay"}) {
    const auto& t = recorded(j, std::string(id) + "/out");
    CAPTURE(t.dump());
    REQUIRE(t["published"].is_number());
    const std::uint64_t stored = t["messages"], lost = t["lost"], overflow = t["overflow"], published = t["published"];
    CHECK(published > 500);  // a second at 1 kHz
    CHECK(stored + lost + overflow == published);
    CHECK(published == published_by(s.summary, id));  // the publisher's own final count
  }
}

TEST_CASE("--record with a node hung at stop: the recorder still finishes in the budget, that stream's count unknown") {
  // The recorder's shares of the budget are proportional to it: it stops after a third at the
  // latest and waits a third of the rest for the relay's end, then writes its file. With 1.5 s that
  // leaves it ~0.6 s for a final commit of tens of ms; with 4 s, as here, ~1.8 s, so a loaded
  // machine's stall does not get the recorder killed and the test shows the accounting alone.
  test::TempDir tmp;
  test::write_file(tmp / "g.yaml", graph("4"));
  const std::string db = tmp / "rec.db";
  const auto s = launch_and_interrupt(tmp / "g.yaml", {"--record", db, "--set", kHang});
  CAPTURE(s.out);
  CHECK(s.code == 3);
  CHECK(s.took_s < kHungStopS);
  CHECK(s.out.find("relay killed after 4.00 s at stop") != std::string::npos);
  CHECK(s.out.find("fires_record killed after") == std::string::npos);
  CHECK(node(s.summary, "fires_record")["exit_code"] == 0);
  const auto info = test::run_tool("fires", {"info", db, "--json"}, 30);
  REQUIRE_MESSAGE(info.code == 0, info.output);
  const json j = last_json_line(info.output);
  CHECK(j["closed_cleanly"] == true);
  const auto& counter = recorded(j, "counter/out");
  REQUIRE(counter["published"].is_number());
  const std::uint64_t stored = counter["messages"], lost = counter["lost"], overflow = counter["overflow"];
  CHECK(stored + lost + overflow == counter["published"].get<std::uint64_t>());
  CHECK(counter["published"] == published_by(s.summary, "counter"));
  const auto& relay = recorded(j, "relay/out");
  CHECK(relay["published"].is_null());  // no end, no final count: unknown, not guessed
  CHECK(relay["messages"].get<std::uint64_t>() > 500);
}
