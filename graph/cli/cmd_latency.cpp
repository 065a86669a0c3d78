// `fires latency`: where the milliseconds go along a running pipeline.
//
// For every node in pipeline order: the age of what it publishes (publish_ns − source_ns, from
// the envelopes of its outputs, tapped here), and for every input the hop's transport time
// (receive_ns − publish_ns), the age on arrival (receive_ns − source_ns) and the processing time
// of the input's callback — those three measured by the receiving node from the same envelopes
// and reported in its _stats. Age grows along the pipeline by exactly transport + queueing +
// processing, so the rows show which stage adds what.
#include <iostream>
#include <map>
#include <set>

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

/// Node ids in dependency order (sources first); nodes in cycles keep their file order.
std::vector<const graph_file::NodeSpec*> pipeline_order(const graph_file::GraphSpec& g) {
  std::map<std::string, std::set<std::string>> deps;
  for (const auto& n : g.nodes) {
    deps[n.id];
    for (const auto& in : n.inputs)
      if (g.find_node(in.from_node) && in.from_node != n.id) deps[n.id].insert(in.from_node);
  }
  std::vector<const graph_file::NodeSpec*> out;
  std::set<std::string> done;
  for (bool progress = true; progress && done.size() < g.nodes.size();) {
    progress = false;
    for (const auto& n : g.nodes) {
      if (done.count(n.id)) continue;
      if (std::all_of(deps[n.id].begin(), deps[n.id].end(), [&](const std::string& d) { return done.count(d) > 0; })) {
        out.push_back(&n);
        done.insert(n.id);
        progress = true;
      }
    }
  }
  for (const auto& n : g.nodes)
    if (!done.count(n.id)) out.push_back(&n);
  return out;
}

struct Tapped {
  std::string topic, node, output;
  std::unique_ptr<runtime::TopicSubscriber> sub;
  std::vector<double> age;  // publish − source, seconds
};

}  // namespace

int cmd_latency(int argc, char** argv) {
  CLI::App app(
      "Per-stage latency of a running pipeline, p50/p99 in milliseconds: for each node the age of what\n"
      "it publishes (publish - source_ns), and for each input the hop's transport time, the age on\n"
      "arrival and the node's processing time. Read it top to bottom: the age grows by transport +\n"
      "processing at every stage.",
      "fires latency");
  std::string graph_path, ns;
  double window = 3;
  bool json = false;
  app.add_option("--graph", graph_path, "graph file (default: the graph running here)");
  app.add_option("--namespace", ns, "namespace of the running graph");
  app.add_option("--window", window, "seconds of traffic to measure (default 3)")->check(CLI::PositiveNumber);
  app.add_flag("--json", json, "print a JSON object as the last stdout line");
  if (int r = parse(app, argc, argv); r >= 0) return r;

  std::string error;
  auto target = find_graph(graph_path, ns, error);
  if (!target) {
    std::cerr << "fires latency: " << error << "\n";
    return 2;
  }
  const auto& g = target->graph;
  if (!target->live) {
    std::cerr << "fires latency: graph '" << g.name << "' is not running in namespace '" << g.ns << "'\n";
    return 2;
  }
  runtime::StopSignals::install();
  const std::string owner = "latency-" + std::to_string(::getpid());
  std::vector<Tapped> taps;
  std::vector<std::unique_ptr<runtime::TopicSubscriber>> stats_subs;
  for (const auto& n : g.nodes) {
    for (const auto& o : n.outputs) {
      Tapped t;
      t.topic = n.id + "/" + o.name;
      t.node = n.id;
      t.output = o.name;
      t.sub = std::make_unique<runtime::TopicSubscriber>(t.topic, graph_file::output_endpoint(g, n.id, o.name).connect,
                                                         o.type, owner + "/t" + std::to_string(taps.size()), 1000);
      taps.push_back(std::move(t));
    }
    stats_subs.push_back(std::make_unique<runtime::TopicSubscriber>(
        n.id + "/" + runtime::kStatsOutput, graph_file::output_endpoint(g, n.id, runtime::kStatsOutput).connect,
        "fires.msgs.Stats", owner + "/s" + std::to_string(stats_subs.size()), 10));
  }
  std::map<std::string, std::vector<std::uint8_t>> stats;
  std::cerr << "fires latency: measuring graph '" << g.name << "' for " << window << " s\n";
  const auto deadline = runtime::now_ns() + runtime::s_to_ns(window);
  // Stats are published once per stats_interval: wait for at least one from each node.
  const auto stats_deadline = runtime::now_ns() + runtime::s_to_ns(window + 2.5 * g.stats_interval_s);
  runtime::EventLoop loop;  // its watches only wake it: each round reads every subscriber
  for (auto& t : taps) loop.watch_socket(t.sub->socket(), {});
  for (auto& s : stats_subs) loop.watch_socket(s->socket(), {});
  loop.on_stop_signal([] {});
  while (!runtime::StopSignals::received()) {
    const auto now = runtime::now_ns();
    if (now >= deadline && (stats.size() == g.nodes.size() || now >= stats_deadline)) break;
    try {
      loop.run_once(0.05);
    } catch (const zmq::error_t&) {
    }
    for (auto& t : taps)
      while (auto ev = t.sub->receive())
        if (ev->kind == runtime::EventKind::Data && now < deadline) {
          const auto* env = ev->data->envelope;
          if (env->source_ns() > 0) t.age.push_back(runtime::ns_to_s(env->publish_ns() - env->source_ns()));
        }
    for (std::size_t i = 0; i < stats_subs.size(); ++i)
      while (auto ev = stats_subs[i]->receive())
        if (ev->kind == runtime::EventKind::Data)
          stats[g.nodes[i].id].assign(ev->data->payload, ev->data->payload + ev->data->payload_size);
  }

  nlohmann::json stages = nlohmann::json::array();
  std::cout << "pipeline of graph '" << g.name << "' (namespace " << g.ns << "), " << fmt::format("{:.1f}", window)
            << " s window; milliseconds\n";
  std::cout << fmt::format("  {:<44} {:<11} {:>9} {:>9} {:>8}\n", "stage", "what", "p50_ms", "p99_ms", "samples");
  auto row = [&](const std::string& stage, const std::string& what, double p50, double p99, std::int64_t n,
                 const std::string& source) {
    std::cout << fmt::format("  {:<44} {:<11} {:>9.3f} {:>9.3f} {:>8}\n", stage, what, p50 * 1e3, p99 * 1e3,
                             n >= 0 ? std::to_string(n) : std::string("-"));
    stages.push_back(
        {{"stage", stage}, {"what", what}, {"p50_s", p50}, {"p99_s", p99}, {"samples", n}, {"from", source}});
  };
  for (const auto* n : pipeline_order(g)) {
    const auto it = stats.find(n->id);
    const msgs::Stats* s = it == stats.end() ? nullptr : flatbuffers::GetRoot<msgs::Stats>(it->second.data());
    for (const auto& in : n->inputs) {
      const msgs::TopicStats* ts = nullptr;
      if (s && s->topics())
        for (const auto* t : *s->topics())
          if (t->direction() == msgs::TopicDirection::Input && t->name() && t->name()->str() == in.name) ts = t;
      const std::string hop = in.from + " -> " + n->id + "/" + in.name;
      if (!ts) {
        std::cout << fmt::format("  {:<44} (no statistics from {})\n", hop, n->id);
        continue;
      }
      const std::int64_t samples = -1;  // the node's rolling window (its last 2048 messages)
      row(hop, "transport", ts->transport_p50_s(), ts->transport_p99_s(), samples, n->id + "/_stats");
      row(n->id + "/" + in.name, "age@arrive", ts->latency_p50_s(), ts->latency_p99_s(), samples, n->id + "/_stats");
      row(n->id + "/" + in.name, "processing", ts->processing_p50_s(), ts->processing_p99_s(), samples,
          n->id + "/_stats");
    }
    for (auto& t : taps) {
      if (t.node != n->id) continue;
      if (t.age.empty()) {
        std::cout << fmt::format("  {:<44} {:<11} (no message with a source time in the window)\n", t.topic,
                                 "age@publish");
        continue;
      }
      row(t.topic, "age@publish", quantile(t.age, 0.5), quantile(t.age, 0.99), static_cast<std::int64_t>(t.age.size()),
          "envelopes");
    }
  }
  std::cout
      << "  age = now - source_ns (capture time); transport = receive - publish; processing = the input's callback\n"
         "  (age@publish from the envelopes in the window; the others from each node's _stats, its last 2048 "
         "messages)\n";
  if (stats.size() < g.nodes.size()) {
    std::string missing;
    for (const auto& n : g.nodes)
      if (!stats.count(n.id)) missing += (missing.empty() ? "" : ", ") + n.id;
    std::cout << "  (no statistics from: " << missing << ")\n";
  }
  if (json)
    std::cout << nlohmann::json{{"graph", g.name}, {"namespace", g.ns}, {"window_s", window}, {"stages", stages}}.dump()
              << std::endl;
  return 0;
}

}  // namespace fires::cli
