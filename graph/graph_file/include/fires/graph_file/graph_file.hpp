// fires/graph_file/graph_file.hpp — the declarative graph (config/*.yaml): model, loader, checks,
// endpoint resolution.
//
// Loading never throws for bad input: every problem becomes a Problem with file:line:column and
// a hint, so `fires validate` can report all of them at once. The graph format is documented in
// docs/graph-format.md.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "fires/runtime/interface.hpp"

namespace fires::graph_file {

struct Mark {
  int line = 0;    // 1-based; 0 = unknown
  int column = 0;  // 1-based
};

struct Problem {
  Mark mark;
  std::string message;
  std::string hint;
};

/// Problems found while loading or validating one file.
struct Diagnostics {
  std::string file;
  std::vector<Problem> problems;

  void error(Mark m, std::string message, std::string hint = {}) {
    problems.push_back({m, std::move(message), std::move(hint)});
  }
  bool ok() const { return problems.empty(); }
  /// "file:line:col: error: message (hint: ...)" lines, sorted by position.
  std::string format() const;
};

enum class QueuePolicy { Queue, KeepLast };
enum class RestartPolicy { Never, OnFailure, Always };
const char* to_string(QueuePolicy p);
const char* to_string(RestartPolicy p);

struct InputSpec {
  std::string name;
  /// "node/output" as written.
  std::string from;
  std::string from_node;
  std::string from_output;
  /// Optional declared type (fully qualified once loaded); empty = take the output's.
  std::string type;
  QueuePolicy policy = QueuePolicy::Queue;
  /// Queue depth in messages; 0 = default (queue: 1000, keep_last: 1).
  int depth = 0;
  /// Warn when no message arrives for this long, seconds; 0 = never.
  double input_timeout_s = 0;
  Mark mark;

  int effective_depth() const { return depth > 0 ? depth : (policy == QueuePolicy::Queue ? 1000 : 1); }
};

struct OutputSpec {
  std::string name;
  /// Fully qualified message type.
  std::string type;
  /// Explicit endpoint ("ipc://...", "tcp://host:port"); empty = derived.
  std::string endpoint;
  /// tcp port for a derived tcp endpoint; 0 = base port + index.
  int port = 0;
  /// Send high-water mark in messages (per subscriber); 0 = default 1000.
  int hwm = 0;
  Mark mark;
};

struct NodeSpec {
  std::string id;
  std::string executable;
  std::vector<std::string> args;
  /// Parameter values as written (a YAML mapping; may be null).
  YAML::Node params;
  std::vector<InputSpec> inputs;
  std::vector<OutputSpec> outputs;
  RestartPolicy restart_policy = RestartPolicy::OnFailure;
  int max_restarts = 3;
  double restart_delay_s = 0.5;
  double restart_delay_max_s = 10.0;
  /// Kill and restart a node whose heartbeats stop for this long, seconds; 0 = no check.
  double health_check_timeout_s = 5.0;
  /// Giving up on a critical node stops the whole graph.
  bool critical = true;
  std::string host;
  std::map<std::string, std::string> env;
  Mark mark;
  std::map<std::string, Mark> key_marks;

  const InputSpec* find_input(const std::string& n) const;
  const OutputSpec* find_output(const std::string& n) const;
  Mark mark_of(const std::string& key) const;
};

struct HostSpec {
  std::string name;
  std::string address = "127.0.0.1";
  /// Interface tcp outputs of this host bind to; empty = address.
  std::string bind;
  Mark mark;
};

enum class Transport { Ipc, Tcp };

struct GraphSpec {
  std::string path;
  std::string name;
  std::string description;
  Transport transport = Transport::Ipc;
  int tcp_base_port = 47100;
  double startup_timeout_s = 15.0;
  double heartbeat_interval_s = 0.25;
  double stop_timeout_s = 1.5;
  double stats_interval_s = 1.0;
  std::vector<NodeSpec> nodes;
  std::map<std::string, HostSpec> hosts;
  /// Namespace of a running instance (default: name); set by the launcher.
  std::string ns;

  const NodeSpec* find_node(const std::string& id) const;
  NodeSpec* find_node(const std::string& id);
};

/// Implicit outputs every node has: runtime statistics and diagnostics.
inline constexpr const char* kStatsOutput = "_stats";
inline constexpr const char* kDiagOutput = "_diag";

/// Parses a graph file. Structural problems (syntax, unknown fields, wrong value types,
/// duplicate ids, malformed wiring) go to `diag`; the returned spec holds what could be read.
GraphSpec load_graph(const std::string& path, Diagnostics& diag);
/// Same from text (path used for messages only).
GraphSpec parse_graph(const std::string& text, const std::string& path, Diagnostics& diag);

/// Serialises a graph (with params, namespace) to YAML that load_graph reads back.
std::string to_yaml(const GraphSpec& g);

/// Applies `--set node.param=value` (value parsed as YAML). Returns an error sentence or "".
std::string apply_set(GraphSpec& g, const std::string& assignment);
/// Applies `--replace node=EXECUTABLE [ARGS...]`, or `--replace node=replay:FILE.db [ARGS...]`,
/// which runs `fires replay FILE.db --node NODE ARGS...` in the node's place (it publishes the
/// node's recorded outputs under the node's id; the node's params and inputs are dropped).
/// Returns an error sentence or "".
std::string apply_replace(GraphSpec& g, const std::string& assignment);

/// Where executables are looked up: the directory of the running binary, then PATH.
/// Returns the absolute path or "" when not found. Paths with a '/' are taken relative to
/// the graph file's directory first, then the working directory.
std::string resolve_executable(const std::string& exe, const std::string& graph_dir);

/// Runs `EXE ARGS --describe` (5 s timeout) and parses it; `args` are the node's `args:`, which
/// come before the runtime's own options when it runs too (a node whose interface depends on
/// them, such as `fires replay FILE`, describes itself as it will run). Returns nullopt with
/// `error` set when the executable fails or is not a FIRES node.
std::optional<runtime::NodeInterface> describe_executable(const std::string& exe_path, std::string& error,
                                                          const std::vector<std::string>& args = {});

struct ValidateOptions {
  /// Run executables with --describe to type-check ports and params.
  bool describe = true;
};

/// Interfaces obtained while validating, by node id (used by the launcher and tools).
using InterfaceMap = std::map<std::string, runtime::NodeInterface>;

/// Semantic checks: executables exist, wiring refers to existing outputs, types agree, required
/// inputs are connected, params exist with the right types, hosts are declared, endpoints are
/// valid and unique. Fills in output types left to the executable and resolves executables to
/// absolute paths in `g`.
InterfaceMap validate_graph(GraphSpec& g, Diagnostics& diag, const ValidateOptions& opts = {});

/// Parameter values for a node: interface defaults overridden by the graph's params. Throws
/// std::invalid_argument naming the parameter when a value has the wrong type or is unknown.
runtime::Params resolve_params(const NodeSpec& node, const runtime::NodeInterface& iface);

// ---- endpoints --------------------------------------------------------------------------

/// Root of runtime files: $FIRES_RUN_DIR, else $XDG_RUNTIME_DIR/fires, else /tmp/fires-UID.
std::string run_dir();
/// Directory of one running namespace.
std::string namespace_dir(const std::string& ns);

struct Endpoint {
  std::string bind;
  std::string connect;
};

/// Endpoint of a node's output (also the implicit _stats/_diag outputs).
/// Throws std::invalid_argument when the node or output does not exist.
Endpoint output_endpoint(const GraphSpec& g, const std::string& node, const std::string& output);
/// Launcher control endpoint for one host ("" = the default host).
std::string control_endpoint(const GraphSpec& g, const std::string& host);
/// Subscribers wired to an output, as "node/input".
std::vector<std::string> subscribers_of(const GraphSpec& g, const std::string& node, const std::string& output);

/// Edit-distance suggestion among candidates ("" when nothing is close).
std::string closest(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace fires::graph_file
