// fires-demo-sink: checks that counters arrive complete and in order; writes a JSON report.
#include <filesystem>
#include <fstream>

#include "fires/demo/sequence_checker.hpp"
#include "fires/graph_file/run_node.hpp"
#include "fires/runtime/node.hpp"

namespace {
bool write_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp);
    f << text << "\n";
    if (!f) return false;
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  return !ec;
}
}  // namespace

int main(int argc, char** argv) {
  using namespace fires;
  using namespace fires::runtime;
  NodeInterface iface("demo_sink", "checks counter continuity (sequence numbers and source values)");
  iface.input<msgs::Counter>("in", "counters to check")
      .param("expect_count", 0, "messages that must arrive before the stream ends (0 = any)")
      .param("report", "", "write a JSON report here at exit (atomically)");
  return graph_file::run_node(argc, argv, iface, [](Node& node) {
    const auto expect = node.param<std::int64_t>("expect_count");
    const auto report = node.param<std::string>("report");
    struct State {
      demo::SequenceChecker seq{0}, values{0};
      std::uint64_t upstream_restarts = 0;
      std::int64_t first_source_value = -1;
      bool reported = false;
    };
    auto st = std::make_shared<State>();
    node.on_message<msgs::Counter>("in", [st](const Message<msgs::Counter>& m) {
      if (st->first_source_value < 0) {
        st->first_source_value = static_cast<std::int64_t>(m->source_value());
        st->values = demo::SequenceChecker(m->source_value());
      }
      st->seq.add(m.info.seq);
      st->values.add(m->source_value());
    });
    node.on_upstream_restart([st](const std::string&, const std::string&) {
      ++st->upstream_restarts;
      st->seq = demo::SequenceChecker(0);  // a restarted publisher numbers from 0 again
    });
    auto finish = [&node, st, expect, report](bool ended) {
      const bool count_ok = expect == 0 || st->values.received() == static_cast<std::uint64_t>(expect);
      const bool ok = st->values.complete() && st->seq.complete() && count_ok;
      const std::string text = "{\"ended\":" + std::string(ended ? "true" : "false") +
                               ",\"ok\":" + (ok ? "true" : "false") + ",\"expect_count\":" + std::to_string(expect) +
                               ",\"first_source_value\":" + std::to_string(st->first_source_value) +
                               ",\"upstream_restarts\":" + std::to_string(st->upstream_restarts) +
                               ",\"seq\":" + st->seq.json() + ",\"values\":" + st->values.json() + "}";
      node.log().info("report: {}", text);
      if (!report.empty() && !write_atomically(report, text)) node.log().error("cannot write the report to {}", report);
      return ok;
    };
    node.on_inputs_closed([&node, st, finish] {
      st->reported = true;
      node.stop(finish(true) ? 0 : 1);
    });
    // A stop by signal or by the launcher still leaves a report (ended = false).
    node.on_stop([st, finish] {
      if (!st->reported) finish(false);
    });
  });
}
