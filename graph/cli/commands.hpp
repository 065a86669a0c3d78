// Subcommands of the `fires` CLI. Each parses its own options and returns the exit code
// (0 ok, 1 failure, 2 bad usage or input — docs/architecture.md §5).
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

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

/// Parses with CLI11 and maps its outcomes onto the CLI contract: --help prints and returns 0,
/// a usage error prints one sentence and returns 2. Returns -1 when parsing succeeded.
int parse(CLI::App& app, int argc, char** argv);

}  // namespace fires::cli
