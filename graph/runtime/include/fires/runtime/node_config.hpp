// fires/runtime/node_config.hpp — what a node needs to know about the graph it runs in: its
// parameter values and, per input and output, the topic, endpoint and message type. The runtime
// never reads graph files: graph_file::node_config resolves this from one.
#pragma once

#include <string>
#include <vector>

#include "fires/runtime/interface.hpp"

namespace fires::runtime {

/// Implicit outputs every node has: runtime statistics and diagnostics.
inline constexpr const char* kStatsOutput = "_stats";
inline constexpr const char* kDiagOutput = "_diag";

/// How an input holds messages its callback has not taken yet: all of them (up to the depth),
/// or only the newest `depth`.
enum class QueuePolicy { Queue, KeepLast };

struct InputConfig {
  std::string name;
  /// "node/output" it reads.
  std::string topic;
  /// Node id of the publisher.
  std::string publisher;
  /// Address to connect to.
  std::string endpoint;
  /// Fully qualified message type.
  std::string type;
  QueuePolicy policy = QueuePolicy::Queue;
  /// Messages queued (receive high-water mark for Queue, kept messages for KeepLast).
  int depth = 1000;
  /// Warn when no message arrives for this long, seconds; 0 = never.
  double timeout_s = 0;
};

struct OutputConfig {
  std::string name;
  /// Fully qualified message type.
  std::string type;
  /// Address to bind.
  std::string endpoint;
  /// Subscribers the graph wires to it, as "node/input": the node is ready once all are attached.
  std::vector<std::string> subscribers;
  /// Send high-water mark per subscriber, messages.
  int hwm = 1000;
};

struct NodeConfig {
  std::string id;
  /// Declared defaults overridden by the graph.
  Params params;
  std::vector<InputConfig> inputs;
  /// Every output of the executable, and the implicit kStatsOutput and kDiagOutput.
  std::vector<OutputConfig> outputs;
  double heartbeat_interval_s = 0.25;
  double stats_interval_s = 1.0;
  /// A normal finish waits this long for every subscriber to read the end of its streams (a stop
  /// by signal or launcher waits briefly); docs/runtime.md.
  double drain_timeout_s = 10.0;
  /// Announce the end of every stream on a clean exit (false for nodes restarted always: their
  /// subscribers wait for the next instance instead).
  bool end_streams_on_exit = true;
};

}  // namespace fires::runtime
