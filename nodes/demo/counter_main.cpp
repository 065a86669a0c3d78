// fires-demo-counter: a source emitting Counter messages at a fixed rate.
#include "fires/graph_file/run_node.hpp"
#include "fires/runtime/clock.hpp"
#include "fires/runtime/node.hpp"

int main(int argc, char** argv) {
  using namespace fires;
  using namespace fires::runtime;
  NodeInterface iface("demo_counter", "emits consecutive counters at a fixed rate (demo source)");
  iface.output<msgs::Counter>("out", "value = start + i, source_value = the same")
      .param("rate_hz", 1000.0, "messages per second")
      .param("count", 0, "messages to emit, then finish (0 = until stopped)")
      .param("start", 0, "first value")
      .param("payload_bytes", 0, "bytes of padding per message (for load tests)");
  return graph_file::run_node(argc, argv, iface, [](Node& node) {
    const double rate = node.param<double>("rate_hz");
    const auto count = node.param<std::int64_t>("count");
    const auto start = node.param<std::int64_t>("start");
    const auto padding = node.param<std::int64_t>("payload_bytes");
    if (rate <= 0 || rate > 1e6) throw std::invalid_argument("rate_hz must be in (0, 1e6]");
    if (count < 0 || start < 0 || padding < 0)
      throw std::invalid_argument("count, start and payload_bytes must be ≥ 0");
    auto out = node.output<msgs::Counter>("out");
    auto emitted = std::make_shared<std::int64_t>(0);
    node.on_start([&node, out, rate, count, start, padding, emitted]() mutable {
      node.log().info("emitting {} at {} Hz", count ? std::to_string(count) + " messages" : std::string("forever"),
                      rate);
      node.every(1.0 / rate, [&node, out, count, start, padding, emitted]() mutable {
        auto& b = out.builder();
        flatbuffers::Offset<flatbuffers::Vector<std::uint8_t>> pad;
        if (padding > 0) {
          std::uint8_t* p = nullptr;
          pad = b.CreateUninitializedVector(static_cast<std::size_t>(padding), &p);
          for (std::int64_t i = 0; i < padding; ++i) p[i] = static_cast<std::uint8_t>(i);
        }
        const auto v = static_cast<std::uint64_t>(start + *emitted);
        out.publish(msgs::CreateCounter(b, v, v, 0, pad), now_ns());
        if (++*emitted == count) {
          node.log().info("emitted {} messages", *emitted);
          node.stop(0);
        }
      });
    });
  });
}
