#include "stream_common.hpp"

#include <algorithm>
#include <cstdio>
#include <cstring>

#include "fires/launch/discovery.hpp"

namespace fires::cli {

std::optional<GraphTarget> find_graph(const std::string& graph_path, const std::string& ns, std::string& error) {
  if (!graph_path.empty()) {
    graph_file::Diagnostics d;
    GraphTarget t;
    t.graph = graph_file::load_graph(graph_path, d);
    if (!d.ok()) {
      error = d.format();
      while (!error.empty() && error.back() == '\n') error.pop_back();
      return std::nullopt;
    }
    t.graph.ns = ns.empty() ? t.graph.name : ns;
    for (auto& lg : launch::live_graphs())
      if (lg.ns == t.graph.ns) {
        t.graph = std::move(lg.graph);
        t.live = true;
        break;
      }
    return t;
  }
  auto live = launch::live_graphs();
  if (!ns.empty())
    live.erase(std::remove_if(live.begin(), live.end(), [&](const launch::LiveGraph& l) { return l.ns != ns; }),
               live.end());
  if (live.empty()) {
    error = ns.empty() ? "no graph is running here (start one with 'fires launch', or pass --graph FILE)"
                       : "no graph is running in namespace '" + ns + "'";
    return std::nullopt;
  }
  if (live.size() > 1) {
    error = "several graphs are running (";
    for (std::size_t i = 0; i < live.size(); ++i) error += (i ? ", " : "") + live[i].ns;
    error += "); pass --namespace NAME";
    return std::nullopt;
  }
  GraphTarget t;
  t.graph = std::move(live[0].graph);
  t.live = true;
  return t;
}

std::string human_bytes(double b) {
  char buf[32];
  if (b < 1e3)
    std::snprintf(buf, sizeof buf, "%.0f B", b);
  else if (b < 1e6)
    std::snprintf(buf, sizeof buf, "%.1f kB", b / 1e3);
  else if (b < 1e9)
    std::snprintf(buf, sizeof buf, "%.1f MB", b / 1e6);
  else
    std::snprintf(buf, sizeof buf, "%.2f GB", b / 1e9);
  return buf;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5);
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

}  // namespace fires::cli
