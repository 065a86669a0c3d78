// fires/runtime/param_flags.hpp — the command line of a program that also runs stand-alone, with
// a node's params as its flags (`--rate-hz 50` for param rate_hz), parsed by CLI11 like every
// other tool. The values go through parse_param_text (fires/runtime/params.hpp), so a graph's
// params and the flags accept the same values and fail with the same sentences.
//
//   const auto cl = runtime::parse_param_flags(argc, argv, iface, "fires-pen-sim", about);
//   if (const int* code = std::get_if<int>(&cl)) return *code;   // --help (0) or bad usage (2)
//   const auto p = runtime::read_params<pen_sim::Params>(std::get<runtime::ParamFlags>(cl).params);
//
// Needs fires_args (CLI11 under fires/args/parse.hpp) linked.
#pragma once

#include <iostream>
#include <map>
#include <string>
#include <variant>

#include <CLI/CLI.hpp>

#include "fires/args/parse.hpp"
#include "fires/runtime/interface.hpp"
#include "fires/runtime/params.hpp"

namespace fires::runtime {

struct ParamFlags {
  Params params;
  bool json = false;  ///< --json given
};

/// Parses --FLAG VALUE for every param of iface (defaults where not given) and --json. Returns the
/// values, or the exit code after printing: 0 for --help (on stdout), 2 for an unknown option or a
/// bad value (one sentence "PROGRAM: ..." on stderr).
inline std::variant<ParamFlags, int> parse_param_flags(int argc, char** argv, const NodeInterface& iface,
                                                       const std::string& program, const std::string& about) {
  CLI::App app(about, program);
  std::map<std::string, std::string> given;  // param name → the text of its flag
  const std::map<ParamType, std::string> type_names{{ParamType::DoubleList, "X,Y,..."},
                                                    {ParamType::Double, "NUM"},
                                                    {ParamType::Int, "INT"},
                                                    {ParamType::Bool, "true|false"}};
  for (const auto& d : iface.params())
    app.add_option_function<std::string>(
           param_flag(d.name), [&given, n = d.name](const std::string& v) { given[n] = v; },
           d.help + " [default " + format_param(d.default_value) + "]")
        ->type_name(type_names.count(d.type) ? type_names.at(d.type) : "TEXT");
  ParamFlags out;
  app.add_flag("--json", out.json, "print a JSON summary as the last line of stdout");
  if (const int code = args::parse(app, argc, argv); code >= 0) return code;
  try {
    out.params = params_from_text(iface, given);
  } catch (const std::invalid_argument& e) {
    std::cerr << program << ": " << e.what() << "\n";
    return 2;
  }
  return out;
}

}  // namespace fires::runtime
