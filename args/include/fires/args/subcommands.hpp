// fires/args/subcommands.hpp — "PROGRAM COMMAND [OPTIONS]" front ends (`fires`, `meshproc`): the
// usage listing and the dispatch on argv[1], under the command-line contract of
// docs/architecture.md §5 (help on stdout and exit 0, a usage error is one sentence and exit 2).
#pragma once

#include <algorithm>
#include <cstddef>
#include <functional>
#include <iostream>
#include <string>
#include <vector>

namespace fires::args {

/// One subcommand. `run` gets argv with argv[0] = "PROGRAM NAME" and returns the exit code.
struct Subcommand {
  std::string name;
  std::string summary;
  std::function<int(int argc, char** argv)> run;
};

/// "Usage: PROGRAM COMMAND [OPTIONS] ..." followed by one aligned line per command and `epilogue`.
inline std::string subcommand_usage(const std::string& program, const std::vector<Subcommand>& commands,
                                    const std::string& epilogue = {}) {
  std::size_t width = 0;
  for (const auto& c : commands) width = std::max(width, c.name.size());
  std::string s =
      "Usage: " + program + " COMMAND [OPTIONS]   (" + program + " COMMAND --help for details)\n\nCommands:\n";
  for (const auto& c : commands) s += "  " + c.name + std::string(width + 2 - c.name.size(), ' ') + c.summary + "\n";
  return s + epilogue;
}

/// Runs the command argv[1] names and returns its exit code. No command: the usage on stderr, 2;
/// -h, --help or help: the usage on stdout, 0; an unknown name: one sentence on stderr, 2.
/// Exceptions from the command propagate (each program maps them to its exit codes).
inline int dispatch_subcommand(const std::string& program, const std::vector<Subcommand>& commands, int argc,
                               char** argv, const std::string& epilogue = {}) {
  if (argc < 2) {
    std::cerr << subcommand_usage(program, commands, epilogue);
    return 2;
  }
  const std::string name = argv[1];
  if (name == "-h" || name == "--help" || name == "help") {
    std::cout << subcommand_usage(program, commands, epilogue);
    return 0;
  }
  for (const auto& c : commands)
    if (c.name == name) {
      std::string prog = program + " " + name;
      argv[1] = prog.data();
      return c.run(argc - 1, argv + 1);
    }
  std::cerr << program << ": unknown command '" << name << "' (try " << program << " --help)\n";
  return 2;
}

}  // namespace fires::args
