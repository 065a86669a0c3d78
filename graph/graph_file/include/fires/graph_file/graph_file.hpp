// fires/graph_file/graph_file.hpp — the declarative graph (config/*.yaml): model, loader, checks,
// command-line edits, endpoints, and the configuration of one node (node_config).
//
// One error convention: every function that checks input reports each problem it finds into a
// Diagnostics (message, hint, and file:line:column when the problem has a place in the file) and
// returns what it could make of the rest; callers test Diagnostics::ok(). Nothing here throws for
// bad input, so `fires validate` reports every problem at once. Lookups with a precondition
// (output_endpoint on a node and output that exist) throw std::logic_error when it is broken.
// The graph format is documented in docs/graph-format.md.
#pragma once

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "fires/runtime/endpoints.hpp"
#include "fires/runtime/interface.hpp"
#include "fires/runtime/node_config.hpp"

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

/// Problems found while loading, validating or editing one graph.
struct Diagnostics {
  std::string file;
  std::vector<Problem> problems;

  void error(Mark m, std::string message, std::string hint = {}) {
    problems.push_back({m, std::move(message), std::move(hint)});
  }
  bool ok() const { return problems.empty(); }
  /// "file:line:col: error: message (hint: ...)" lines, sorted by position.
  std::string format() const;
  /// The problems as one line, for a command-line error: "message (hint); message (hint)".
  std::string summary() const;
};

using runtime::QueuePolicy;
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
  /// Restarts allowed within any restart_window_s; one more fault in the window and the launcher
  /// gives up on the node (a rate, as systemd's start limits, so hours-long runs survive faults).
  int max_restarts = 5;
  double restart_window_s = 60.0;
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
  /// A node finishing normally waits this long for its subscribers to read its streams' end.
  double drain_timeout_s = 10.0;
  double stats_interval_s = 1.0;
  std::vector<NodeSpec> nodes;
  std::map<std::string, HostSpec> hosts;
  /// Namespace of a running instance (default: name); set by the launcher.
  std::string ns;

  const NodeSpec* find_node(const std::string& id) const;
  NodeSpec* find_node(const std::string& id);
};

/// Parses a graph file. Structural problems (syntax, unknown fields, wrong value types,
/// duplicate ids, malformed wiring) go to `diag`; the returned spec holds what could be read.
GraphSpec load_graph(const std::string& path, Diagnostics& diag);
/// Same from text (path used for messages only).
GraphSpec parse_graph(const std::string& text, const std::string& path, Diagnostics& diag);

/// Serialises a graph (with params, namespace) to YAML that load_graph reads back.
std::string to_yaml(const GraphSpec& g);

/// Applies `--set node.param=value` (value parsed as YAML). False, with the problem in `diag`,
/// when the assignment is malformed or names no node.
bool apply_set(GraphSpec& g, const std::string& assignment, Diagnostics& diag);
/// Applies `--replace node=EXECUTABLE [ARGS...]`, or `--replace node=replay:FILE.db [ARGS...]`,
/// which runs `fires replay FILE.db --node NODE ARGS...` in the node's place (it publishes the
/// node's recorded outputs under the node's id; the node's params and inputs are dropped).
/// False, with the problem in `diag`, when the assignment is malformed or names no node.
bool apply_replace(GraphSpec& g, const std::string& assignment, Diagnostics& diag);

/// Where executables are looked up: $FIRES_BIN_DIR, the directory of the running binary, then
/// PATH. Paths with a '/' are taken relative to the graph file's directory first, then the
/// working directory. The absolute path, or nullopt when there is no such executable.
std::optional<std::string> resolve_executable(const std::string& exe, const std::string& graph_dir);

/// Asks an executable for its interface (`EXE ARGS --describe`): the interface, or nullopt with
/// one problem in `diag` saying why not. launch::describe_executable runs the process.
using Describer = std::function<std::optional<runtime::NodeInterface>(
    const std::string& exe, const std::vector<std::string>& args, Diagnostics& diag)>;

struct ValidateOptions {
  /// Type-checks ports and params against each executable's interface; empty = skip those checks.
  Describer describe;
};

/// Interfaces obtained while validating, by node id (used by the launcher and tools).
using InterfaceMap = std::map<std::string, runtime::NodeInterface>;

/// Semantic checks: executables exist, wiring refers to existing outputs, types agree, required
/// inputs are connected, params exist with the right types, hosts are declared, endpoints are
/// valid and unique. Fills in output types left to the executable and resolves executables to
/// absolute paths in `g`.
InterfaceMap validate_graph(GraphSpec& g, Diagnostics& diag, const ValidateOptions& opts = {});

/// Parameter values for a node: interface defaults overridden by the graph's params. A value of
/// the wrong type or an undeclared name is a problem in `diag` (the default stays).
runtime::Params resolve_params(const NodeSpec& node, const runtime::NodeInterface& iface, Diagnostics& diag);

/// Everything node `id` needs to run as `iface` in graph `g`: its params, the endpoints, types and
/// queues of its inputs, its outputs (those only the executable declares too) and the implicit
/// _stats and _diag. Problems (no such node, an output or input the executable lacks, types that
/// disagree, a required input not wired, bad params) go to `diag`.
runtime::NodeConfig node_config(const GraphSpec& g, const std::string& id, const runtime::NodeInterface& iface,
                                Diagnostics& diag);

// ---- endpoints --------------------------------------------------------------------------

using runtime::Endpoint;

/// Endpoint of a node's output (also the implicit _stats/_diag outputs): the output's own
/// `endpoint:`, else tcp when the graph says so or a subscriber is on another host, else ipc in the
/// graph's namespace directory. Precondition: the node and output exist (else std::logic_error).
Endpoint output_endpoint(const GraphSpec& g, const std::string& node, const std::string& output);
/// Launcher control endpoint for one host ("" = the default host).
std::string control_endpoint(const GraphSpec& g, const std::string& host);
/// Subscribers wired to an output, as "node/input".
std::vector<std::string> subscribers_of(const GraphSpec& g, const std::string& node, const std::string& output);

/// Edit-distance suggestion among candidates ("" when nothing is close).
std::string closest(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace fires::graph_file
