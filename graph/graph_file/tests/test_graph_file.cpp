// Graph files without processes: parameters, --set/--replace, endpoints, one node's configuration.
#include <doctest/doctest.h>

#include "fires/graph_file/graph_file.hpp"
#include "fires/msgs/messages.hpp"

using namespace fires;
using namespace fires::runtime;
namespace m = fires::msgs;

namespace {

const char* kPair = R"(
graph: pair
nodes:
  - id: src
    executable: x
    outputs: {out: Counter}
  - id: sink
    executable: x
    inputs: {in: src/out}
)";

}  // namespace

TEST_CASE("parameters: defaults, graph values, and clear errors") {
  NodeInterface i("p", "params");
  i.param("rate", 1.5, "")
      .param("n", 3, "")
      .param("name", "x", "")
      .param("on", false, "")
      .param("v", std::vector<double>{1, 2}, "");
  graph_file::Diagnostics d;
  auto g = graph_file::parse_graph(R"(
nodes:
  - id: a
    executable: x
    params: {rate: 2, name: hello, v: [3, 4, 5]}
  - id: b
    executable: x
    params: {rate: fast}
  - id: c
    executable: x
    params: {nn: 1}
)",
                                   "p.yaml", d);
  REQUIRE(d.ok());
  graph_file::Diagnostics pd;
  const auto p = graph_file::resolve_params(*g.find_node("a"), i, pd);
  CHECK(pd.ok());
  CHECK(p.get<double>("rate") == 2.0);
  CHECK(p.get<int>("n") == 3);
  CHECK(p.get<std::string>("name") == "hello");
  CHECK(p.get<bool>("on") == false);
  CHECK(p.get<std::vector<double>>("v").size() == 3);
  graph_file::Diagnostics bad_type;
  bad_type.file = "p.yaml";
  const auto pb = graph_file::resolve_params(*g.find_node("b"), i, bad_type);
  CHECK(bad_type.summary() == "parameter 'rate' of node 'b' must be a number, got 'fast'");
  CAPTURE(bad_type.format());
  CHECK(bad_type.format().starts_with("p.yaml:8:14:"));  // at the parameter's key
  CHECK(pb.get<double>("rate") == 1.5);                  // the default stays
  graph_file::Diagnostics unknown;
  graph_file::resolve_params(*g.find_node("c"), i, unknown);
  CHECK(unknown.summary() == "node 'c' has no parameter 'nn' (did you mean 'n'?)");
  CHECK_THROWS_AS(p.get<int>("rate"), std::logic_error);
}

TEST_CASE("--set and --replace edit the graph or say why not") {
  graph_file::Diagnostics d;
  auto g = graph_file::parse_graph(kPair, "pair.yaml", d);
  REQUIRE(d.ok());
  graph_file::Diagnostics ok;
  CHECK(graph_file::apply_set(g, "src.rate_hz=20", ok));
  CHECK(g.find_node("src")->params["rate_hz"].as<double>() == 20);
  graph_file::Diagnostics typo, malformed;
  CHECK_FALSE(graph_file::apply_set(g, "srcc.rate_hz=20", typo));
  CHECK(typo.summary() == "--set 'srcc.rate_hz=20': no node 'srcc' in the graph (did you mean 'src'?)");
  CHECK_FALSE(graph_file::apply_set(g, "rate_hz", malformed));
  CHECK(malformed.summary() == "--set 'rate_hz': expected NODE.PARAM=VALUE");
  CHECK(graph_file::apply_replace(g, "src=/bin/other --flag", ok));
  CHECK(ok.ok());
  CHECK(g.find_node("src")->executable == "/bin/other");
  CHECK(g.find_node("src")->args == std::vector<std::string>{"--flag"});
  // The serialised graph reads back the same.
  graph_file::Diagnostics d2;
  auto back = graph_file::parse_graph(graph_file::to_yaml(g), "back.yaml", d2);
  REQUIRE_MESSAGE(d2.ok(), d2.format());
  CHECK(back.find_node("src")->executable == "/bin/other");
  CHECK(back.find_node("sink")->inputs.at(0).from == "src/out");
}

TEST_CASE("endpoints: ipc by default, tcp on loopback across hosts, explicit overrides") {
  graph_file::Diagnostics d;
  auto g = graph_file::parse_graph(R"(
graph: hosts
tcp_base_port: 47300
hosts:
  a: {address: 127.0.0.1}
  b: {address: 10.1.2.3, bind: 0.0.0.0}
nodes:
  - id: src
    host: a
    executable: x
    outputs: {out: Counter, side: {type: Counter, endpoint: "tcp://*:47999"}}
  - id: sink
    host: b
    executable: x
    inputs: {in: src/out}
    outputs: {out: Counter}
  - id: local
    host: b
    executable: x
    inputs: {in: sink/out}
)",
                                   "h.yaml", d);
  REQUIRE(d.ok());
  auto e = graph_file::output_endpoint(g, "src", "out");
  CHECK(e.bind == "tcp://127.0.0.1:47300");
  CHECK(e.connect == "tcp://127.0.0.1:47300");
  e = graph_file::output_endpoint(g, "src", "side");
  CHECK(e.bind == "tcp://*:47999");
  CHECK(e.connect == "tcp://127.0.0.1:47999");
  e = graph_file::output_endpoint(g, "sink", "out");  // both ends on host b: ipc
  CHECK(e.bind.starts_with("ipc://"));
  CHECK(graph_file::subscribers_of(g, "src", "out") == std::vector<std::string>{"sink/in"});
}

TEST_CASE("node_config: ports with endpoints and types, the implicit outputs, and every problem at its place") {
  NodeInterface src("src", "source");
  src.output<m::Counter>("out", "").output<m::Counter>("extra", "declared by the executable only");
  NodeInterface sink("sink", "sink");
  sink.input<m::Counter>("in", "").param("n", 7, "");
  graph_file::Diagnostics d;
  auto g = graph_file::parse_graph(R"(
graph: pair
heartbeat_interval: 0.1
nodes:
  - id: src
    executable: x
    restart_policy: always
    outputs: {out: Counter}
  - id: sink
    executable: x
    params: {n: 3}
    inputs: {in: {from: src/out, policy: keep_last, depth: 4, input_timeout: 2s}}
)",
                                   "pair.yaml", d);
  REQUIRE(d.ok());
  const auto s = graph_file::node_config(g, "src", src, d);
  REQUIRE_MESSAGE(d.ok(), d.format());
  REQUIRE(s.outputs.size() == 4);
  CHECK(s.outputs[0].name == "out");
  CHECK(s.outputs[0].endpoint == graph_file::output_endpoint(g, "src", "out").bind);
  CHECK(s.outputs[0].subscribers == std::vector<std::string>{"sink/in"});
  CHECK(s.outputs[1].name == "extra");
  CHECK(s.outputs[1].type == "fires.msgs.Counter");
  CHECK(s.outputs[2].name == kStatsOutput);
  CHECK(s.outputs[3].name == kDiagOutput);
  CHECK(s.heartbeat_interval_s == doctest::Approx(0.1));
  CHECK_FALSE(s.end_streams_on_exit);  // restart_policy always

  const auto k = graph_file::node_config(g, "sink", sink, d);
  REQUIRE(d.ok());
  CHECK(k.params.get<int>("n") == 3);
  REQUIRE(k.inputs.size() == 1);
  CHECK(k.inputs[0].topic == "src/out");
  CHECK(k.inputs[0].publisher == "src");
  CHECK(k.inputs[0].endpoint == graph_file::output_endpoint(g, "src", "out").connect);
  CHECK(k.inputs[0].policy == QueuePolicy::KeepLast);
  CHECK(k.inputs[0].depth == 4);
  CHECK(k.inputs[0].timeout_s == doctest::Approx(2.0));
  CHECK(k.end_streams_on_exit);

  graph_file::Diagnostics none;
  graph_file::node_config(g, "nosuch", sink, none);
  CHECK(none.summary() == "the graph 'pair.yaml' has no node 'nosuch'");
  // The sink's executable run in the source's place: no output 'out', and its required input
  // is not wired. Both are reported; the configuration is empty.
  graph_file::Diagnostics wrong;
  wrong.file = "pair.yaml";
  const auto w = graph_file::node_config(g, "src", sink, wrong);
  CHECK(wrong.problems.size() == 2);
  CHECK(wrong.summary().find("node 'src': this executable has no output 'out'") != std::string::npos);
  CHECK(wrong.summary().find("required input 'in' is not wired") != std::string::npos);
  CHECK(wrong.format().find("pair.yaml:8:") != std::string::npos);  // at the output
  CHECK(w.outputs.empty());
}
