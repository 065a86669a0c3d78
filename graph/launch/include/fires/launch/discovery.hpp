// fires/launch/discovery.hpp — finding topics of running graphs for tools (`fires tap` etc.).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "fires/graph_file/graph_file.hpp"

namespace fires::launch {

/// A graph instance started by `fires launch` on this machine.
struct LiveGraph {
  std::string ns;
  std::string graph_path;  // the resolved graph the launcher wrote
  graph_file::GraphSpec graph;
};

/// Namespaces under run_dir() whose launcher is alive (its lock is held).
std::vector<LiveGraph> live_graphs();

struct TopicLocation {
  std::string topic;
  std::string type;  // fully qualified ("" when unknown)
  std::string endpoint;
  std::string ns;
};

/// Locates "node/output". With graph_path, resolves it in that graph (namespace `ns`, default
/// the graph name); otherwise searches the live graphs (restricted to `ns` when given).
/// Returns nullopt with `error` set to one sentence (unknown topic with suggestions, ambiguous
/// namespaces, nothing running).
std::optional<TopicLocation> locate_topic(const std::string& topic, const std::string& graph_path,
                                          const std::string& ns, std::string& error);

/// Every topic of a graph ("node/output"), the implicit _stats/_diag ones included.
std::vector<std::string> topics_of(const graph_file::GraphSpec& g);

}  // namespace fires::launch
