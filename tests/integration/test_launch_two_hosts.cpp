// One graph split over two launchers (hosts 'rig' and 'desk', both 127.0.0.1): the counter on
// one, relay and sink on the other; data crosses over tcp on loopback.
#include <doctest/doctest.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "fires/graph_file/graph_file.hpp"
#include "fires/test/process.hpp"

using namespace fires;
using namespace fires::runtime;
using namespace fires::launch;

TEST_CASE("two launchers, one graph, tcp on 127.0.0.1") {
  test::TempDir tmp;
  const auto ns = test::unique_namespace("hosts");
  const int base = 41000 + (::getpid() % 2000) * 10;
  const std::string report = tmp / "report.json";
  const std::string graph_text = R"(
graph: twohosts
tcp_base_port: )" + std::to_string(base) +
                                 R"(
hosts:
  rig: {address: 127.0.0.1}
  desk: {address: 127.0.0.1}
nodes:
  - id: counter
    host: rig
    executable: fires-demo-counter
    params: {rate_hz: 500, count: 1000}
    outputs: {out: Counter}
  - id: relay
    host: desk
    executable: fires-demo-relay
    inputs: {in: counter/out}
    outputs: {out: Counter}
  - id: sink
    host: desk
    executable: fires-demo-sink
    params: {expect_count: 1000, report: ")" +
                                 report + R"("}
    inputs: {in: relay/out}
)";
  const std::string path = tmp / "twohosts.yaml";
  test::write_file(path, graph_text);

  graph_file::Diagnostics d;
  auto g = graph_file::load_graph(path, d);
  REQUIRE(d.ok());
  CHECK(graph_file::output_endpoint(g, "counter", "out").connect == "tcp://127.0.0.1:" + std::to_string(base));
  CHECK(graph_file::output_endpoint(g, "relay", "out").connect.starts_with("ipc://"));

  test::Running desk({test::bin("fires"), "launch", path, "--host", "desk", "--namespace", ns});
  ::usleep(300'000);  // order does not matter; start the consumers first to show it
  test::Running rig({test::bin("fires"), "launch", path, "--host", "rig", "--namespace", ns});
  const int rig_code = rig.wait_exit(60);
  const int desk_code = desk.wait_exit(60);
  CAPTURE(rig.output());
  CAPTURE(desk.output());
  CHECK(rig_code == 0);
  CHECK(desk_code == 0);
  CHECK(rig.output().find("started counter") != std::string::npos);
  CHECK(rig.output().find("started relay") == std::string::npos);
  CHECK(desk.output().find("started relay") != std::string::npos);
  const auto r = nlohmann::json::parse(test::read_file(report));
  CHECK(r["ok"] == true);
  CHECK(r["values"]["received"] == 1000);
  CHECK(r["first_source_value"] == 0);
}

TEST_CASE("--host names a host the graph does not declare") {
  const auto r = run_capture({test::bin("fires"), "launch", test::source("config/demo.yaml"), "--host", "nowhere"}, 20);
  CHECK(r.exit_code() == 2);
  CHECK(r.err.find("--host 'nowhere' is not declared") != std::string::npos);
}
