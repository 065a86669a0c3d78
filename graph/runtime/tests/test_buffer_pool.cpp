// Large messages handed to ZeroMQ without a copy (buffer_pool.hpp): blocks are recycled, every
// byte arrives as built, and every block comes back once ZeroMQ has sent it (the CI also runs
// this under ASan+UBSan, whose leak check covers the node path, where the pool is internal).
#include <doctest/doctest.h>

#include <cstring>
#include <thread>

#include "fires/graph_file/graph_file.hpp"
#include "fires/runtime/buffer_pool.hpp"
#include "fires/runtime/clock.hpp"
#include "fires/runtime/node.hpp"
#include "fires/runtime/wire.hpp"
#include "fires/test/support.hpp"

using namespace fires;
using namespace fires::runtime;
namespace m = fires::msgs;

namespace {

/// Message i's padding is kBase shifted by i % 251 bytes: neighbouring messages differ, and filling
/// and checking are a memcpy and a memcmp (fast under ASan too).
const std::vector<std::uint8_t>& base() {
  static const std::vector<std::uint8_t> b = [] {
    std::vector<std::uint8_t> v(400'000);
    for (std::size_t j = 0; j < v.size(); ++j) v[j] = static_cast<std::uint8_t>((j * 131u + (j >> 9)) & 0xffu);
    return v;
  }();
  return b;
}
const std::uint8_t* pattern(std::uint64_t i) { return base().data() + i % 251; }

/// Builds message `i` (a Counter with `size` ≤ 399,000 bytes of padding) in `b`.
flatbuffers::Offset<m::Counter> counter(flatbuffers::FlatBufferBuilder& b, std::uint64_t i, std::size_t size) {
  std::uint8_t* p = nullptr;
  const auto pad = b.CreateUninitializedVector(size, 1, &p);
  std::memcpy(p, pattern(i), size);
  return m::CreateCounter(b, i, i, 0, pad);
}

void build(flatbuffers::FlatBufferBuilder& b, std::uint64_t i, std::size_t size) { b.Finish(counter(b, i, size)); }

/// The padding of `c` is exactly message `i`'s.
bool padding_intact(const m::Counter& c, std::uint64_t i, std::size_t size) {
  return c.padding() && c.padding()->size() == size && std::memcmp(c.padding()->data(), pattern(i), size) == 0;
}

graph_file::GraphSpec parse(const std::string& text) {
  graph_file::Diagnostics d;
  auto g = graph_file::parse_graph(text, "inline.yaml", d);
  REQUIRE_MESSAGE(d.ok(), d.format());
  g.ns = test::unique_namespace("pool");
  return g;
}

NodeConfig config(const graph_file::GraphSpec& g, const std::string& id, const NodeInterface& iface) {
  graph_file::Diagnostics d;
  auto cfg = graph_file::node_config(g, id, iface, d);
  REQUIRE_MESSAGE(d.ok(), d.summary());
  return cfg;
}

}  // namespace

TEST_CASE("a pool hands out aligned blocks and reuses the smallest that fits") {
  auto pool = BufferPool::create(2);
  auto* a = pool->take(1000);
  auto* b = pool->take(5000);
  CHECK(reinterpret_cast<std::uintptr_t>(a) % 16 == 0);
  CHECK(reinterpret_cast<std::uintptr_t>(b) % 16 == 0);
  CHECK(pool->in_use() == 2);
  CHECK(pool->allocated() == 2);
  pool->give(a);
  pool->give(b);
  CHECK(pool->in_use() == 0);
  CHECK(pool->kept() == 2);
  CHECK(pool->take(900) == a);  // the smallest block that is big enough
  CHECK(pool->take(900) == b);
  auto* c = pool->take(6000);  // none kept: a new block
  CHECK(pool->allocated() == 3);
  CHECK(pool->reused() == 2);
  pool->give(a);
  pool->give(b);
  pool->give(c);  // beyond `keep`: the smallest of the three (a) is released
  CHECK(pool->kept() == 2);
  CHECK(pool->take(5500) == c);
  CHECK(pool->take(4000) == b);
  pool->give(b);
  pool->give(c);
}

TEST_CASE("a builder on a pool allocator grows, releases and gives its blocks back from another thread") {
  auto pool = BufferPool::create(4);
  std::vector<flatbuffers::DetachedBuffer> released;
  for (std::uint64_t i = 0; i < 8; ++i) {
    // A small initial size: the builder grows by reallocating through the pool.
    flatbuffers::FlatBufferBuilder b(256, BufferPool::allocator(pool), true);
    build(b, i, 100'000);
    released.push_back(b.Release());
  }
  CHECK(pool->in_use() == 8);
  std::thread t([&] { released.clear(); });  // ZeroMQ frees on its I/O thread
  t.join();
  CHECK(pool->in_use() == 0);
  CHECK(pool->kept() == 4);
}

TEST_CASE("many large messages sent without a copy arrive intact and every buffer returns to its pool") {
  test::TempDir dir;
  const std::string ep = "ipc://" + dir.path() + "/pool";
  auto pool = BufferPool::create(4);
  constexpr std::size_t kSize = 307'200;  // a 640 × 480 camera frame
  constexpr std::uint64_t kMessages = 300;
  {
    TopicPublisher pub("src/out", ep, "fires.msgs.Counter", "src", random_instance(), {"sink/in"}, 0);
    TopicSubscriber sub("src/out", ep, "fires.msgs.Counter", "sink/in", 0);
    sub.set_verifier(&m::verify<m::Counter>);
    const auto deadline = now_ns() + 20'000'000'000;  // generous: only a hang fails this
    while (!pub.all_expected_attached() && now_ns() < deadline) {
      pub.handle_subscriptions();
      (void)sub.receive();  // the welcome
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    REQUIRE(pub.all_expected_attached());
    std::uint64_t received = 0, intact = 0;
    auto receive_all = [&] {
      while (auto ev = sub.receive()) {
        if (ev->kind != EventKind::Data) continue;
        const auto* c = flatbuffers::GetRoot<m::Counter>(ev->data->payload);
        intact += padding_intact(*c, c->value(), kSize) && c->value() == received ? 1 : 0;
        ++received;
      }
    };
    for (std::uint64_t i = 0; i < kMessages; ++i) {
      flatbuffers::FlatBufferBuilder b(kSize + 1024, BufferPool::allocator(pool), true);
      build(b, i, kSize);
      pub.send(message_from_builder(b), now_ns());
      receive_all();
    }
    while (received < kMessages && now_ns() < deadline) {
      receive_all();
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    CHECK(received == kMessages);
    CHECK(intact == kMessages);
    CHECK(sub.drops == 0);
    CHECK(pool->reused() > 0);  // blocks came back while the stream ran
  }
  // Sent and read: ZeroMQ has freed every block (the sockets are closed; the last free may run
  // on the I/O thread just after).
  const auto deadline = now_ns() + 10'000'000'000;
  while (pool->in_use() > 0 && now_ns() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  CHECK(pool->in_use() == 0);
  CHECK(pool->allocated() + pool->reused() == kMessages);
}

TEST_CASE("a node publishes large messages through its pool and the sink gets every byte") {
  // Two nodes in one process: the source's end of stream waits for the sink's acknowledgement,
  // which does not reach it here before drain_timeout (test_runtime_node's pairs wait the default
  // 10 s too); 1 s keeps the test short and changes nothing it checks.
  auto g = parse(R"(
graph: large
drain_timeout: 1
nodes:
  - id: src
    executable: x
    outputs: {out: {type: Counter, hwm: 100000}}
  - id: sink
    executable: x
    inputs: {in: {from: src/out, depth: 100000}}
)");
  NodeInterface src_iface("src", "large source");
  src_iface.output<m::Counter>("out", "counters");
  NodeInterface sink_iface("sink", "large sink");
  sink_iface.input<m::Counter>("in", "counters");
  Node src(config(g, "src", src_iface), src_iface);
  Node sink(config(g, "sink", sink_iface), sink_iface);
  constexpr std::size_t kSize = 200'000;
  constexpr std::uint64_t kMessages = 200;
  auto out = src.output<m::Counter>("out");
  src.on_start([&] {
    for (std::uint64_t i = 0; i < kMessages; ++i) {
      auto& b = out.builder();
      out.publish(counter(b, i, kSize), now_ns());
    }
    src.stop(0);
  });
  std::uint64_t got = 0, intact = 0;
  sink.on_message<m::Counter>("in", [&](const Message<m::Counter>& msg) {
    intact += msg->value() == got && padding_intact(msg.msg, got, kSize) ? 1 : 0;
    ++got;
  });
  int sink_code = -1, src_code = -1;
  std::thread ts([&] { sink_code = sink.run(); });  // ends by itself on end-of-stream
  std::thread tp([&] { src_code = src.run(); });
  tp.join();
  ts.join();
  CHECK(src_code == 0);
  CHECK(sink_code == 0);
  CHECK(got == kMessages);
  CHECK(intact == kMessages);
}
