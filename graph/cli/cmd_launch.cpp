#include "commands.hpp"
#include "fires/launch/launcher.hpp"

namespace fires::cli {

int cmd_launch(int argc, char** argv) {
  CLI::App app(
      "Runs a graph: starts one process per node, waits until every connection is up, then starts the\n"
      "sources; restarts failed nodes per their restart_policy; stops everything on SIGINT/SIGTERM within\n"
      "the graph's stop_timeout (1.5 s), killing what still runs then (docs/runtime.md, \"Stopping\").\n"
      "Exit codes: 0 = finished, or stopped with every node stopping by itself; 1 = a node failed for good\n"
      "or the graph never became ready; 2 = bad input; 3 = stopped, but a node had to be killed at the end\n"
      "of the stop budget (its last output may be incomplete; the summary names it).",
      "fires launch");
  launch::LaunchOptions o;
  app.add_option("graph", o.graph_path, "graph file (config/*.yaml)")->required();
  app.add_option("--set", o.sets, "override a parameter: NODE.PARAM=VALUE (repeatable)");
  app.add_option("--replace", o.replaces, "run another executable for a node: NODE=EXECUTABLE [ARGS] (repeatable)");
  app.add_option("--host", o.host, "launch only the nodes placed on this host (graphs spanning machines)");
  app.add_option("--namespace", o.ns, "name of this running instance (default: the graph name)");
  app.add_option("--duration", o.duration_s, "stop after this many seconds once the graph is ready")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--log-dir", o.log_dir, "also write each node's output to DIR/NODE.log");
  app.add_flag("--json", o.json, "print a JSON summary as the last stdout line");
  app.add_option("--record", o.record,
                 "record the graph's topics into this SQLite file from the first message (see fires record)");
  app.add_option("--record-topic", o.record_topics,
                 "record only this topic NODE/OUTPUT (repeatable; default: all, _stats/_diag too)");
  app.add_flag("--record-overwrite", o.record_overwrite, "replace an existing recording");
  if (int r = parse(app, argc, argv); r >= 0) return r;
  return launch::launch(o);
}

}  // namespace fires::cli
