// fires/args/parse.hpp — the one way FIRES programs parse their command line: CLI11, mapped onto
// the command-line contract of docs/architecture.md §5 (--help prints and exits 0; a usage error
// is one sentence on stderr and exit 2).
#pragma once

#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace fires::args {

/// Parses argv into `app`. Returns 0 after printing the help (`help_text`, or CLI11's own when
/// empty) for -h/--help, 2 after printing "NAME: what (try --help)" for a usage error, and -1 when
/// the program should go on.
inline int parse(CLI::App& app, int argc, const char* const* argv, const std::string& help_text = {}) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::cout << (help_text.empty() ? app.help() : help_text);
    return 0;
  } catch (const CLI::ParseError& e) {
    std::cerr << app.get_name() << ": " << e.what() << " (try --help)\n";
    return 2;
  }
  return -1;
}

/// A command line given as strings (argv[0] first), e.g. one a program builds for itself.
inline int parse(CLI::App& app, const std::vector<std::string>& argv, const std::string& help_text = {}) {
  std::vector<const char*> c;
  for (const auto& a : argv) c.push_back(a.c_str());
  return parse(app, static_cast<int>(c.size()), c.data(), help_text);
}

}  // namespace fires::args
