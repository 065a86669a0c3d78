// fires/runtime/interface.hpp — what a node executable declares about itself: inputs, outputs
// (with message types) and parameters (with types and defaults). `NODE --describe` prints it as
// JSON; `fires validate` reads that to type-check a graph without running it.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include "fires/msgs/messages.hpp"

namespace fires::runtime {

enum class ParamType { Int, Double, Bool, String, DoubleList, StringList };
using ParamValue = std::variant<std::int64_t, double, bool, std::string, std::vector<double>, std::vector<std::string>>;

const char* to_string(ParamType t);
ParamType type_of(const ParamValue& v);
/// Human-readable value (YAML flow style), e.g. `1.5`, `true`, `[1, 2]`.
std::string format_param(const ParamValue& v);

struct ParamDecl {
  std::string name;
  ParamType type = ParamType::String;
  ParamValue default_value;
  std::string help;
};

struct PortDecl {
  std::string name;
  /// Fully qualified message type.
  std::string type;
  std::string help;
  /// Inputs only: the graph must wire it.
  bool required = true;
};

/// Interface of one node executable.
class NodeInterface {
 public:
  NodeInterface() = default;
  NodeInterface(std::string kind, std::string summary) : kind_(std::move(kind)), summary_(std::move(summary)) {}

  template <msgs::Message T>
  NodeInterface& input(std::string name, std::string help, bool required = true) {
    inputs_.push_back({std::move(name), std::string(msgs::type_name<T>()), std::move(help), required});
    return *this;
  }
  template <msgs::Message T>
  NodeInterface& output(std::string name, std::string help) {
    outputs_.push_back({std::move(name), std::string(msgs::type_name<T>()), std::move(help), false});
    return *this;
  }
  NodeInterface& param(std::string name, std::int64_t def, std::string help) {
    return add(std::move(name), def, std::move(help));
  }
  NodeInterface& param(std::string name, int def, std::string help) {
    return add(std::move(name), std::int64_t{def}, std::move(help));
  }
  NodeInterface& param(std::string name, double def, std::string help) {
    return add(std::move(name), def, std::move(help));
  }
  NodeInterface& param(std::string name, bool def, std::string help) {
    return add(std::move(name), def, std::move(help));
  }
  NodeInterface& param(std::string name, const char* def, std::string help) {
    return add(std::move(name), std::string(def), std::move(help));
  }
  NodeInterface& param(std::string name, std::string def, std::string help) {
    return add(std::move(name), std::move(def), std::move(help));
  }
  NodeInterface& param(std::string name, std::vector<double> def, std::string help) {
    return add(std::move(name), std::move(def), std::move(help));
  }
  NodeInterface& param(std::string name, std::vector<std::string> def, std::string help) {
    return add(std::move(name), std::move(def), std::move(help));
  }

  const std::string& kind() const { return kind_; }
  const std::string& summary() const { return summary_; }
  const std::vector<PortDecl>& inputs() const { return inputs_; }
  const std::vector<PortDecl>& outputs() const { return outputs_; }
  const std::vector<ParamDecl>& params() const { return params_; }
  const PortDecl* find_input(const std::string& name) const;
  const PortDecl* find_output(const std::string& name) const;
  const ParamDecl* find_param(const std::string& name) const;

  /// JSON printed by `--describe`.
  std::string to_json() const;
  /// Parses `--describe` output. Throws std::invalid_argument with the reason.
  static NodeInterface from_json(const std::string& text);
  /// Text for `--help`.
  std::string help_text(const std::string& program) const;

 private:
  NodeInterface& add(std::string name, ParamValue def, std::string help) {
    params_.push_back({std::move(name), type_of(def), std::move(def), std::move(help)});
    return *this;
  }
  std::string kind_, summary_;
  std::vector<PortDecl> inputs_, outputs_;
  std::vector<ParamDecl> params_;
};

/// Resolved parameter values of a running node (declared defaults overridden by the graph).
class Params {
 public:
  Params() = default;
  explicit Params(std::map<std::string, ParamValue> values) : values_(std::move(values)) {}

  /// Value of a declared parameter. Throws std::logic_error when the name is not declared or
  /// T is not its declared type (a programming error in the node).
  template <class T>
  T get(const std::string& name) const {
    auto it = values_.find(name);
    if (it == values_.end()) throw std::logic_error("parameter '" + name + "' is not declared by this node");
    if constexpr (std::is_same_v<T, int>) {
      return static_cast<int>(get<std::int64_t>(name));
    } else if constexpr (std::is_same_v<T, std::size_t>) {
      return static_cast<std::size_t>(get<std::int64_t>(name));
    } else {
      if (auto* v = std::get_if<T>(&it->second)) return *v;
      throw std::logic_error("parameter '" + name + "' is read with the wrong type");
    }
  }
  const std::map<std::string, ParamValue>& values() const { return values_; }

 private:
  std::map<std::string, ParamValue> values_;
};

}  // namespace fires::runtime
