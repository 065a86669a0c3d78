// `fires`: the command-line front end of the runtime (docs/architecture.md §5).
#include <iostream>
#include <vector>

#include "commands.hpp"
#include "fires/args/subcommands.hpp"

namespace fires::cli {

const std::vector<Command>& commands() {
  static const std::vector<Command> list = {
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
  std::vector<fires::args::Subcommand> list;
  for (const auto& c : fires::cli::commands())
    list.push_back({c.name, c.summary, [&c](int ac, char** av) {
                      try {
                        return c.run(ac, av);
                      } catch (const std::exception& e) {
                        std::cerr << av[0] << ": internal error: " << e.what() << "\n";
                        return 1;
                      }
                    }});
  return fires::args::dispatch_subcommand("fires", list, argc, argv);
}
