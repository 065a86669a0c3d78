// fires-test-slow-sink: a deliberately slow consumer for the end-of-stream tests. It sleeps
// `delay_s` in every message callback (so it falls seconds behind a fast source), checks that
// the counters it does get are in order, and writes a JSON report when its input ends or it
// is stopped: received, the values' continuity, and whether the input ended. With `stay_s` it runs
// on that long after its input ended (a subscriber that outlives its source's stream).
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "fires/demo/sequence_checker.hpp"
#include "fires/graph_file/run_node.hpp"
#include "fires/runtime/clock.hpp"
#include "fires/runtime/node.hpp"

int main(int argc, char** argv) {
  using namespace fires;
  using namespace fires::runtime;
  NodeInterface iface("test_slow_sink", "sleeps in every message callback; reports what arrived (test node)");
  iface.input<msgs::Counter>("in", "counters")
      .param("delay_s", 0.005, "sleep per message, seconds")
      .param("report", "", "write a JSON report here (atomically) when the input ends or the node stops")
      .param("stay_s", 0.0, "keep running this long after the input ended, seconds (outlives its source's stream)");
  return graph_file::run_node(argc, argv, iface, [](Node& node) {
    const double delay = node.param<double>("delay_s");
    const auto report = node.param<std::string>("report");
    struct State {
      demo::SequenceChecker values{0};
      std::int64_t first_ns = 0, last_ns = 0;
      bool written = false;
    };
    auto st = std::make_shared<State>();
    node.on_message<msgs::Counter>("in", [st, delay](const Message<msgs::Counter>& m) {
      if (!st->first_ns) st->first_ns = now_ns();
      st->values.add(m->value());
      ::usleep(static_cast<useconds_t>(delay * 1e6));
      st->last_ns = now_ns();
    });
    auto write = [&node, st, report](bool ended) {
      if (st->written) return;
      st->written = true;
      const std::string text =
          "{\"ended\":" + std::string(ended ? "true" : "false") +
          ",\"received\":" + std::to_string(st->values.received()) + ",\"next\":" + std::to_string(st->values.next()) +
          ",\"out_of_order\":" + std::to_string(st->values.out_of_order()) +
          ",\"first_ns\":" + std::to_string(st->first_ns) + ",\"last_ns\":" + std::to_string(st->last_ns) +
          ",\"end_ns\":" + std::to_string(now_ns()) + "}";
      node.log().info("report: {}", text);
      if (report.empty()) return;
      const std::string tmp = report + ".tmp";
      std::ofstream(tmp) << text << "\n";
      std::error_code ec;
      std::filesystem::rename(tmp, report, ec);
    };
    const double stay = node.param<double>("stay_s");
    node.on_inputs_closed([&node, write, stay] {
      write(true);
      if (stay > 0)
        node.after(stay, [&node] { node.stop(0); });
      else
        node.stop(0);
    });
    node.on_stop([write] { write(false); });
  });
}
