#include <poll.h>
#include <signal.h>

#include <iostream>
#include <sstream>

#include "commands.hpp"
#include "fires/graph/clock.hpp"
#include "fires/graph/discovery.hpp"
#include "fires/graph/wire.hpp"
#include "fires/msgs/schema.hpp"

namespace fires::cli {
namespace {
volatile sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }
}  // namespace

int cmd_tap(int argc, char** argv) {
  CLI::App app("Prints the messages of a topic as JSON lines: envelope fields plus the decoded payload under\n"
               "\"data\". Runs as its own subscriber, so a slow tap never slows the publisher (it drops instead,\n"
               "and says so).",
               "fires tap");
  std::string topic, graph_path, ns, fields;
  bool once = false, full = false;
  std::size_t count = 0;
  double timeout = 0;
  app.add_option("topic", topic, "topic NODE/OUTPUT")->required();
  app.add_option("--graph", graph_path, "graph file (default: search the graphs running here)");
  app.add_option("--namespace", ns, "namespace of the running graph");
  app.add_flag("--once", once, "print one message and exit");
  app.add_option("--count", count, "exit after N messages");
  app.add_option("--timeout", timeout, "fail when no message arrives for this many seconds (default 10 with --once/--count)");
  app.add_flag("--full", full, "print large arrays in full instead of summarised");
  app.add_option("--fields", fields, "only these payload fields, comma separated dotted paths (e.g. tip.x,leds)");
  if (int r = parse(app, argc, argv); r >= 0) return r;
  if (once) count = 1;
  if (timeout <= 0 && count > 0) timeout = 10;

  std::string error;
  auto loc = graph::locate_topic(topic, graph_path, ns, error);
  if (!loc) {
    std::cerr << "fires tap: " << error << "\n";
    return 2;
  }
  msgs::JsonOptions jo;
  jo.max_array = full ? 0 : 32;
  if (!fields.empty()) {
    std::stringstream ss(fields);
    for (std::string f; std::getline(ss, f, ',');)
      if (!f.empty()) jo.fields.push_back(f);
  }
  signal(SIGINT, on_signal);
  signal(SIGTERM, on_signal);
  signal(SIGPIPE, SIG_IGN);

  std::size_t printed = 0;
  std::uint64_t drops = 0, rejected = 0;
  {
    wire::TopicSubscriber sub(loc->topic, loc->endpoint, "", "tap-" + std::to_string(::getpid()) + "/in", 1000);
    std::int64_t last = now_ns();
    while (!g_stop && (count == 0 || printed < count)) {
      zmq::pollitem_t item{sub.socket().handle(), 0, ZMQ_POLLIN, 0};
      try {
        zmq::poll(&item, 1, std::chrono::milliseconds(100));
      } catch (const zmq::error_t&) {
        continue;
      }
      while (auto ev = sub.receive()) {
        if (ev->kind == wire::EventKind::Rejected) {
          std::cerr << "fires tap: dropped a message: " << ev->reason << "\n";
          continue;
        }
        if (ev->kind == wire::EventKind::EndOfStream) {
          std::cerr << "fires tap: end of stream on " << topic << "\n";
          continue;
        }
        if (ev->kind != wire::EventKind::Data) continue;
        last = now_ns();
        const auto& rx = *ev->data;
        const auto* env = rx.envelope;
        const std::string type = env->type_name()->str();
        std::ostringstream line;
        line << "{\"topic\":\"" << topic << "\",\"type\":\"" << type << "\",\"seq\":" << env->seq()
             << ",\"source_ns\":" << env->source_ns() << ",\"publish_ns\":" << env->publish_ns()
             << ",\"receive_ns\":" << rx.receive_ns << ",\"origin\":\"" << env->origin()->str() << "\""
             << ",\"latency_s\":" << (env->source_ns() > 0 ? ns_to_s(rx.receive_ns - env->source_ns()) : 0.0)
             << ",\"bytes\":" << rx.payload_size << ",\"data\":" << msgs::to_json(type, rx.payload, rx.payload_size, jo)
             << "}\n";
        std::cout << line.str() << std::flush;
        if (++printed >= count && count > 0) break;
      }
      if (timeout > 0 && ns_to_s(now_ns() - last) > timeout) {
        std::cerr << "fires tap: no message on '" << topic << "' for " << timeout << " s\n";
        drops = sub.drops;
        rejected = sub.rejected;
        return 1;
      }
    }
    drops = sub.drops;
    rejected = sub.rejected;
  }
  if (drops || rejected)
    std::cerr << "fires tap: " << drops << " message(s) lost (the tap could not keep up or joined late), " << rejected
              << " rejected\n";
  return 0;
}

}  // namespace fires::cli
