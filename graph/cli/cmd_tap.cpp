// `fires tap TOPIC`: decoded messages as JSON lines, or the topic's rate / bandwidth / latency.
//
// The tap is its own subscriber: the publisher never waits for it (ZeroMQ drops for a slow
// subscriber instead, which shows up here as sequence gaps), and the tap itself keeps only the
// newest --depth messages when printing falls behind (keep_last), counting what it skipped.
// Corrupt, truncated and wrong-type messages are rejected by verification, counted by kind and
// reported; the tap keeps running.
#include <poll.h>

#include <cmath>
#include <deque>
#include <iostream>
#include <map>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "fires/launch/discovery.hpp"
#include "fires/msgs/schema.hpp"
#include "fires/runtime/clock.hpp"
#include "fires/runtime/event_loop.hpp"
#include "fires/runtime/wire.hpp"
#include "stream_common.hpp"

namespace fires::cli {
namespace {

/// Short kind of a rejection, for the counts printed at exit.
std::string reject_kind(const std::string& reason) {
  if (reason.find("wrong type") != std::string::npos ||
      reason.find("but this subscriber expects") != std::string::npos ||
      reason.find("unknown message type") != std::string::npos)
    return "wrong_type";
  if (reason.find("schema") != std::string::npos) return "schema_mismatch";
  if (reason.find("envelope") != std::string::npos) return "corrupt_envelope";
  if (reason.find("failed verification") != std::string::npos) return "corrupt_payload";
  if (reason.find("backwards") != std::string::npos) return "out_of_order";
  return "malformed";
}

/// Interval, size and latency statistics over the last `capacity` messages. Intervals are
/// between publish times (from the envelopes), so the tap's own scheduling does not show.
struct Window {
  explicit Window(std::size_t cap) : capacity(cap) {}
  std::size_t capacity;
  std::deque<std::int64_t> receive_ns;  // publish times, in fact (see above)
  std::deque<double> sizes, latencies;
  void add(std::int64_t rx, double size, double latency) {
    receive_ns.push_back(rx);
    sizes.push_back(size);
    if (latency >= 0) latencies.push_back(latency);
    while (receive_ns.size() > capacity) receive_ns.pop_front();
    while (sizes.size() > capacity) sizes.pop_front();
    while (latencies.size() > capacity) latencies.pop_front();
  }
  nlohmann::json summary(bool hz, bool bw, bool lat) const {
    nlohmann::json j;
    j["window"] = receive_ns.size();
    if (receive_ns.size() >= 2) {
      const double span = runtime::ns_to_s(receive_ns.back() - receive_ns.front());
      std::vector<double> iv;
      for (std::size_t i = 1; i < receive_ns.size(); ++i)
        iv.push_back(runtime::ns_to_s(receive_ns[i] - receive_ns[i - 1]));
      double mean = 0, var = 0;
      for (double x : iv) mean += x;
      mean /= static_cast<double>(iv.size());
      for (double x : iv) var += (x - mean) * (x - mean);
      var /= static_cast<double>(iv.size());
      if (hz) {
        j["rate_hz"] = span > 0 ? static_cast<double>(iv.size()) / span : 0.0;
        j["interval_min_s"] = *std::min_element(iv.begin(), iv.end());
        j["interval_max_s"] = *std::max_element(iv.begin(), iv.end());
        j["interval_mean_s"] = mean;
        j["interval_std_s"] = std::sqrt(var);
      }
      if (bw) {
        double total = 0;
        for (std::size_t i = 1; i < sizes.size(); ++i) total += sizes[i];
        j["bandwidth_Bps"] = span > 0 ? total / span : 0.0;
        j["mean_bytes"] = (total + sizes.front()) / static_cast<double>(sizes.size());
      }
    }
    if (lat && !latencies.empty()) {
      j["latency_p50_s"] = quantile({latencies.begin(), latencies.end()}, 0.5);
      j["latency_p99_s"] = quantile({latencies.begin(), latencies.end()}, 0.99);
      j["latency_max_s"] = *std::max_element(latencies.begin(), latencies.end());
    }
    return j;
  }
};

std::string stats_line(const nlohmann::json& j) {
  std::string s;
  auto ms = [](double x) { return fmt::format("{:.3f} ms", x * 1e3); };
  if (j.contains("rate_hz"))
    s += fmt::format("rate {:.1f} Hz (interval min {}, max {}, std {})  ", j["rate_hz"].get<double>(),
                     ms(j["interval_min_s"].get<double>()), ms(j["interval_max_s"].get<double>()),
                     ms(j["interval_std_s"].get<double>()));
  if (j.contains("bandwidth_Bps"))
    s += fmt::format("bandwidth {}/s ({}/msg)  ", human_bytes(j["bandwidth_Bps"].get<double>()),
                     human_bytes(j["mean_bytes"].get<double>()));
  if (j.contains("latency_p50_s"))
    s += fmt::format("latency p50 {} p99 {} max {}  ", ms(j["latency_p50_s"].get<double>()),
                     ms(j["latency_p99_s"].get<double>()), ms(j["latency_max_s"].get<double>()));
  if (s.empty()) s = "waiting for messages  ";
  return s + fmt::format("[{} msgs]", j["window"].get<std::size_t>());
}

}  // namespace

int cmd_tap(int argc, char** argv) {
  CLI::App app(
      "Prints the messages of a topic as JSON lines: envelope fields plus the decoded payload under\n"
      "\"data\" (large arrays such as image bytes summarised unless --full). With --hz, --bw or\n"
      "--latency it prints instead, once a second, the topic's rate (intervals between publish\n"
      "times), bandwidth or latency (now - source_ns). The tap is a separate subscriber, so it never\n"
      "slows the publisher: when it cannot keep up it keeps only the newest messages and says how many\n"
      "it skipped. Corrupt or wrong-type messages are dropped, counted by kind and reported; the tap\n"
      "keeps running.",
      "fires tap");
  std::string topic, graph_path, ns, fields;
  bool once = false, full = false, hz = false, bw = false, lat = false, json = false;
  std::size_t count = 0, window = 1000, depth = 1000;
  double timeout = 0, duration = 0;
  app.add_option("topic", topic, "topic NODE/OUTPUT")->required();
  app.add_option("--graph", graph_path, "graph file (default: search the graphs running here)");
  app.add_option("--namespace", ns, "namespace of the running graph");
  app.add_flag("--once", once, "print one message and exit");
  app.add_option("--count", count, "exit after N messages");
  app.add_option("--duration", duration, "exit after this many seconds")->check(CLI::NonNegativeNumber);
  app.add_option("--timeout", timeout,
                 "fail when no message arrives for this many seconds (default 10 with --once/--count)");
  app.add_flag("--full", full, "print large arrays in full instead of summarised");
  app.add_option("--fields", fields, "only these payload fields, comma separated dotted paths (e.g. tip.x,leds)");
  app.add_flag("--hz", hz, "print the rate with min/max/std of the intervals, once a second");
  app.add_flag("--bw", bw, "print the bandwidth, once a second");
  app.add_flag("--latency", lat, "print now - source_ns (p50/p99/max), once a second");
  app.add_option("--window", window, "messages the --hz/--bw/--latency statistics cover (default 1000)")
      ->check(CLI::PositiveNumber);
  app.add_option("--depth", depth, "messages kept when printing falls behind (keep_last; default 1000)")
      ->check(CLI::PositiveNumber);
  app.add_flag("--json", json, "statistics as JSON lines, and a JSON summary as the last stdout line");
  if (int r = parse(app, argc, argv); r >= 0) return r;
  if (once) count = 1;
  if (timeout <= 0 && count > 0) timeout = 10;
  const bool stats_mode = hz || bw || lat;

  std::string error;
  auto loc = launch::locate_topic(topic, graph_path, ns, error);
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
  runtime::StopSignals::install();

  std::size_t printed = 0, received = 0, skipped = 0;
  std::map<std::string, std::uint64_t> rejected_by_kind;
  std::map<std::string, std::int64_t> last_reason_log;
  Window win(window);
  std::deque<runtime::Event> pending;
  int code = 0;
  // The topic's declared type: anything else on it is rejected (and counted) as wrong type.
  runtime::TopicSubscriber sub(loc->topic, loc->endpoint, loc->type, "tap-" + std::to_string(::getpid()) + "/in", 1000);
  const auto started = runtime::now_ns();
  std::int64_t last = started, next_stats = started + 1'000'000'000;

  auto print_message = [&](const runtime::Event& ev) {
    const auto& rx = *ev.data;
    const auto* env = rx.envelope;
    const std::string type = env->type_name()->str();
    std::ostringstream line;
    line << "{\"topic\":\"" << topic << "\",\"type\":\"" << type << "\",\"seq\":" << env->seq()
         << ",\"source_ns\":" << env->source_ns() << ",\"publish_ns\":" << env->publish_ns()
         << ",\"receive_ns\":" << rx.receive_ns << ",\"origin\":\"" << env->origin()->str() << "\""
         << ",\"latency_s\":" << (env->source_ns() > 0 ? runtime::ns_to_s(rx.receive_ns - env->source_ns()) : 0.0)
         << ",\"bytes\":" << rx.payload_size << ",\"data\":" << msgs::to_json(type, rx.payload, rx.payload_size, jo)
         << "}\n";
    std::cout << line.str() << std::flush;
    ++printed;
  };

  // The watches only wake the loop: each round below reads the subscriber, and the loop condition
  // the stop signals.
  runtime::EventLoop loop;
  loop.watch_socket(sub.socket(), {});
  loop.on_stop_signal([] {});
  while (!runtime::StopSignals::received() && (count == 0 || received < count)) {
    try {
      loop.run_once(0.1);
    } catch (const zmq::error_t&) {
      continue;
    }
    // Take everything pending; keep only the newest `depth` data messages for printing.
    while (auto ev = sub.receive()) {
      if (ev->kind == runtime::EventKind::Rejected) {
        const auto kind = reject_kind(ev->reason);
        ++rejected_by_kind[kind];
        const auto now = runtime::now_ns();
        if (now - last_reason_log[kind] > 1'000'000'000) {
          std::cerr << "fires tap: dropped a message: " << ev->reason << " (" << rejected_by_kind[kind] << " " << kind
                    << " so far)\n";
          last_reason_log[kind] = now;
        }
        continue;
      }
      if (ev->kind == runtime::EventKind::EndOfStream) {
        std::cerr << "fires tap: end of stream on " << topic << "\n";
        continue;
      }
      if (ev->kind != runtime::EventKind::Data) continue;
      last = runtime::now_ns();
      ++received;
      const auto* env = ev->data->envelope;
      win.add(env->publish_ns(), static_cast<double>(ev->data->payload_size),
              env->source_ns() > 0 ? runtime::ns_to_s(ev->data->receive_ns - env->source_ns()) : -1);
      if (!stats_mode) {
        pending.push_back(std::move(*ev));
        if (pending.size() > depth) {
          pending.pop_front();
          ++skipped;
        }
      }
      if (count > 0 && received >= count) break;
    }
    while (!pending.empty()) {
      print_message(pending.front());
      pending.pop_front();
    }
    const auto now = runtime::now_ns();
    if (stats_mode && now >= next_stats) {
      const auto j = win.summary(hz, bw, lat);
      std::cout << (json ? j.dump() : stats_line(j)) << std::endl;
      next_stats += 1'000'000'000;
    }
    if (timeout > 0 && runtime::ns_to_s(now - last) > timeout) {
      std::cerr << "fires tap: no message on '" << topic << "' for " << timeout << " s\n";
      code = 1;
      break;
    }
    if (duration > 0 && runtime::ns_to_s(now - started) >= duration) break;
  }

  std::uint64_t rejected = 0;
  std::string kinds;
  for (const auto& [k, n] : rejected_by_kind) {
    rejected += n;
    kinds += (kinds.empty() ? "" : ", ") + std::to_string(n) + " " + k;
  }
  if (sub.drops || rejected || skipped)
    std::cerr << "fires tap: " << received << " received, " << sub.drops << " lost before the tap (sequence gaps), "
              << skipped << " skipped (keep_last: printing fell behind), " << rejected << " rejected"
              << (kinds.empty() ? "" : " (" + kinds + ")") << "\n";
  if (stats_mode && count > 0 && code == 0) {
    const auto j = win.summary(hz, bw, lat);
    if (!json) std::cout << stats_line(j) << std::endl;
  }
  if (json) {
    nlohmann::json rk = nlohmann::json::object();
    for (const auto& [k, n] : rejected_by_kind) rk[k] = n;
    nlohmann::json summary{{"topic", topic},    {"received", received}, {"printed", printed},     {"skipped", skipped},
                           {"lost", sub.drops}, {"rejected", rejected}, {"rejected_by_kind", rk}, {"exit_code", code}};
    if (stats_mode) summary["stats"] = win.summary(hz, bw, lat);
    std::cout << summary.dump() << std::endl;
  }
  return code;
}

}  // namespace fires::cli
