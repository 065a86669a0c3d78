// `fires topics`: every topic of a running graph with its type, publisher, subscribers, rate,
// bandwidth and drop counts, read from the nodes' own _stats messages.
#include <iostream>
#include <map>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "fires/msgs/schema.hpp"
#include "fires/runtime/clock.hpp"
#include "fires/runtime/event_loop.hpp"
#include "fires/runtime/wire.hpp"
#include "stream_common.hpp"

namespace fires::cli {
namespace {

/// Latest Stats buffer of each node of a graph, collected from their _stats topics.
std::map<std::string, std::vector<std::uint8_t>> collect_stats(const graph_file::GraphSpec& g, double wait_s) {
  std::vector<std::unique_ptr<runtime::TopicSubscriber>> subs;
  for (const auto& n : g.nodes) {
    const auto ep = graph_file::output_endpoint(g, n.id, runtime::kStatsOutput);
    subs.push_back(std::make_unique<runtime::TopicSubscriber>(n.id + "/" + runtime::kStatsOutput, ep.connect,
                                                              "fires.msgs.Stats",
                                                              "topics-" + std::to_string(::getpid()) + "/" + n.id, 10));
  }
  std::map<std::string, std::vector<std::uint8_t>> latest;
  const auto deadline = runtime::now_ns() + runtime::s_to_ns(wait_s);
  runtime::EventLoop loop;  // its watches only wake it: each round reads every subscriber
  for (auto& s : subs) loop.watch_socket(s->socket(), {});
  loop.on_stop_signal([] {});
  while (runtime::now_ns() < deadline && latest.size() < subs.size() && !runtime::StopSignals::received()) {
    try {
      loop.run_once(0.05);
    } catch (const zmq::error_t&) {
    }
    for (std::size_t i = 0; i < subs.size(); ++i)
      while (auto ev = subs[i]->receive())
        if (ev->kind == runtime::EventKind::Data) {
          const auto& rx = *ev->data;
          latest[g.nodes[i].id].assign(rx.payload, rx.payload + rx.payload_size);
        }
  }
  return latest;
}

const msgs::TopicStats* find_stats(const std::vector<std::uint8_t>* buf, msgs::TopicDirection dir,
                                   const std::string& name) {
  if (!buf) return nullptr;
  const auto* s = flatbuffers::GetRoot<msgs::Stats>(buf->data());
  if (!s->topics()) return nullptr;
  for (const auto* t : *s->topics())
    if (t->direction() == dir && t->name() && t->name()->str() == name) return t;
  return nullptr;
}

}  // namespace

int cmd_topics(int argc, char** argv) {
  CLI::App app(
      "Lists the topics of a running graph: type, publisher, subscribers (connected/expected), rate,\n"
      "bandwidth, messages, and drops (publisher side plus every subscriber's gaps and keep_last\n"
      "replacements) and rejected buffers, from each node's _stats.",
      "fires topics");
  std::string graph_path, ns;
  bool all = false, json = false;
  double wait = 0;
  app.add_option("--graph", graph_path, "graph file (default: the graph running here)");
  app.add_option("--namespace", ns, "namespace of the running graph");
  app.add_flag("--all", all, "also list every node's _stats and _diag topics");
  app.add_option("--wait", wait, "seconds to wait for the nodes' statistics (default 2.5 stats intervals)")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--json", json, "print a JSON object as the last stdout line");
  if (int r = parse(app, argc, argv); r >= 0) return r;

  std::string error;
  auto target = find_graph(graph_path, ns, error);
  if (!target) {
    std::cerr << "fires topics: " << error << "\n";
    return 2;
  }
  const auto& g = target->graph;
  runtime::StopSignals::install();
  std::map<std::string, std::vector<std::uint8_t>> stats;
  if (target->live) stats = collect_stats(g, wait > 0 ? wait : std::max(1.5, 2.5 * g.stats_interval_s));

  std::cout << "graph '" << g.name << "' (namespace " << g.ns << "), " << g.nodes.size() << " node(s), "
            << (target->live ? "statistics from " + std::to_string(stats.size()) + " of them"
                             : std::string("not running"))
            << "\n";
  std::cout << fmt::format("  {:<28} {:<16} {:<14} {:>9} {:>11} {:>10} {:>6} {:>8}  {}\n", "topic", "type", "publisher",
                           "rate_hz", "bandwidth", "messages", "drops", "rejected", "subscribers (connected/expected)");
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& n : g.nodes) {
    std::vector<std::pair<std::string, std::string>> outs;  // name, type
    for (const auto& o : n.outputs) outs.emplace_back(o.name, o.type);
    if (all) {
      outs.emplace_back(runtime::kStatsOutput, "fires.msgs.Stats");
      outs.emplace_back(runtime::kDiagOutput, "fires.msgs.Diagnostic");
    }
    const auto it = stats.find(n.id);
    const auto* pub_buf = it == stats.end() ? nullptr : &it->second;
    for (const auto& [out, type] : outs) {
      const std::string topic = n.id + "/" + out;
      const auto* ps = find_stats(pub_buf, msgs::TopicDirection::Output, out);
      std::uint64_t drops = ps ? ps->drops() : 0, rejected = 0;
      std::string subs_text;
      nlohmann::json subs = nlohmann::json::array();
      const auto wired = graph_file::subscribers_of(g, n.id, out);
      for (const auto& s : wired) {
        const auto slash = s.find('/');
        const std::string sn = s.substr(0, slash), input = s.substr(slash + 1);
        const auto si = stats.find(sn);
        const auto* is = find_stats(si == stats.end() ? nullptr : &si->second, msgs::TopicDirection::Input, input);
        if (is) {
          drops += is->drops();
          rejected += is->rejected();
        }
        subs_text += (subs_text.empty() ? "" : ", ") + s;
        subs.push_back({{"subscriber", s},
                        {"connected", is ? nlohmann::json(is->subscribers() > 0) : nlohmann::json(nullptr)},
                        {"drops", is ? nlohmann::json(is->drops()) : nlohmann::json(nullptr)},
                        {"rejected", is ? nlohmann::json(is->rejected()) : nlohmann::json(nullptr)},
                        {"latency_p50_s", is ? nlohmann::json(is->latency_p50_s()) : nlohmann::json(nullptr)}});
      }
      if (ps) subs_text += fmt::format(" ({}/{})", ps->subscribers(), ps->expected_subscribers());
      if (subs_text.empty()) subs_text = "-";
      const std::string short_type = type.substr(type.rfind('.') + 1);
      const std::string na = "-";
      std::cout << fmt::format("  {:<28} {:<16} {:<14} {:>9} {:>11} {:>10} {:>6} {:>8}  {}\n", topic, short_type, n.id,
                               ps ? fmt::format("{:.1f}", ps->rate_hz()) : na,
                               ps ? human_bytes(ps->bandwidth_bps()) + "/s" : na,
                               ps ? std::to_string(ps->messages()) : na, ps ? std::to_string(drops) : na,
                               ps ? std::to_string(rejected) : na, subs_text);
      rows.push_back({{"topic", topic},
                      {"type", type},
                      {"publisher", n.id},
                      {"stats", ps != nullptr},
                      {"rate_hz", ps ? ps->rate_hz() : 0.0},
                      {"bandwidth_Bps", ps ? ps->bandwidth_bps() : 0.0},
                      {"messages", ps ? ps->messages() : 0},
                      {"publisher_drops", ps ? ps->drops() : 0},
                      {"drops", drops},
                      {"rejected", rejected},
                      {"subscribers_connected", ps ? ps->subscribers() : 0},
                      {"subscribers_expected", wired.size()},
                      {"subscribers", subs}});
    }
  }
  if (target->live && stats.size() < g.nodes.size()) {
    std::string missing;
    for (const auto& n : g.nodes)
      if (!stats.count(n.id)) missing += (missing.empty() ? "" : ", ") + n.id;
    std::cout << "  (no statistics from: " << missing << ")\n";
  }
  if (json)
    std::cout << nlohmann::json{{"graph", g.name}, {"namespace", g.ns}, {"live", target->live}, {"topics", rows}}.dump()
              << std::endl;
  return 0;
}

}  // namespace fires::cli
