// fires/runtime/params.hpp — a node's parameters from its stage's Params struct, so that
// `--help`, `--describe`, the graph's validation and the code cannot drift: the struct is the only
// home of the defaults, and one visitor over (name, field, doc) both declares and reads them.
//
// A stage's Params (no runtime include, docs/architecture.md §3) has
//   template <class V> void visit(V&& v) { v("gate_px", gate_px, "association gate, px"); ... }
// and optionally `void validate() const` (throws std::invalid_argument). Field types: double,
// int, std::int64_t, bool, std::string, std::vector<double>, std::vector<std::string>, and
// Eigen::Vector3d (a list of three numbers).
//
//   runtime::declare_params<triangulator::Params>(iface);                 // in main, before run_node
//   const auto p = runtime::read_params<triangulator::Params>(node);      // in setup
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include <Eigen/Core>

#include "fires/runtime/interface.hpp"
#include "fires/runtime/node.hpp"

namespace fires::runtime {

/// The 3-vector parameter `name`: a list of three finite numbers. Throws std::invalid_argument
/// "NAME needs three finite numbers [x, y, z]" otherwise.
inline Eigen::Vector3d vec3_param(const Params& params, const std::string& name) {
  const auto v = params.get<std::vector<double>>(name);
  if (v.size() != 3 || !std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2]))
    throw std::invalid_argument(name + " needs three finite numbers [x, y, z]");
  return {v[0], v[1], v[2]};
}

/// The command-line flag of parameter `name`: "--" + name with '_' → '-'.
inline std::string param_flag(const std::string& name) {
  std::string f = "--" + name;
  for (auto& c : f)
    if (c == '_') c = '-';
  return f;
}

/// `text` given for `flag` as a value of type t, in the command-line form: a number, true|1|on or
/// false|0|off, a comma-separated list (X,Y,...; empty items skipped), or the text itself. Throws
/// std::invalid_argument "FLAG: 'TEXT' is not a valid TYPE".
inline ParamValue parse_param_text(const std::string& text, ParamType t, const std::string& flag) {
  const auto bad = [&] { return std::invalid_argument(flag + ": '" + text + "' is not a valid " + to_string(t)); };
  const auto number = [&](const std::string& s, auto parse) {
    std::size_t used = 0;
    try {
      const auto v = parse(s, &used);
      if (used == s.size()) return v;
    } catch (const std::logic_error&) {
    }
    throw bad();
  };
  const auto dbl = [](const std::string& s, std::size_t* used) { return std::stod(s, used); };
  const auto items = [&] {
    std::vector<std::string> out;
    for (std::size_t a = 0, b; a <= text.size(); a = b + 1) {
      b = std::min(text.find(',', a), text.size());
      if (b > a) out.push_back(text.substr(a, b - a));
    }
    return out;
  };
  switch (t) {
    case ParamType::Double: return number(text, dbl);
    case ParamType::Int:
      return number(text, [](const std::string& s, std::size_t* used) { return std::int64_t{std::stoll(s, used)}; });
    case ParamType::Bool:
      if (text == "true" || text == "1" || text == "on") return true;
      if (text == "false" || text == "0" || text == "off") return false;
      throw bad();
    case ParamType::DoubleList: {
      std::vector<double> v;
      for (const auto& item : items()) v.push_back(number(item, dbl));
      return v;
    }
    case ParamType::StringList: return items();
    case ParamType::String: break;
  }
  return text;
}

/// The params of iface for a command line: a parameter in `given` (name → the text of its flag) is
/// parse_param_text(text), the others keep their defaults. Throws std::invalid_argument.
inline Params params_from_text(const NodeInterface& iface, const std::map<std::string, std::string>& given) {
  std::map<std::string, ParamValue> values;
  for (const auto& d : iface.params()) {
    const auto it = given.find(d.name);
    values[d.name] = it == given.end() ? d.default_value : parse_param_text(it->second, d.type, param_flag(d.name));
  }
  return Params(std::move(values));
}

namespace detail {
template <class T>
ParamValue param_value(const T& v) {
  if constexpr (std::is_same_v<T, Eigen::Vector3d>)
    return std::vector<double>{v.x(), v.y(), v.z()};
  else if constexpr (std::is_same_v<T, int>)
    return std::int64_t{v};
  else
    return v;
}

template <class T>
void read_field(const Params& params, const std::string& name, T& field) {
  if constexpr (std::is_same_v<T, Eigen::Vector3d>)
    field = vec3_param(params, name);
  else
    field = params.get<T>(name);
}

template <class P>
concept Validated = requires(const P& p) {
  p.validate();
};
}  // namespace detail

/// Declares every field of P (its default as in `defaults`) as a parameter of the node.
template <class P>
NodeInterface& declare_params(NodeInterface& iface, P defaults = P{}) {
  defaults.visit([&](const char* name, const auto& field, const char* doc) {
    const ParamValue v = detail::param_value(field);
    std::visit([&](const auto& x) { iface.param(name, x, doc); }, v);
  });
  return iface;
}

/// The resolved values of P's parameters (graph values over the declared defaults), validated.
template <class P>
P read_params(const Params& params) {
  P p;
  p.visit([&](const char* name, auto& field, const char*) { detail::read_field(params, name, field); });
  if constexpr (detail::Validated<P>) p.validate();
  return p;
}
template <class P>
P read_params(const Node& node) {
  return read_params<P>(node.params());
}

}  // namespace fires::runtime
