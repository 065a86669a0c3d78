// fires-iss scripts: a YAML file of ISS operations (format in docs/iss-scripts.md).
#pragma once

#include <stdexcept>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "fires/geometry/iss/session.hpp"

namespace fires::iss_tool {

/// A malformed script or curve file; what() is "FILE:LINE: sentence".
class ScriptError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ScriptOperation {
  geometry::iss::Operation op;
  int line = 0;  ///< 1-based line of the entry in the script
};

struct Script {
  /// Tolerance overrides (`tolerance:`: field, value, line), applied on top of the session's.
  std::vector<std::tuple<std::string, double, int>> tolerance;
  int tolerance_line = 1;
  std::optional<bool> snap;  ///< `snap:` the vertex snapping mode
  std::vector<ScriptOperation> operations;
};

/// Reads and checks a script; curve files (`file:`) are read relative to the script's folder.
/// Throws ScriptError naming FILE:LINE for the first problem.
Script read_script(const std::string& path);

/// Applies a script's tolerance overrides; throws ScriptError (FILE: sentence) for an unknown
/// field or a value IssTolerances::check() refuses.
geometry::iss::IssTolerances apply_tolerances(const Script& script, geometry::iss::IssTolerances base,
                                              const std::string& path);

}  // namespace fires::iss_tool
