// `fires`: the command-line front end of the runtime (docs/architecture.md §5).
#include <cstring>
#include <iostream>
#include <string>

#include "commands.hpp"

namespace fires::cli {

const std::vector<Command>& commands() {
  static const std::vector<Command> list = {
      {"sketch", "the main job: a drawing session on the simulated pen, pen strokes in, a surface out", cmd_sketch},
      {"launch", "run a graph: one process per node, supervised", cmd_launch},
      {"validate", "check a graph file and report every problem with file:line", cmd_validate},
      {"tap", "print the messages of a topic as JSON lines, or its rate, bandwidth, latency", cmd_tap},
      {"topics", "list the topics of a running graph: type, publisher, subscribers, rate, drops", cmd_topics},
      {"latency", "where the milliseconds go: per-stage latency along a running pipeline", cmd_latency},
      {"record", "record topics into an SQLite file", cmd_record},
      {"info", "describe a recording: duration, topics, counts, rates, sizes, gaps", cmd_info},
      {"replay", "publish a recording again, with its timing, in place of its nodes", cmd_replay},
  };
  return list;
}

}  // namespace fires::cli

int main(int argc, char** argv) {
  using fires::cli::commands;
  auto usage = [] {
    std::string s = "Usage: fires COMMAND [OPTIONS]   (fires COMMAND --help for details)\n\nCommands:\n";
    for (const auto& c : commands())
      s += "  " + std::string(c.name) + std::string(10 - std::strlen(c.name), ' ') + c.summary + "\n";
    return s;
  };
  if (argc < 2) {
    std::cerr << usage();
    return 2;
  }
  const std::string name = argv[1];
  if (name == "-h" || name == "--help" || name == "help") {
    std::cout << usage();
    return 0;
  }
  for (const auto& c : commands())
    if (name == c.name) {
      std::string prog = "fires " + name;
      argv[1] = prog.data();
      try {
        return c.run(argc - 1, argv + 1);
      } catch (const std::exception& e) {
        std::cerr << "fires " << name << ": internal error: " << e.what() << "\n";
        return 1;
      }
    }
  std::cerr << "fires: unknown command '" << name << "' (try fires --help)\n";
  return 2;
}
