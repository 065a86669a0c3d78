#pragma once
// Reading a hand-written YAML file (rig, scene, motion script) with errors that name the file and
// line: the checks every such reader repeats — unknown keys, a mapping where one is needed, finite
// numbers. Readers derive from FileContext and add their own typed getters.

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <initializer_list>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>

namespace fires::yaml {

/// Error context for the nodes of one YAML file. Every failure throws std::invalid_argument with
/// the message "FILE:LINE: what" (LINE is "?" when yaml-cpp has no mark for the node).
struct FileContext {
  explicit FileContext(std::string file_name) : file(std::move(file_name)) {}

  std::string file;

  /// Throws std::invalid_argument "FILE:LINE: what" for node `n`.
  [[noreturn]] void fail(const YAML::Node& n, const std::string& what) const {
    const auto m = n.Mark();
    throw std::invalid_argument(file + ":" + (m.line >= 0 ? std::to_string(m.line + 1) : "?") + ": " + what);
  }

  /// Requires `map` to be a mapping whose keys are all in `allowed`; the error lists them.
  void keys(const YAML::Node& map, const std::string& what, std::initializer_list<const char*> allowed) const {
    if (!map.IsMap()) fail(map, what + " must be a mapping");
    const std::set<std::string> ok(allowed.begin(), allowed.end());
    for (const auto& kv : map) {
      const auto k = kv.first.as<std::string>();
      if (ok.count(k)) continue;
      std::string list;
      for (const auto* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      fail(kv.first, "unknown key '" + k + "' in " + what + " (allowed: " + list + ")");
    }
  }

  /// The node as a finite number; `what` names it in the error.
  double num(const YAML::Node& n, const std::string& what) const {
    double v = 0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(n, what + " must be a number");
    }
    if (!std::isfinite(v)) fail(n, what + " must be a finite number");
    return v;
  }
};

}  // namespace fires::yaml
