// The end of a stream under backpressure (docs/runtime.md): a fast source finishes while a
// deliberately slow subscriber is seconds behind. The subscriber gets every message or counts
// exactly the ones it did not (received + counted lost == published), its input ends, the graph
// exits 0 and no process is left; SIGINT still stops everything within 2 s.
#include <doctest/doctest.h>
#include <signal.h>
#include <unistd.h>

#include <nlohmann/json.hpp>
#include <regex>

#include "fires/runtime/clock.hpp"
#include "fires/test/process.hpp"
#include "fires/test/support.hpp"

using namespace fires;
using namespace fires::runtime;
using fires::test::last_json_line;
using nlohmann::json;

namespace {
// Seconds of the day of the first line containing `text` ("HH:MM:SS.mmm [node] ..."), or -1.
double line_time(const std::string& out, const std::string& text) {
  std::istringstream ss(out);
  static const std::regex stamp(R"(^(\d\d):(\d\d):(\d\d\.\d\d\d) )");
  for (std::string l; std::getline(ss, l);) {
    std::smatch m;
    if (l.find(text) != std::string::npos && std::regex_search(l, m, stamp))
      return std::stoi(m[1]) * 3600.0 + std::stoi(m[2]) * 60.0 + std::stod(m[3]);
  }
  return -1;
}

const json* topic(const json& summary, const std::string& node, const std::string& dir) {
  for (const auto& t : summary["topics"])
    if (t["node"] == node && t["direction"] == dir && t["name"] == (dir == "in" ? "in" : "out")) return &t;
  return nullptr;
}

struct Variant {
  int count = 1000;
  int payload_bytes = 4096;
  int counter_hwm = 0;         // 0 = default (1000)
  int sink_depth = 0;          // 0 = default (1000)
  double drain_timeout_s = 0;  // 0 = default (10 s)
  double delay_s = 0.005;
  double stay_s = 0;  // the subscriber runs on this long after its input ended
};

std::string graph_yaml(const Variant& v) {
  std::string y = "graph: slow-subscriber\n";
  if (v.drain_timeout_s > 0) y += "drain_timeout: " + std::to_string(v.drain_timeout_s) + "\n";
  y +=
      "nodes:\n"
      "  - id: counter\n"
      "    executable: fires-demo-counter\n"
      "    params: {rate_hz: 2000, count: " +
      std::to_string(v.count) + ", payload_bytes: " + std::to_string(v.payload_bytes) +
      "}\n"
      "    outputs: {out: " +
      (v.counter_hwm ? "{type: Counter, hwm: " + std::to_string(v.counter_hwm) + "}" : std::string("Counter")) +
      "}\n"
      "  - id: slow\n"
      "    executable: fires-test-slow-sink\n"
      "    params: {delay_s: " +
      std::to_string(v.delay_s) + ", stay_s: " + std::to_string(v.stay_s) +
      "}\n"
      "    inputs: {in: " +
      (v.sink_depth ? "{from: counter/out, depth: " + std::to_string(v.sink_depth) + "}" : std::string("counter/out")) +
      "}\n";
  return y;
}

struct Outcome {
  int code = -1;
  double wall_s = 0;
  std::string out;
  json summary, report;
  std::map<std::string, std::vector<pid_t>> pids;
};

Outcome run_graph(const std::string& graph, const std::string& report, double timeout_s) {
  const auto ns = test::unique_namespace("eos");
  Outcome o;
  const auto t0 = now_ns();
  test::Running launch(
      {test::bin("fires"), "launch", graph, "--namespace", ns, "--set", "slow.report=" + report, "--json"});
  o.code = launch.wait_exit(timeout_s);
  o.wall_s = ns_to_s(now_ns() - t0);
  o.out = launch.output();
  o.pids = test::launcher_pids(o.out);
  if (o.code >= 0) o.summary = last_json_line(o.out);
  o.report = json::parse(test::read_file(report));
  return o;
}

void check_finished_cleanly(const Outcome& o) {
  CHECK(o.code == 0);
  CHECK(o.summary["exit_code"] == 0);
  CHECK(o.report["ended"] == true);  // the input ended (on_inputs_closed), not a stop
  CHECK(o.report["out_of_order"] == 0);
  CHECK(o.out.find("slow finished (exit code 0)") != std::string::npos);
  CHECK(o.out.find("counter finished (exit code 0)") != std::string::npos);
  for (const auto& [id, list] : o.pids)
    for (pid_t p : list) CHECK_MESSAGE(!test::pid_alive(p), id << " (pid " << p << ") survived");
}
}  // namespace

TEST_CASE("a subscriber seconds behind a finished source receives every message, and its input ends") {
  test::TempDir tmp;
  const auto o = run_graph(test::source("tests/runtime/graphs/slow-subscriber.yaml"), tmp / "report.json", 60);
  CAPTURE(o.out);
  check_finished_cleanly(o);
  const double emitted = line_time(o.out, "emitted 1000 messages"), reported = line_time(o.out, "report: ");
  REQUIRE(emitted >= 0);
  REQUIRE(reported >= 0);
  const double behind = std::fmod(reported - emitted + 86400.0, 86400.0);
  MESSAGE("the subscriber read its last message " << behind << " s after the source emitted it; wall " << o.wall_s
                                                  << " s");
  CHECK(behind > 2.5);  // 1000 x 5 ms of sleeping against 0.5 s of emitting
  CHECK(o.report["received"] == 1000);
  const auto* in = topic(o.summary, "slow", "in");
  const auto* out = topic(o.summary, "counter", "out");
  REQUIRE(in);
  REQUIRE(out);
  CHECK((*out)["messages"] == 1000);
  CHECK((*in)["messages"] == 1000);
  CHECK((*in)["drops"] == 0);
  CHECK(o.out.find("end of stream from counter/out") != std::string::npos);
}

TEST_CASE("messages dropped at full queues are counted exactly, and the end of stream still arrives") {
  // 20-message queues on both sides: most of the stream is dropped at the publisher's
  // high-water mark while the subscriber sleeps; the end of stream waits for room instead.
  test::TempDir tmp;
  Variant v;
  v.counter_hwm = 20;
  v.sink_depth = 20;
  test::write_file(tmp / "g.yaml", graph_yaml(v));
  const auto o = run_graph(tmp / "g.yaml", tmp / "report.json", 60);
  CAPTURE(o.out);
  check_finished_cleanly(o);
  const auto* in = topic(o.summary, "slow", "in");
  REQUIRE(in);
  const std::uint64_t received = o.report["received"], drops = (*in)["drops"];
  MESSAGE("received " << received << ", counted lost " << drops << " of 1000");
  CHECK((*in)["messages"] == received);
  CHECK(drops > 0);
  CHECK(received + drops == 1000);
  CHECK(o.out.find("end of stream from counter/out") != std::string::npos);  // in band, not announced
  CHECK(o.out.find("without its end of stream reaching this node") == std::string::npos);
}

TEST_CASE("a subscriber further behind than drain_timeout ends once the launcher announces the final count") {
  // The source waits 0.5 s for the subscriber to read its end of stream, then exits with most
  // of the stream still queued on its side (2000-message queue, the subscriber's only 50): the
  // queued tail and the end of stream are lost. The launcher tells the subscriber the count, so
  // its input ends anyway with the tail counted as lost.
  test::TempDir tmp;
  Variant v;
  v.counter_hwm = 2000;
  v.sink_depth = 50;
  v.drain_timeout_s = 0.5;
  test::write_file(tmp / "g.yaml", graph_yaml(v));
  const auto o = run_graph(tmp / "g.yaml", tmp / "report.json", 60);
  CAPTURE(o.out);
  check_finished_cleanly(o);
  const auto* in = topic(o.summary, "slow", "in");
  REQUIRE(in);
  const std::uint64_t received = o.report["received"], drops = (*in)["drops"];
  MESSAGE("received " << received << ", counted lost " << drops << " of 1000; wall " << o.wall_s << " s");
  CHECK((*in)["messages"] == received);
  CHECK(drops > 0);
  CHECK(received + drops == 1000);
  CHECK(o.out.find("subscriber(s) had not read the end of stream") != std::string::npos);
  CHECK(o.out.find("input 'in': counter/out finished after 1000 message(s) without its end of stream reaching") !=
        std::string::npos);
  CHECK(o.wall_s < 20);
}

TEST_CASE("a source finishes once its subscriber acknowledged the end, though the subscriber runs on") {
  // The subscriber reads the whole stream and its end, then stays up 6 s. The source must exit as
  // soon as the acknowledgement (a subscription on the same socket) reaches it, not when the
  // subscriber's exit closes the socket nor after drain_timeout (default 10 s). Before the fix the
  // acknowledgement never matched (a hex escape swallowed its prefix's letter), so the source left
  // only at the subscriber's exit, 6 s after the end. Measured with the fix: a few milliseconds.
  // The bound, 3 s, is half the stay: it holds on a loaded machine or under ASan (the ack needs
  // one socket round trip and the launcher one reap) and still fails without the acknowledgement.
  test::TempDir tmp;
  Variant v;
  v.count = 200;
  v.delay_s = 0;
  v.stay_s = 6;
  test::write_file(tmp / "g.yaml", graph_yaml(v));
  const auto o = run_graph(tmp / "g.yaml", tmp / "report.json", 60);
  CAPTURE(o.out);
  check_finished_cleanly(o);
  CHECK(o.report["received"] == 200);
  const double ended = line_time(o.out, "end of stream from counter/out");
  const double source_gone = line_time(o.out, "counter finished (exit code 0)");
  const double sink_gone = line_time(o.out, "slow finished (exit code 0)");
  REQUIRE(ended >= 0);
  REQUIRE(source_gone >= 0);
  REQUIRE(sink_gone >= 0);
  const double source_after = std::fmod(source_gone - ended + 86400.0, 86400.0);
  const double sink_after = std::fmod(sink_gone - ended + 86400.0, 86400.0);
  MESSAGE("after the subscriber read the end: source exited " << source_after << " s, subscriber " << sink_after
                                                              << " s later");
  CHECK(source_after < 3.0);
  CHECK(sink_after > 5.0);  // it really ran on: the acknowledgement, not its exit, ended the drain
  CHECK(o.out.find("had not read the end of stream") == std::string::npos);
}

TEST_CASE("SIGINT stops a graph whose subscriber is far behind within 2 s") {
  test::TempDir tmp;
  const auto ns = test::unique_namespace("eosint");
  test::Running launch({test::bin("fires"), "launch", test::source("tests/runtime/graphs/slow-subscriber.yaml"),
                        "--namespace", ns, "--set", "counter.count=0", "--set", "slow.delay_s=0.002", "--set",
                        "slow.report=" + (tmp / "report.json")});
  REQUIRE_MESSAGE(launch.wait_for_output("starting sources", 20), launch.output());
  ::usleep(1'500'000);  // 3000 messages emitted, about 750 read
  const auto pids = test::launcher_pids(launch.output());
  const auto t0 = now_ns();
  launch.signal(SIGINT);
  const int code = launch.wait_exit(10);
  const double took = ns_to_s(now_ns() - t0);
  CAPTURE(launch.output());
  MESSAGE("stopped in " << took << " s");
  CHECK(code == 0);
  CHECK(took < 2.0);
  for (const auto& [id, list] : pids)
    for (pid_t p : list) CHECK_MESSAGE(!test::pid_alive(p), id << " (pid " << p << ") survived");
}
