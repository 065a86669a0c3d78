// fires/args/parse_or_throw.hpp — parse.hpp's contract for programs that report errors by
// exception and map them to exit codes in main (meshproc, meshviz): the help is printed and `Help`
// thrown; a usage error throws `Usage` with CLI11's sentence followed by `suffix` (the program's
// own "(try ... --help)" hint), which main prints as one line before exiting 2.
#pragma once

#include <iostream>
#include <string>

#include <CLI/CLI.hpp>

namespace fires::args {

/// Parses argv into `app`; throws Help{} after printing the help on stdout, or
/// Usage(what + suffix) for a usage error. Returns normally when the program should go on.
template <class Help, class Usage>
void parse_or_throw(CLI::App& app, int argc, const char* const* argv, const std::string& suffix) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::cout << app.help();
    throw Help{};
  } catch (const CLI::ParseError& e) {
    throw Usage(std::string(e.what()) + suffix);
  }
}

}  // namespace fires::args
