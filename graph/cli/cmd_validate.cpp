#include <iostream>

#include "commands.hpp"
#include "fires/graph_file/graph_file.hpp"
#include "fires/launch/describe.hpp"

namespace fires::cli {

int cmd_validate(int argc, char** argv) {
  CLI::App app(
      "Checks a graph file: structure, unknown fields, executables, wiring, message types, required\n"
      "inputs and parameters (by asking each executable for its interface with --describe).\n"
      "Reports every problem as FILE:LINE:COLUMN with a hint; exit code 2 when there is any.",
      "fires validate");
  std::string path;
  std::vector<std::string> sets, replaces;
  bool no_describe = false;
  app.add_option("graph", path, "graph file")->required();
  app.add_option("--set", sets, "apply NODE.PARAM=VALUE before checking (repeatable)");
  app.add_option("--replace", replaces, "apply NODE=EXECUTABLE before checking (repeatable)");
  app.add_flag("--no-describe", no_describe, "do not run the executables (skips port, type and parameter checks)");
  if (int r = parse(app, argc, argv); r >= 0) return r;

  graph_file::Diagnostics diag;
  graph_file::GraphSpec g = graph_file::load_graph(path, diag);
  if (diag.ok()) {
    for (const auto& s : sets) graph_file::apply_set(g, s, diag);
    for (const auto& r : replaces) graph_file::apply_replace(g, r, diag);
  }
  if (diag.ok() || !g.nodes.empty()) {
    graph_file::ValidateOptions vo;
    if (!no_describe) vo.describe = launch::describe_executable;
    graph_file::validate_graph(g, diag, vo);
  }
  if (!diag.ok()) {
    std::cerr << diag.format() << path << ": " << diag.problems.size() << " problem(s)\n";
    return 2;
  }
  std::size_t edges = 0;
  for (const auto& n : g.nodes) edges += n.inputs.size();
  std::cout << path << ": OK (" << g.nodes.size() << " nodes, " << edges << " connections)\n";
  return 0;
}

}  // namespace fires::cli
