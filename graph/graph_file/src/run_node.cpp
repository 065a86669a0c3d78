// The node entry point: command line, graph file, Node, run (see run_node.hpp).
#include "fires/graph_file/run_node.hpp"

#include <filesystem>
#include <iostream>

#include "fires/args/parse.hpp"
#include "fires/graph_file/graph_file.hpp"
#include "fires/runtime/event_loop.hpp"

namespace fires::graph_file {

int run_node(int argc, char** argv, const runtime::NodeInterface& iface,
             const std::function<void(runtime::Node&)>& setup) {
  const std::string prog = std::filesystem::path(argv[0]).filename().string();
  std::string graph_path, id, ns, control, log_level = "info";
  std::vector<std::string> sets;
  bool describe = false;
  CLI::App app(iface.summary(), prog);
  // As `fires launch` passes them; a repeated option takes its last value, --set accumulates.
  for (auto [name, value] : {std::pair{"--graph", &graph_path},
                             {"--id", &id},
                             {"--namespace", &ns},
                             {"--control", &control},
                             {"--log-level", &log_level}})
    app.add_option(name, *value)->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  app.add_option("--set", sets)->allow_extra_args(false);
  app.add_flag("--describe", describe);
  if (const int r = args::parse(app, argc, argv, iface.help_text(prog)); r >= 0) return r;
  if (describe) {
    std::cout << iface.to_json() << "\n";
    return 0;
  }
  auto usage_error = [&](const std::string& msg) {
    std::cerr << prog << ": " << msg << " (try --help)\n";
    return 2;
  };
  if (graph_path.empty()) return usage_error("--graph FILE is required");
  if (id.empty()) return usage_error("--id NODE_ID is required");

  Diagnostics diag;
  GraphSpec g = load_graph(graph_path, diag);
  if (!diag.ok()) {
    std::cerr << diag.format();
    return 2;
  }
  if (!ns.empty()) g.ns = ns;
  for (const auto& s : sets)
    if (!apply_set(g, id + "." + s, diag)) return usage_error(diag.summary());
  const runtime::NodeConfig cfg = node_config(g, id, iface, diag);
  if (!diag.ok()) {
    std::cerr << prog << ": " << diag.summary() << "\n";
    return 2;
  }
  try {
    runtime::NodeOptions opts;
    opts.control_endpoint = control;
    opts.log_level = log_level;
    runtime::Node node(cfg, iface, opts);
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
