// fires-demo-relay: transforms each Counter (value * scale + offset) and forwards it.
// fail_after / hang_after / stop_hang_s inject faults for the launcher's supervision tests.
#include <unistd.h>

#include <cstdlib>

#include "fires/graph_file/run_node.hpp"
#include "fires/runtime/clock.hpp"
#include "fires/runtime/node.hpp"

int main(int argc, char** argv) {
  using namespace fires;
  using namespace fires::runtime;
  NodeInterface iface("demo_relay", "transforms counters (value * scale + offset) and forwards them");
  iface.input<msgs::Counter>("in", "counters to transform")
      .output<msgs::Counter>("out", "transformed counters; source_value kept, hops + 1")
      .param("scale", 1, "multiplier applied to value")
      .param("offset", 0, "added to value after scaling")
      .param("fail_after", 0, "fault injection: exit with code fail_code after forwarding N messages (0 = never)")
      .param("fail_code", 1, "exit code of the fail_after fault (2 = what a node says for a bad parameter)")
      .param("hang_after", 0, "fault injection: stop responding after forwarding N messages (0 = never)")
      .param("stop_hang_s", 0.0,
             "fault injection: spend this long in the stop handler, seconds, like a node whose last write "
             "outlasts the graph's stop_timeout (0 = none)");
  return graph_file::run_node(argc, argv, iface, [](Node& node) {
    const auto scale = static_cast<std::uint64_t>(node.param<std::int64_t>("scale"));
    const auto offset = static_cast<std::uint64_t>(node.param<std::int64_t>("offset"));
    const auto fail_after = node.param<std::int64_t>("fail_after");
    const auto hang_after = node.param<std::int64_t>("hang_after");
    const auto fail_code = static_cast<int>(node.param<std::int64_t>("fail_code"));
    const double stop_hang_s = node.param<double>("stop_hang_s");
    if (stop_hang_s > 0)
      node.on_stop([&node, stop_hang_s] {
        node.log().warn("fault injection: spending {:.2f} s in the stop handler", stop_hang_s);
        // Against the clock: the launcher's SIGTERM would cut a single sleep short.
        const auto until = now_ns() + s_to_ns(stop_hang_s);
        while (now_ns() < until) ::usleep(10'000);
      });
    auto out = node.output<msgs::Counter>("out");
    auto forwarded = std::make_shared<std::int64_t>(0);
    node.on_message<msgs::Counter>("in", [&node, out, scale, offset, fail_after, fail_code, hang_after,
                                          forwarded](const Message<msgs::Counter>& m) mutable {
      auto& b = out.builder();
      flatbuffers::Offset<flatbuffers::Vector<std::uint8_t>> pad;
      if (m->padding()) pad = b.CreateVector(m->padding()->data(), m->padding()->size());
      out.publish(msgs::CreateCounter(b, m->value() * scale + offset, m->source_value(), m->hops() + 1, pad),
                  m.info.source_ns);
      ++*forwarded;
      if (fail_after > 0 && *forwarded == fail_after) {
        node.log().error("fault injection: exiting with code {} after {} messages", fail_code, *forwarded);
        std::_Exit(fail_code);
      }
      if (hang_after > 0 && *forwarded == hang_after) {
        node.log().warn("fault injection: hanging after {} messages", *forwarded);
        for (;;) ::pause();
      }
    });
  });
}
