// fires/graph_file/run_node.hpp — the entry point of a node executable: its command line
// (--help, --describe, --graph FILE --id ID, --namespace, --control, --log-level, --set), its entry
// of the graph file, then the runtime's Node (fires/runtime/node.hpp) and its event loop.
#pragma once

#include <functional>

#include "fires/runtime/interface.hpp"
#include "fires/runtime/node.hpp"

namespace fires::graph_file {

/// Entry point of a node executable: handles --help/--describe, loads the graph, builds the
/// Node, calls setup (register callbacks there), runs. Exit codes: 0 ok, 2 bad usage or
/// configuration (one sentence on stderr), 1 failure at run time.
int run_node(int argc, char** argv, const runtime::NodeInterface& iface,
             const std::function<void(runtime::Node&)>& setup);

}  // namespace fires::graph_file
