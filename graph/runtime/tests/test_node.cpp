// The node runtime in one process: real ZeroMQ sockets between Node objects on threads. The
// configurations come from graph text through graph_file::node_config, as in a real node.
#include <doctest/doctest.h>

#include <atomic>
#include <cmath>
#include <thread>

#include "fires/graph_file/graph_file.hpp"
#include "fires/msgs/schema.hpp"
#include "fires/runtime/clock.hpp"
#include "fires/runtime/node.hpp"
#include "fires/runtime/wire.hpp"
#include "fires/test/support.hpp"

using namespace fires;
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

/// Node `id` of `g` as `iface` would run it.
NodeConfig config(const graph_file::GraphSpec& g, const std::string& id, const NodeInterface& iface) {
  graph_file::Diagnostics d;
  auto cfg = graph_file::node_config(g, id, iface, d);
  REQUIRE_MESSAGE(d.ok(), d.summary());
  return cfg;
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
  Node src(config(g, "src", source_iface()), source_iface());
  Node sink(config(g, "sink", sink_iface()), sink_iface());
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
  Node src(config(g, "src", source_iface()), source_iface());
  Node sink(config(g, "sink", sink_iface()), sink_iface());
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
  Node sink(config(g, "sink", sink_iface()), sink_iface());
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
  const auto flood_start = now_ns();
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
  // The whole time garbage could arrive, as measured: ~1.8 s on an idle machine, longer when the
  // sender or the sink is descheduled (a loaded machine, ASan) — the limit follows the clock.
  const double flood_s = ns_to_s(now_ns() - flood_start);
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
  // At most one line per second of flooding, plus the first.
  CAPTURE(flood_s);
  CHECK(rejected_diags >= 1);
  CHECK(rejected_diags <= 1 + static_cast<int>(std::ceil(flood_s)));
}

TEST_CASE("timers: periodic, one-shot, cancel") {
  auto g = parse(kPair);
  Node src(config(g, "src", source_iface()), source_iface());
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
  Node src(config(g, "src", source_iface()), source_iface());
  Node sink(config(g, "sink", sink_iface()), sink_iface());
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

// An in-process pair's end of stream (docs/runtime.md, "End of stream under backpressure"): the
// source's drain waits up to drain_timeout (10 s here) for every subscriber to acknowledge its end.
// Acknowledged or gone, it ends at once — measured 0.01-0.5 ms. The bound, 5 s, is half the
// drain_timeout: it holds with another heavy test beside this one (or under ASan), and a source
// that waited for the timeout instead (as both cases did before their fixes) fails it.
const char* kPairDrain10 = R"(
graph: pair
drain_timeout: 10
nodes:
  - id: src
    executable: x
    outputs: {out: Counter}
  - id: sink
    executable: x
    inputs: {in: src/out}
)";

TEST_CASE("in one process a source's end completes once its subscriber acknowledges it, far under drain_timeout") {
  auto g = parse(kPairDrain10);
  Node src(config(g, "src", source_iface()), source_iface());
  Node sink(config(g, "sink", sink_iface()), sink_iface());
  auto out = src.output<m::Counter>("out");
  std::int64_t end_begun = 0;
  src.on_start([&] {
    for (std::uint64_t i = 0; i < 200; ++i) {
      auto& b = out.builder();
      out.publish(m::CreateCounter(b, i, i), now_ns());
    }
    end_begun = now_ns();
    src.stop(0);
  });
  int got = 0;
  std::atomic<bool> sink_ended{false}, sink_returned{false};
  sink.on_message<m::Counter>("in", [&](const Message<m::Counter>&) { ++got; });
  // The sink reads the end and runs on, so only its acknowledgement can end the source's drain.
  sink.on_inputs_closed([&] { sink_ended = true; });
  std::thread ts([&] {
    sink.run();
    sink_returned = true;
  });
  const int src_code = src.run();
  const double drain_s = ns_to_s(now_ns() - end_begun);
  const bool sink_was_running = !sink_returned;
  sink.request_stop(0);
  ts.join();
  MESSAGE("the source's end took " << drain_s * 1e3 << " ms");
  CHECK(src_code == 0);
  CHECK(sink_ended);
  CHECK(sink_was_running);
  CHECK(got == 200);
  CHECK(drain_s < 5.0);
}

TEST_CASE("in one process a subscriber that finished first does not hold up its source's end") {
  auto g = parse(kPairDrain10);
  Node src(config(g, "src", source_iface()), source_iface());
  Node sink(config(g, "sink", sink_iface()), sink_iface());
  auto out = src.output<m::Counter>("out");
  std::atomic<bool> sink_returned{false};
  std::int64_t end_begun = 0;
  src.on_start([&] {
    auto& b = out.builder();
    out.publish(m::CreateCounter(b, std::uint64_t{0}, std::uint64_t{0}), now_ns());
    // Finish only once the sink has finished (its Node lives on, its socket open until it detaches).
    src.every(0.01, [&] {
      if (!sink_returned) return;
      end_begun = now_ns();
      src.stop(0);
    });
  });
  sink.on_message<m::Counter>("in", [&](const Message<m::Counter>&) { sink.stop(0); });
  std::thread ts([&] {
    sink.run();
    sink_returned = true;
  });
  const int src_code = src.run();
  const double drain_s = ns_to_s(now_ns() - end_begun);
  ts.join();
  MESSAGE("the source's end took " << drain_s * 1e3 << " ms");
  CHECK(src_code == 0);
  REQUIRE(end_begun > 0);
  CHECK(drain_s < 5.0);
}
