#include "fires/launch/discovery.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <filesystem>

namespace fs = std::filesystem;

namespace fires::launch {

using namespace graph_file;  // works on the graph model throughout
using runtime::kDiagOutput;
using runtime::kStatsOutput;
using runtime::run_dir;

std::vector<LiveGraph> live_graphs() {
  std::vector<LiveGraph> out;
  std::error_code ec;
  for (const auto& dir : fs::directory_iterator(run_dir(), ec)) {
    if (!dir.is_directory()) continue;
    const auto graph_file = dir.path() / "graph.yaml";
    if (!fs::exists(graph_file)) continue;
    bool live = false;
    for (const auto& f : fs::directory_iterator(dir.path(), ec)) {
      const auto name = f.path().filename().string();
      if (!name.starts_with("launch.") || !name.ends_with(".lock")) continue;
      const int fd = ::open(f.path().c_str(), O_RDONLY | O_CLOEXEC);
      if (fd < 0) continue;
      if (::flock(fd, LOCK_SH | LOCK_NB) != 0) live = true;  // a launcher holds it
      ::close(fd);
    }
    if (!live) continue;
    Diagnostics d;
    LiveGraph lg;
    lg.ns = dir.path().filename().string();
    lg.graph_path = graph_file.string();
    lg.graph = load_graph(lg.graph_path, d);
    lg.graph.ns = lg.ns;
    if (d.ok()) out.push_back(std::move(lg));
  }
  return out;
}

std::vector<std::string> topics_of(const GraphSpec& g) {
  std::vector<std::string> out;
  for (const auto& n : g.nodes) {
    for (const auto& o : n.outputs) out.push_back(n.id + "/" + o.name);
    out.push_back(n.id + "/" + kStatsOutput);
    out.push_back(n.id + "/" + kDiagOutput);
  }
  return out;
}

namespace {
std::optional<TopicLocation> in_graph(const GraphSpec& g, const std::string& topic, std::string& error) {
  const auto slash = topic.find('/');
  if (slash == std::string::npos) {
    error = "'" + topic + "' is not a topic name (expected NODE/OUTPUT)";
    return std::nullopt;
  }
  const std::string node = topic.substr(0, slash), output = topic.substr(slash + 1);
  const NodeSpec* n = g.find_node(node);
  const OutputSpec* o = n ? n->find_output(output) : nullptr;
  if (!n || (!o && output != kStatsOutput && output != kDiagOutput)) {
    const auto near = closest(topic, topics_of(g));
    error =
        "graph '" + g.name + "' has no topic '" + topic + "'" + (near.empty() ? "" : " (did you mean '" + near + "'?)");
    return std::nullopt;
  }
  TopicLocation loc;
  loc.topic = topic;
  loc.ns = g.ns;
  loc.type = o ? o->type : (output == kStatsOutput ? "fires.msgs.Stats" : "fires.msgs.Diagnostic");
  loc.endpoint = output_endpoint(g, node, output).connect;
  return loc;
}
}  // namespace

std::optional<TopicLocation> locate_topic(const std::string& topic, const std::string& graph_path,
                                          const std::string& ns, std::string& error) {
  if (!graph_path.empty()) {
    Diagnostics d;
    GraphSpec g = load_graph(graph_path, d);
    if (!d.ok()) {
      error = d.format();
      if (!error.empty() && error.back() == '\n') error.pop_back();
      return std::nullopt;
    }
    g.ns = ns.empty() ? g.name : ns;
    // A live launcher's resolved copy knows outputs the executables declare; prefer it.
    for (auto& lg : live_graphs())
      if (lg.ns == g.ns) return in_graph(lg.graph, topic, error);
    return in_graph(g, topic, error);
  }
  auto live = live_graphs();
  if (!ns.empty())
    live.erase(std::remove_if(live.begin(), live.end(), [&](const LiveGraph& l) { return l.ns != ns; }), live.end());
  if (live.empty()) {
    error = ns.empty() ? "no graph is running here (start one with 'fires launch', or pass --graph FILE)"
                       : "no graph is running in namespace '" + ns + "'";
    return std::nullopt;
  }
  std::vector<TopicLocation> found;
  std::vector<std::string> all;
  for (const auto& lg : live) {
    std::string e;
    if (auto loc = in_graph(lg.graph, topic, e)) found.push_back(*loc);
    for (const auto& t : topics_of(lg.graph)) all.push_back(t);
  }
  if (found.size() == 1) return found[0];
  if (found.empty()) {
    const auto near = closest(topic, all);
    error = "no running graph has a topic '" + topic + "'" + (near.empty() ? "" : " (did you mean '" + near + "'?)");
    return std::nullopt;
  }
  error = "topic '" + topic + "' exists in several namespaces (";
  for (std::size_t i = 0; i < found.size(); ++i) error += (i ? ", " : "") + found[i].ns;
  error += "); pass --namespace NAME";
  return std::nullopt;
}

}  // namespace fires::launch
