// Helpers shared by the stream tools (tap, topics, latency, record, replay): finding the graph,
// number formatting.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "fires/graph_file/graph_file.hpp"

namespace fires::cli {

/// A graph to work on: the live resolved copy when its launcher runs here, else the file.
struct GraphTarget {
  graph_file::GraphSpec graph;
  bool live = false;
};

/// With graph_path: that graph in namespace `ns` (default its name), preferring the running
/// launcher's resolved copy (which knows every declared output and the recorder node). Without:
/// the one graph running here (restricted to `ns` when given). nullopt + error sentence when
/// nothing fits.
std::optional<GraphTarget> find_graph(const std::string& graph_path, const std::string& ns, std::string& error);

/// "12.3 MB", "950 B" (decimal units).
std::string human_bytes(double bytes);
/// Value at quantile q of samples (copied and partially sorted); 0 when empty.
double quantile(std::vector<double> v, double q);

}  // namespace fires::cli
