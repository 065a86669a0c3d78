// The node entry point: command line, graph file, Node, run (see run_node.hpp).
#include "fires/graph_file/run_node.hpp"

#include <filesystem>
#include <iostream>

#include "fires/runtime/event_loop.hpp"

namespace fires::graph_file {

using runtime::Node;
using runtime::NodeInterface;
using runtime::NodeOptions;

int run_node(int argc, char** argv, const runtime::NodeInterface& iface,
             const std::function<void(runtime::Node&)>& setup) {
  const std::string prog = std::filesystem::path(argv[0]).filename().string();
  std::string graph_path, id, ns, control, log_level = "info";
  std::vector<std::string> sets;
  auto usage_error = [&](const std::string& msg) {
    std::cerr << prog << ": " << msg << " (try --help)\n";
    return 2;
  };
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](std::string& out) {
      if (i + 1 >= argc) return false;
      out = argv[++i];
      return true;
    };
    if (a == "-h" || a == "--help") {
      std::cout << iface.help_text(prog);
      return 0;
    } else if (a == "--describe") {
      std::cout << iface.to_json() << "\n";
      return 0;
    } else if (a == "--graph") {
      if (!value(graph_path)) return usage_error("--graph needs a file");
    } else if (a == "--id") {
      if (!value(id)) return usage_error("--id needs a node id");
    } else if (a == "--namespace") {
      if (!value(ns)) return usage_error("--namespace needs a name");
    } else if (a == "--control") {
      if (!value(control)) return usage_error("--control needs an endpoint");
    } else if (a == "--log-level") {
      if (!value(log_level)) return usage_error("--log-level needs a level");
    } else if (a == "--set") {
      std::string s;
      if (!value(s)) return usage_error("--set needs PARAM=VALUE");
      sets.push_back(s);
    } else {
      return usage_error("unknown option '" + a + "'");
    }
  }
  if (graph_path.empty()) return usage_error("--graph FILE is required");
  if (id.empty()) return usage_error("--id NODE_ID is required");

  Diagnostics diag;
  GraphSpec g = load_graph(graph_path, diag);
  if (!diag.ok()) {
    std::cerr << diag.format();
    return 2;
  }
  if (!ns.empty()) g.ns = ns;
  for (const auto& s : sets) {
    const std::string err = apply_set(g, id + "." + s);
    if (!err.empty()) return usage_error(err);
  }
  try {
    NodeOptions opts;
    opts.control_endpoint = control;
    opts.log_level = log_level;
    Node node(g, id, iface, opts);
    try {
      setup(node);
    } catch (const std::invalid_argument& e) {
      std::cerr << prog << ": node '" << id << "': " << e.what() << "\n";
      return 2;
    }
    runtime::StopSignals::install();
    return node.run();
  } catch (const std::invalid_argument& e) {
    std::cerr << prog << ": " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << prog << ": node '" << id << "' failed: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace fires::graph_file
