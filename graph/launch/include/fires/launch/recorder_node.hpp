// fires/launch/recorder_node.hpp — `fires launch GRAPH --record FILE.db`: a `fires record` process
// that joins the graph as a node, so every publisher waits for it and the recording holds the
// very first message of each stream.
#pragma once

#include <string>
#include <vector>

#include "fires/graph_file/graph_file.hpp"

namespace fires::launch {

struct RecorderNodeOptions {
  /// The recording to write (made absolute).
  std::string output;
  /// Topics "node/output" to record; empty = every topic of the nodes on `host`, _stats and
  /// _diag included.
  std::vector<std::string> topics;
  /// Host the launcher runs for ("" = the default host); only its nodes' topics are recorded.
  std::string host;
  /// Replace an existing file.
  bool overwrite = false;
};

/// Appends a node (id `fires_record`, or `fires_record2`... when taken) that runs
/// `fires record -o FILE --append` with one input per topic (named t0, t1, ...), supervised with
/// the node defaults (restart_policy on-failure, critical): a restarted recorder goes on in the
/// same file. With `overwrite` an existing FILE (and its -wal/-shm) is removed here, once all
/// topics are valid. Call after validate_graph: output types must be known. Returns an error
/// sentence naming the problem (unknown topic, topic on another host, FILE exists) or "".
std::string add_recorder_node(graph_file::GraphSpec& g, const RecorderNodeOptions& opts);

}  // namespace fires::launch
