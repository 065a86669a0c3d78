// Subcommands of the `fires` CLI. Each parses its own options and returns the exit code
// (0 ok, 1 failure, 2 bad usage or input — docs/architecture.md §5).
#pragma once

#include <string>
#include <vector>

#include "fires/args/parse.hpp"

namespace fires::cli {

struct Command {
  const char* name;
  const char* summary;
  int (*run)(int argc, char** argv);  // argv[0] is "fires NAME"
};

const std::vector<Command>& commands();

int cmd_launch(int argc, char** argv);
int cmd_validate(int argc, char** argv);
int cmd_tap(int argc, char** argv);
int cmd_topics(int argc, char** argv);
int cmd_latency(int argc, char** argv);
int cmd_record(int argc, char** argv);
int cmd_info(int argc, char** argv);
int cmd_replay(int argc, char** argv);
int cmd_sketch(int argc, char** argv);

/// CLI11 under the CLI contract: 0 after --help, 2 after a usage error, -1 to go on.
using args::parse;

}  // namespace fires::cli
