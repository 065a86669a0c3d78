// fires/launch/launcher.hpp — `fires launch`: one process per node, readiness barrier,
// supervision (restart with exponential backoff, health checks), clean shutdown.
#pragma once

#include <string>
#include <vector>

namespace fires::launch {

struct LaunchOptions {
  std::string graph_path;
  /// `--set node.param=value`
  std::vector<std::string> sets;
  /// `--replace node=EXECUTABLE [ARGS]`
  std::vector<std::string> replaces;
  /// Launch the nodes placed on this host ("" = nodes without `host:`).
  std::string host;
  /// Namespace of this running instance (default: the graph name).
  std::string ns;
  /// Stop after this many seconds; 0 = until the nodes finish or a signal arrives.
  double duration_s = 0;
  /// Also write each node's output to DIR/NODE.log.
  std::string log_dir;
  /// Print a JSON summary as the last stdout line.
  bool json = false;
  /// `--record FILE.db`: record the graph's topics from its first message (fires record joins
  /// the graph as a node, so the sources wait for it too).
  std::string record;
  /// `--record-topic NODE/OUTPUT`: only these (default: every topic of this host's nodes).
  std::vector<std::string> record_topics;
  /// Replace an existing recording.
  bool record_overwrite = false;
};

/// Runs the graph. Returns 0 when every node finished or the launch was stopped (a signal, the
/// duration) and every node stopped within the graph's stop_timeout; 1 when a node failed for good
/// or the graph never became ready; 2 for bad input (the graph, --set, --replace), with the
/// reasons on stderr; 3 when it was stopped but a node had to be killed at the end of the stop
/// budget (its last output may be incomplete; the summary names it).
int launch(const LaunchOptions& opts);

}  // namespace fires::launch
