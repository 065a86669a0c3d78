#include "fires/runtime/interface.hpp"

#include <sstream>

#include <nlohmann/json.hpp>

namespace fires::runtime {
using nlohmann::json;

const char* to_string(ParamType t) {
  switch (t) {
    case ParamType::Int: return "int";
    case ParamType::Double: return "double";
    case ParamType::Bool: return "bool";
    case ParamType::String: return "string";
    case ParamType::DoubleList: return "double_list";
    case ParamType::StringList: return "string_list";
  }
  return "?";
}

ParamType type_of(const ParamValue& v) { return static_cast<ParamType>(v.index()); }

std::string format_param(const ParamValue& v) {
  std::ostringstream os;
  std::visit(
      [&](const auto& x) {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, bool>) {
          os << (x ? "true" : "false");
        } else if constexpr (std::is_same_v<T, std::string>) {
          os << '"' << x << '"';
        } else if constexpr (std::is_same_v<T, std::vector<double>> || std::is_same_v<T, std::vector<std::string>>) {
          os << '[';
          for (std::size_t i = 0; i < x.size(); ++i) os << (i ? ", " : "") << x[i];
          os << ']';
        } else {
          os << x;
        }
      },
      v);
  return os.str();
}

namespace {
json value_json(const ParamValue& v) {
  return std::visit([](const auto& x) { return json(x); }, v);
}

ParamValue value_from_json(ParamType t, const json& j) {
  switch (t) {
    case ParamType::Int: return j.get<std::int64_t>();
    case ParamType::Double: return j.get<double>();
    case ParamType::Bool: return j.get<bool>();
    case ParamType::String: return j.get<std::string>();
    case ParamType::DoubleList: return j.get<std::vector<double>>();
    case ParamType::StringList: return j.get<std::vector<std::string>>();
  }
  throw std::invalid_argument("unknown parameter type");
}

ParamType param_type_from(const std::string& s) {
  for (int i = 0; i <= static_cast<int>(ParamType::StringList); ++i)
    if (s == to_string(static_cast<ParamType>(i))) return static_cast<ParamType>(i);
  throw std::invalid_argument("unknown parameter type '" + s + "'");
}

template <class V>
const typename V::value_type* find_by_name(const V& v, const std::string& name) {
  for (const auto& x : v)
    if (x.name == name) return &x;
  return nullptr;
}
}  // namespace

const PortDecl* NodeInterface::find_input(const std::string& name) const { return find_by_name(inputs_, name); }
const PortDecl* NodeInterface::find_output(const std::string& name) const { return find_by_name(outputs_, name); }
const ParamDecl* NodeInterface::find_param(const std::string& name) const { return find_by_name(params_, name); }

std::string NodeInterface::to_json() const {
  json j;
  j["fires_node"] = 1;
  j["kind"] = kind_;
  j["summary"] = summary_;
  j["inputs"] = json::array();
  for (const auto& p : inputs_)
    j["inputs"].push_back({{"name", p.name}, {"type", p.type}, {"help", p.help}, {"required", p.required}});
  j["outputs"] = json::array();
  for (const auto& p : outputs_) j["outputs"].push_back({{"name", p.name}, {"type", p.type}, {"help", p.help}});
  j["params"] = json::array();
  for (const auto& p : params_)
    j["params"].push_back(
        {{"name", p.name}, {"type", to_string(p.type)}, {"default", value_json(p.default_value)}, {"help", p.help}});
  return j.dump();
}

NodeInterface NodeInterface::from_json(const std::string& text) {
  try {
    const json j = json::parse(text);
    if (!j.contains("fires_node")) throw std::invalid_argument("not a FIRES node description");
    NodeInterface n(j.at("kind").get<std::string>(), j.value("summary", ""));
    for (const auto& p : j.at("inputs"))
      n.inputs_.push_back({p.at("name"), p.at("type"), p.value("help", ""), p.value("required", true)});
    for (const auto& p : j.at("outputs"))
      n.outputs_.push_back({p.at("name"), p.at("type"), p.value("help", ""), false});
    for (const auto& p : j.at("params")) {
      const ParamType t = param_type_from(p.at("type"));
      n.params_.push_back({p.at("name"), t, value_from_json(t, p.at("default")), p.value("help", "")});
    }
    return n;
  } catch (const json::exception& e) {
    throw std::invalid_argument(std::string("malformed node description: ") + e.what());
  }
}

std::string NodeInterface::help_text(const std::string& program) const {
  std::ostringstream os;
  os << program << " — " << summary_ << "\n\n"
     << "A FIRES node (" << kind_ << "). Normally started by `fires launch GRAPH.yaml`.\n\n"
     << "Usage: " << program << " --graph FILE --id NODE_ID [--namespace NS] [--set PARAM=VALUE]...\n"
     << "       " << program << " --describe    print this interface as JSON\n"
     << "       " << program << " --help\n\n";
  os << "Inputs:\n";
  if (inputs_.empty()) os << "  (none: a source; it starts emitting when the graph is ready)\n";
  for (const auto& p : inputs_)
    os << "  " << p.name << " : " << p.type << (p.required ? "" : " (optional)") << "\n      " << p.help << "\n";
  os << "Outputs:\n";
  for (const auto& p : outputs_) os << "  " << p.name << " : " << p.type << "\n      " << p.help << "\n";
  os << "  _stats : fires.msgs.Stats, _diag : fires.msgs.Diagnostic (every node)\n";
  os << "Parameters:\n";
  if (params_.empty()) os << "  (none)\n";
  for (const auto& p : params_)
    os << "  " << p.name << " (" << to_string(p.type) << ", default " << format_param(p.default_value) << ")\n      "
       << p.help << "\n";
  return os.str();
}

}  // namespace fires::runtime
