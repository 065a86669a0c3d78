// config/demo.yaml for real: 5 s at 1 kHz through three processes with zero loss (the first
// message included), `fires tap --once` prints valid JSON, SIGINT ends everything in < 2 s.
#include <doctest/doctest.h>
#include <signal.h>

#include <nlohmann/json.hpp>

#include "fires/runtime/clock.hpp"
#include "fires/test/process.hpp"

using namespace fires;
using namespace fires::launch;
using namespace fires::runtime;
using nlohmann::json;

TEST_CASE("demo graph: 5000 messages at 1 kHz arrive complete and in order") {
  test::TempDir tmp;
  const auto ns = test::unique_namespace("demo");
  const std::string report = tmp / "report.json";
  test::Running launch({test::bin("fires"), "launch", test::source("config/demo.yaml"), "--namespace", ns, "--set",
                        "sink.report=" + report, "--json"});
  const int code = launch.wait_exit(60);
  CAPTURE(launch.output());
  REQUIRE(code == 0);
  const auto r = json::parse(test::read_file(report));
  CHECK(r["ok"] == true);
  CHECK(r["ended"] == true);
  CHECK(r["first_source_value"] == 0);  // the very first message arrived
  CHECK(r["values"]["received"] == 5000);
  CHECK(r["values"]["missing"] == 0);
  CHECK(r["values"]["out_of_order"] == 0);
  CHECK(r["seq"]["received"] == 5000);
  CHECK(r["seq"]["missing"] == 0);
  const auto summary = test::last_json_line(launch.output());
  CHECK(summary["exit_code"] == 0);
  int inputs = 0;
  for (const auto& t : summary["topics"]) {
    CHECK(t["drops"] == 0);
    CHECK(t["rejected"] == 0);
    if (t["direction"] == "in") {
      ++inputs;
      CHECK(t["messages"] == 5000);
    }
  }
  CHECK(inputs == 2);
}

TEST_CASE("tap --once prints one message as JSON; SIGINT stops the graph within 2 s") {
  const auto ns = test::unique_namespace("tap");
  test::Running launch({test::bin("fires"), "launch", test::source("config/demo.yaml"), "--namespace", ns, "--set",
                        "counter.count=0", "--set", "sink.expect_count=0"});
  REQUIRE(launch.wait_for_output("graph ready", 20));

  auto r = run_capture({test::bin("fires"), "tap", "relay/out", "--once", "--namespace", ns}, 20);
  CAPTURE(r.err);
  REQUIRE(r.exit_code() == 0);
  const auto j = json::parse(r.out);  // exactly one JSON document
  CHECK(j["topic"] == "relay/out");
  CHECK(j["type"] == "fires.msgs.Counter");
  CHECK(j["origin"] == "relay");
  CHECK(j["data"]["hops"] == 1);
  CHECK(j["data"]["value"].get<std::uint64_t>() == 2 * j["data"]["source_value"].get<std::uint64_t>() + 1);
  CHECK(j["latency_s"].get<double>() >= 0);

  r = run_capture({test::bin("fires"), "tap", "counter/_stats", "--once", "--namespace", ns}, 20);
  REQUIRE(r.exit_code() == 0);
  const auto counter_stats = json::parse(r.out)["data"];
  CHECK(counter_stats["node"] == "counter");
  r = run_capture({test::bin("fires"), "tap", "sink/_stats", "--once", "--namespace", ns}, 20);
  REQUIRE(r.exit_code() == 0);
  const auto sink_stats = json::parse(r.out)["data"];
  // Every node of the launch shares one start epoch (the simulators' common motion clock).
  CHECK(counter_stats["graph_start_ns"].get<std::int64_t>() > 0);
  CHECK(sink_stats["graph_start_ns"] == counter_stats["graph_start_ns"]);

  r = run_capture({test::bin("fires"), "tap", "counter/outt", "--once", "--namespace", ns}, 20);
  CHECK(r.exit_code() == 2);
  CHECK(r.err.find("did you mean 'counter/out'") != std::string::npos);

  const auto pids = test::launcher_pids(launch.output());
  REQUIRE(pids.size() == 3);
  const auto t0 = now_ns();
  launch.signal(SIGINT);
  const int code = launch.wait_exit(10);
  const double took = ns_to_s(now_ns() - t0);
  CAPTURE(launch.output());
  CHECK(code == 0);
  CHECK(took < 2.0);
  for (const auto& [id, list] : pids)
    for (pid_t p : list) CHECK_MESSAGE(!test::pid_alive(p), id << " (pid " << p << ") survived the launcher");
}

TEST_CASE("a second launch of the same namespace is refused") {
  const auto ns = test::unique_namespace("dup");
  test::Running first(
      {test::bin("fires"), "launch", test::source("config/demo.yaml"), "--namespace", ns, "--set", "counter.count=0"});
  REQUIRE(first.wait_for_output("graph ready", 20));
  const auto r = run_capture({test::bin("fires"), "launch", test::source("config/demo.yaml"), "--namespace", ns}, 20);
  CHECK(r.exit_code() == 2);
  CHECK(r.err.find("already running in namespace '" + ns + "'") != std::string::npos);
  first.signal(SIGTERM);
  CHECK(first.wait_exit(10) == 0);
}
