// The node runtime in one process: real ZeroMQ sockets between Node objects on threads.
#include <doctest/doctest.h>

#include <atomic>
#include <thread>

#include "fires/msgs/schema.hpp"
#include "fires/runtime/clock.hpp"
#include "fires/runtime/node.hpp"
#include "fires/runtime/wire.hpp"
#include "test_support.hpp"

using namespace fires;
using namespace fires::launch;
using namespace fires::runtime;
namespace m = fires::msgs;

namespace {

graph_file::GraphSpec parse(const std::string& text) {
  graph_file::Diagnostics d;
  auto g = graph_file::parse_graph(text, "inline.yaml", d);
  REQUIRE_MESSAGE(d.ok(), d.format());
  g.ns = test::unique_namespace("rt");
  return g;
}

NodeInterface source_iface() {
  NodeInterface i("src", "test source");
  i.output<m::Counter>("out", "counters");
  return i;
}

NodeInterface sink_iface() {
  NodeInterface i("sink", "test sink");
  i.input<m::Counter>("in", "counters").param("n", 0, "unused");
  return i;
}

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

/// Collects events of a side topic (e.g. node/_diag) in a background thread.
struct SideTap {
  SideTap(const graph_file::GraphSpec& g, const std::string& node, const std::string& output)
      : sub(node + "/" + output, graph_file::output_endpoint(g, node, output).connect, "", "tap/in") {}
  runtime::TopicSubscriber sub;
};

}  // namespace

TEST_CASE("a source starts only when its subscriber is connected and nothing is lost") {
  auto g = parse(kPair);
  Node src(g, "src", source_iface());
  Node sink(g, "sink", sink_iface());
  std::vector<std::uint64_t> got;
  auto out = src.output<m::Counter>("out");
  src.on_start([&] {
    for (std::uint64_t i = 0; i < 500; ++i) {
      auto& b = out.builder();
      out.publish(m::CreateCounter(b, i, i), now_ns());
    }
    src.stop(0);
  });
  sink.on_message<m::Counter>("in", [&](const Message<m::Counter>& msg) {
    CHECK(msg.info.seq == msg->value());
    CHECK(msg.info.origin == "src");
    got.push_back(msg->value());
  });
  int sink_code = -1, src_code = -1;
  std::thread ts([&] { sink_code = sink.run(); });  // ends by itself on end-of-stream
  std::thread tp([&] { src_code = src.run(); });
  tp.join();
  ts.join();
  CHECK(src_code == 0);
  CHECK(sink_code == 0);
  REQUIRE(got.size() == 500);
  for (std::uint64_t i = 0; i < 500; ++i) CHECK(got[i] == i);
}

TEST_CASE("keep_last hands a slow consumer only the newest message and counts the rest") {
  auto g = parse(R"(
graph: kl
nodes:
  - id: src
    executable: x
    outputs: {out: Counter}
  - id: sink
    executable: x
    inputs: {in: {from: src/out, policy: keep_last, depth: 1}}
)");
  Node src(g, "src", source_iface());
  Node sink(g, "sink", sink_iface());
  auto out = src.output<m::Counter>("out");
  src.on_start([&] {
    for (std::uint64_t i = 0; i < 200; ++i) {
      auto& b = out.builder();
      out.publish(m::CreateCounter(b, i, i), now_ns());
    }
    src.stop(0);
  });
  std::vector<std::uint64_t> got;
  sink.on_message<m::Counter>("in", [&](const Message<m::Counter>& msg) {
    got.push_back(msg->value());
    std::this_thread::sleep_for(std::chrono::milliseconds(20));  // slower than the source
  });
  std::thread ts([&] { sink.run(); });
  std::thread tp([&] { src.run(); });
  tp.join();
  ts.join();
  REQUIRE(!got.empty());
  CHECK(got.size() < 50);
  CHECK(got.back() == 199);  // the newest always arrives
  for (std::size_t i = 1; i < got.size(); ++i) CHECK(got[i] > got[i - 1]);
}

TEST_CASE("garbage on an input is dropped, counted, and logged at most once per second") {
  auto g = parse(kPair);
  Node sink(g, "sink", sink_iface());
  // A hostile publisher in place of 'src'.
  zmq::socket_t evil(runtime::context(), zmq::socket_type::xpub);
  evil.bind(graph_file::output_endpoint(g, "src", "out").bind);
  SideTap diag(g, "sink", "_diag");
  int handled = 0;
  sink.on_message<m::Counter>("in", [&](const Message<m::Counter>&) { ++handled; });
  std::thread ts([&] { sink.run(); });

  // Wait for the sink's subscription, then flood for ~1.5 s.
  zmq::message_t s;
  REQUIRE(evil.recv(s));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const int sent = 3000;
  for (int i = 0; i < sent; ++i) {
    const std::string junk = "junk" + std::to_string(i);
    evil.send(zmq::buffer(std::string("src/out")), zmq::send_flags::sndmore);
    evil.send(zmq::buffer(junk), zmq::send_flags::sndmore);
    evil.send(zmq::buffer(junk), zmq::send_flags::none);
    if (i % 200 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  sink.request_stop(0);
  ts.join();
  CHECK(handled == 0);
  int rejected_diags = 0;
  while (auto ev = diag.sub.receive()) {
    if (ev->kind != runtime::EventKind::Data) continue;
    const auto* d = flatbuffers::GetRoot<m::Diagnostic>(ev->data->payload);
    if (d->code()->str() == "message_rejected") {
      ++rejected_diags;
      CHECK(d->text()->str().find("truncated or corrupt envelope") != std::string::npos);
    }
  }
  // ~1.6 s of flooding: at most one line per second (plus the first).
  CHECK(rejected_diags >= 1);
  CHECK(rejected_diags <= 3);
}

TEST_CASE("timers: periodic, one-shot, cancel") {
  auto g = parse(kPair);
  Node src(g, "src", source_iface());
  int ticks = 0, once = 0, cancelled = 0;
  src.every(0.01, [&] { ++ticks; });
  src.after(0.05, [&] { ++once; });
  const int id = src.after(0.08, [&] { ++cancelled; });
  src.cancel(id);
  src.after(0.2, [&] { src.stop(0); });
  CHECK(src.run() == 0);
  CHECK(ticks >= 15);
  CHECK(ticks <= 21);
  CHECK(once == 1);
  CHECK(cancelled == 0);
}

TEST_CASE("an input that falls silent raises input_timeout once") {
  auto g = parse(R"(
graph: to
nodes:
  - id: src
    executable: x
    outputs: {out: Counter}
  - id: sink
    executable: x
    inputs: {in: {from: src/out, input_timeout: 100ms}}
)");
  Node src(g, "src", source_iface());
  Node sink(g, "sink", sink_iface());
  std::vector<std::string> timeouts;
  sink.on_input_timeout([&](const std::string& input, double silent) {
    timeouts.push_back(input);
    CHECK(silent >= 0.1);
  });
  sink.after(0.5, [&] { sink.stop(0); });
  src.after(0.6, [&] { src.stop(0); });
  std::thread tp([&] { src.run(); });
  sink.run();
  tp.join();
  REQUIRE(timeouts.size() == 1);
  CHECK(timeouts[0] == "in");
}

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
  const auto p = graph_file::resolve_params(*g.find_node("a"), i);
  CHECK(p.get<double>("rate") == 2.0);
  CHECK(p.get<int>("n") == 3);
  CHECK(p.get<std::string>("name") == "hello");
  CHECK(p.get<bool>("on") == false);
  CHECK(p.get<std::vector<double>>("v").size() == 3);
  CHECK_THROWS_WITH_AS(graph_file::resolve_params(*g.find_node("b"), i),
                       "parameter 'rate' of node 'b' must be a number, got 'fast'", std::invalid_argument);
  CHECK_THROWS_WITH_AS(graph_file::resolve_params(*g.find_node("c"), i),
                       "node 'c' has no parameter 'nn' (did you mean 'n'?)", std::invalid_argument);
  CHECK_THROWS_AS(p.get<int>("rate"), std::logic_error);
}

TEST_CASE("--set and --replace edit the graph or say why not") {
  graph_file::Diagnostics d;
  auto g = graph_file::parse_graph(kPair, "pair.yaml", d);
  REQUIRE(d.ok());
  CHECK(graph_file::apply_set(g, "src.rate_hz=20").empty());
  CHECK(g.find_node("src")->params["rate_hz"].as<double>() == 20);
  CHECK(graph_file::apply_set(g, "srcc.rate_hz=20").find("did you mean 'src'") != std::string::npos);
  CHECK(graph_file::apply_set(g, "rate_hz").find("expected NODE.PARAM=VALUE") != std::string::npos);
  CHECK(graph_file::apply_replace(g, "src=/bin/other --flag").empty());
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
