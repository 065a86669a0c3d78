// Helpers shared by the stream tools (tap, topics, latency, record, replay): finding the graph,
// joining a launch as a node, number formatting.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <zmq.hpp>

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

/// A tool that takes part in a launch as a node (`fires record` under `fires launch --record`):
/// the launcher's control protocol — "ready" once connected, heartbeats (with a Stats buffer),
/// "bye" with the exit code; receives "start" and "stop".
class LauncherLink {
 public:
  LauncherLink(const std::string& endpoint, const std::string& node_id);
  zmq::socket_t& socket() { return socket_; }
  void send(const char* kind, const std::uint8_t* data = nullptr, std::size_t size = 0);
  /// Pending commands ("start", "stop"), without blocking.
  std::vector<std::string> receive();

 private:
  zmq::socket_t socket_;
};

/// "12.3 MB", "950 B" (decimal units).
std::string human_bytes(double bytes);
/// Value at quantile q of samples (copied and partially sorted); 0 when empty.
double quantile(std::vector<double> v, double q);

}  // namespace fires::cli
