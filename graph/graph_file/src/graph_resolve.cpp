// Graph semantics: executables, interfaces, wiring and type checks, params, endpoints.
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <sstream>

#include "fires/graph_file/graph_file.hpp"
#include "fires/msgs/schema.hpp"

namespace fs = std::filesystem;

namespace fires::graph_file {

using runtime::NodeInterface;
using runtime::ParamDecl;
using runtime::Params;
using runtime::ParamType;
using runtime::ParamValue;
using runtime::PortDecl;
namespace {

std::string join(const std::vector<std::string>& v, const char* sep = ", ") {
  std::string out;
  for (std::size_t i = 0; i < v.size(); ++i) out += (i ? sep : "") + v[i];
  return out;
}

std::string short_type(const std::string& t) { return t.substr(t.rfind('.') + 1); }

bool is_executable_file(const fs::path& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(p.c_str(), X_OK) == 0;
}

std::string self_dir() {
  std::error_code ec;
  auto p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : p.parent_path().string();
}

void emit_scalar_or_node(YAML::Emitter& e, const YAML::Node& n) { e << n; }

/// Converts a YAML value to the declared parameter type; throws std::invalid_argument.
ParamValue convert_param(const YAML::Node& v, const ParamDecl& decl, const std::string& node_id) {
  const std::string what = "parameter '" + decl.name + "' of node '" + node_id + "'";
  auto bad = [&](const std::string& expected) {
    std::string got = v.IsScalar()     ? "'" + v.Scalar() + "'"
                      : v.IsSequence() ? "a list"
                      : v.IsMap()      ? "a mapping"
                                       : "nothing";
    return std::invalid_argument(what + " must be " + expected + ", got " + got);
  };
  switch (decl.type) {
    case ParamType::Int: {
      long long x = 0;
      if (!v.IsScalar() || !YAML::convert<long long>::decode(v, x)) throw bad("an integer");
      return static_cast<std::int64_t>(x);
    }
    case ParamType::Double: {
      double x = 0;
      if (!v.IsScalar() || !YAML::convert<double>::decode(v, x)) throw bad("a number");
      return x;
    }
    case ParamType::Bool: {
      bool x = false;
      if (!v.IsScalar() || !YAML::convert<bool>::decode(v, x)) throw bad("true or false");
      return x;
    }
    case ParamType::String:
      if (!v.IsScalar()) throw bad("a string");
      return v.Scalar();
    case ParamType::DoubleList: {
      std::vector<double> out;
      if (!v.IsSequence()) throw bad("a list of numbers");
      for (const auto& x : v) {
        double d = 0;
        if (!x.IsScalar() || !YAML::convert<double>::decode(x, d)) throw bad("a list of numbers");
        out.push_back(d);
      }
      return out;
    }
    case ParamType::StringList: {
      std::vector<std::string> out;
      if (!v.IsSequence()) throw bad("a list of strings");
      for (const auto& x : v) {
        if (!x.IsScalar()) throw bad("a list of strings");
        out.push_back(x.Scalar());
      }
      return out;
    }
  }
  throw bad("a value");
}

std::string host_address(const GraphSpec& g, const std::string& host) {
  if (host.empty()) return "127.0.0.1";
  auto it = g.hosts.find(host);
  return it == g.hosts.end() ? "127.0.0.1" : it->second.address;
}

std::string host_bind(const GraphSpec& g, const std::string& host) {
  if (host.empty()) return "127.0.0.1";
  auto it = g.hosts.find(host);
  if (it == g.hosts.end()) return "127.0.0.1";
  return it->second.bind.empty() ? it->second.address : it->second.bind;
}

/// Index of an output over the whole graph, for derived tcp ports.
int global_output_index(const GraphSpec& g, const std::string& node, const std::string& output) {
  int index = 0;
  for (const auto& n : g.nodes) {
    if (n.id == node) {
      for (std::size_t i = 0; i < n.outputs.size(); ++i)
        if (n.outputs[i].name == output) return index + static_cast<int>(i);
      if (output == runtime::kStatsOutput) return index + static_cast<int>(n.outputs.size());
      if (output == runtime::kDiagOutput) return index + static_cast<int>(n.outputs.size()) + 1;
      return -1;
    }
    index += static_cast<int>(n.outputs.size()) + 2;
  }
  return -1;
}

}  // namespace

// ---- serialisation and command-line edits ---------------------------------------------------

std::string to_yaml(const GraphSpec& g) {
  YAML::Emitter e;
  e << YAML::BeginMap;
  e << YAML::Key << "graph" << YAML::Value << g.name;
  if (!g.description.empty()) e << YAML::Key << "description" << YAML::Value << g.description;
  e << YAML::Key << "transport" << YAML::Value << (g.transport == Transport::Ipc ? "ipc" : "tcp");
  e << YAML::Key << "tcp_base_port" << YAML::Value << g.tcp_base_port;
  e << YAML::Key << "startup_timeout" << YAML::Value << g.startup_timeout_s;
  e << YAML::Key << "heartbeat_interval" << YAML::Value << g.heartbeat_interval_s;
  e << YAML::Key << "stop_timeout" << YAML::Value << g.stop_timeout_s;
  e << YAML::Key << "drain_timeout" << YAML::Value << g.drain_timeout_s;
  e << YAML::Key << "stats_interval" << YAML::Value << g.stats_interval_s;
  if (!g.hosts.empty()) {
    e << YAML::Key << "hosts" << YAML::Value << YAML::BeginMap;
    for (const auto& [name, h] : g.hosts) {
      e << YAML::Key << name << YAML::Value << YAML::BeginMap << YAML::Key << "address" << YAML::Value << h.address;
      if (!h.bind.empty()) e << YAML::Key << "bind" << YAML::Value << h.bind;
      e << YAML::EndMap;
    }
    e << YAML::EndMap;
  }
  e << YAML::Key << "nodes" << YAML::Value << YAML::BeginSeq;
  for (const auto& n : g.nodes) {
    e << YAML::BeginMap;
    e << YAML::Key << "id" << YAML::Value << n.id;
    e << YAML::Key << "executable" << YAML::Value << n.executable;
    if (!n.args.empty()) e << YAML::Key << "args" << YAML::Value << YAML::Flow << n.args;
    if (n.params && n.params.IsMap() && n.params.size() > 0) {
      e << YAML::Key << "params" << YAML::Value;
      emit_scalar_or_node(e, n.params);
    }
    if (!n.inputs.empty()) {
      e << YAML::Key << "inputs" << YAML::Value << YAML::BeginMap;
      for (const auto& i : n.inputs) {
        e << YAML::Key << i.name << YAML::Value << YAML::BeginMap;
        e << YAML::Key << "from" << YAML::Value << i.from;
        if (!i.type.empty()) e << YAML::Key << "type" << YAML::Value << i.type;
        e << YAML::Key << "policy" << YAML::Value << to_string(i.policy);
        if (i.depth) e << YAML::Key << "depth" << YAML::Value << i.depth;
        if (i.input_timeout_s > 0) e << YAML::Key << "input_timeout" << YAML::Value << i.input_timeout_s;
        e << YAML::EndMap;
      }
      e << YAML::EndMap;
    }
    if (!n.outputs.empty()) {
      e << YAML::Key << "outputs" << YAML::Value << YAML::BeginMap;
      for (const auto& o : n.outputs) {
        e << YAML::Key << o.name << YAML::Value << YAML::BeginMap;
        e << YAML::Key << "type" << YAML::Value << o.type;
        if (!o.endpoint.empty()) e << YAML::Key << "endpoint" << YAML::Value << o.endpoint;
        if (o.port) e << YAML::Key << "port" << YAML::Value << o.port;
        if (o.hwm) e << YAML::Key << "hwm" << YAML::Value << o.hwm;
        e << YAML::EndMap;
      }
      e << YAML::EndMap;
    }
    e << YAML::Key << "restart_policy" << YAML::Value << to_string(n.restart_policy);
    e << YAML::Key << "max_restarts" << YAML::Value << n.max_restarts;
    e << YAML::Key << "restart_window" << YAML::Value << n.restart_window_s;
    e << YAML::Key << "restart_delay" << YAML::Value << n.restart_delay_s;
    e << YAML::Key << "restart_delay_max" << YAML::Value << n.restart_delay_max_s;
    e << YAML::Key << "health_check_timeout" << YAML::Value << n.health_check_timeout_s;
    e << YAML::Key << "critical" << YAML::Value << n.critical;
    if (!n.host.empty()) e << YAML::Key << "host" << YAML::Value << n.host;
    if (!n.env.empty()) {
      e << YAML::Key << "env" << YAML::Value << YAML::BeginMap;
      for (const auto& [k, v] : n.env) e << YAML::Key << k << YAML::Value << v;
      e << YAML::EndMap;
    }
    e << YAML::EndMap;
  }
  e << YAML::EndSeq << YAML::EndMap;
  return std::string(e.c_str()) + "\n";
}

static std::vector<std::string> node_ids(const GraphSpec& g) {
  std::vector<std::string> ids;
  for (const auto& n : g.nodes) ids.push_back(n.id);
  return ids;
}

/// "no node 'x' in the graph", with the closest id (or the list of ids) as the hint.
static void unknown_node(const GraphSpec& g, const std::string& id, const std::string& prefix, Mark m, Diagnostics& d) {
  const auto near = closest(id, node_ids(g));
  d.error(m, prefix + "no node '" + id + "' in the graph",
          near.empty() ? "nodes: " + join(node_ids(g)) : "did you mean '" + near + "'?");
}

bool apply_set(GraphSpec& g, const std::string& a, Diagnostics& d) {
  const auto eq = a.find('=');
  const auto dot = a.find('.');
  if (eq == std::string::npos || dot == std::string::npos || dot > eq || dot == 0 || dot + 1 == eq) {
    d.error({}, "--set '" + a + "': expected NODE.PARAM=VALUE");
    return false;
  }
  const std::string id = a.substr(0, dot), param = a.substr(dot + 1, eq - dot - 1), value = a.substr(eq + 1);
  auto* n = g.find_node(id);
  if (!n) {
    unknown_node(g, id, "--set '" + a + "': ", {}, d);
    return false;
  }
  YAML::Node v;
  try {
    v = YAML::Load(value);
  } catch (const YAML::Exception& e) {
    d.error({}, "--set '" + a + "': the value is not valid YAML (" + e.msg + ")");
    return false;
  }
  if (!n->params || !n->params.IsMap()) n->params = YAML::Node(YAML::NodeType::Map);
  n->params[param] = v.IsNull() ? YAML::Node(std::string()) : v;
  return true;
}

bool apply_replace(GraphSpec& g, const std::string& a, Diagnostics& d) {
  const auto eq = a.find('=');
  auto malformed = [&](const char* expected) {
    d.error({}, "--replace '" + a + "': expected " + expected);
    return false;
  };
  if (eq == std::string::npos || eq == 0 || eq + 1 == a.size()) return malformed("NODE=EXECUTABLE");
  const std::string id = a.substr(0, eq);
  auto* n = g.find_node(id);
  if (!n) {
    unknown_node(g, id, "--replace '" + a + "': ", {}, d);
    return false;
  }
  std::istringstream words(a.substr(eq + 1));
  std::vector<std::string> parts;
  for (std::string w; words >> w;) parts.push_back(w);
  if (parts.empty()) return malformed("NODE=EXECUTABLE");
  if (parts[0].starts_with("replay:")) {
    // A recording stands in for the node: `fires replay FILE --node ID` publishes what the node
    // published, under its id. The recording is found relative to the working directory.
    const std::string file = parts[0].substr(7);
    if (file.empty()) return malformed("NODE=replay:FILE.db");
    n->executable = "fires";
    n->args = {"replay", fs::absolute(file).lexically_normal().string(), "--node", id};
    n->args.insert(n->args.end(), parts.begin() + 1, parts.end());
    n->params = YAML::Node();
    n->inputs.clear();
    return true;
  }
  n->executable = parts[0];
  n->args.assign(parts.begin() + 1, parts.end());
  return true;
}

// ---- executables and interfaces -------------------------------------------------------------

std::optional<std::string> resolve_executable(const std::string& exe, const std::string& graph_dir) {
  if (exe.empty()) return std::nullopt;
  if (exe.find('/') != std::string::npos) {
    std::vector<fs::path> candidates;
    if (fs::path(exe).is_absolute()) {
      candidates.push_back(exe);
    } else {
      if (!graph_dir.empty()) candidates.push_back(fs::path(graph_dir) / exe);
      candidates.push_back(fs::current_path() / exe);
    }
    for (const auto& c : candidates)
      if (is_executable_file(c)) return fs::absolute(c).lexically_normal().string();
    return std::nullopt;
  }
  std::vector<fs::path> dirs;
  if (const char* d = std::getenv("FIRES_BIN_DIR")) dirs.push_back(d);
  if (auto d = self_dir(); !d.empty()) dirs.push_back(d);
  if (const char* path = std::getenv("PATH")) {
    std::istringstream ss(path);
    for (std::string d; std::getline(ss, d, ':');)
      if (!d.empty()) dirs.push_back(d);
  }
  for (const auto& d : dirs)
    if (is_executable_file(d / exe)) return (d / exe).lexically_normal().string();
  return std::nullopt;
}

Params resolve_params(const NodeSpec& node, const runtime::NodeInterface& iface, Diagnostics& d) {
  std::map<std::string, ParamValue> values;
  for (const auto& p : iface.params()) values[p.name] = p.default_value;
  if (node.params && node.params.IsMap()) {
    for (auto p = node.params.begin(); p != node.params.end(); ++p) {
      const std::string name = p->first.Scalar();
      const Mark m = p->first.Mark().is_null() ? node.mark_of("params")
                                               : Mark{p->first.Mark().line + 1, p->first.Mark().column + 1};
      const auto* decl = iface.find_param(name);
      if (!decl) {
        std::vector<std::string> names;
        for (const auto& x : iface.params()) names.push_back(x.name);
        const auto near = closest(name, names);
        d.error(m, "node '" + node.id + "' has no parameter '" + name + "'",
                near.empty() ? (names.empty() ? std::string("it takes no parameters") : "parameters: " + join(names))
                             : "did you mean '" + near + "'?");
        continue;
      }
      try {
        values[name] = convert_param(p->second, *decl, node.id);
      } catch (const std::invalid_argument& e) {
        d.error(m, e.what());
      }
    }
  }
  return Params(std::move(values));
}

InterfaceMap validate_graph(GraphSpec& g, Diagnostics& d, const ValidateOptions& opts) {
  InterfaceMap ifaces;
  const std::string graph_dir = g.path.empty() ? std::string() : fs::path(g.path).parent_path().string();
  std::map<std::string, std::optional<runtime::NodeInterface>> by_exe;
  std::map<std::string, std::vector<Problem>> exe_problems;

  // 1. hosts, executables, interfaces
  std::vector<std::string> host_names;
  for (const auto& [name, h] : g.hosts) host_names.push_back(name);
  for (auto& n : g.nodes) {
    if (!n.host.empty() && !g.hosts.count(n.host)) {
      const auto near = closest(n.host, host_names);
      d.error(
          n.mark_of("host"), "node '" + n.id + "': host '" + n.host + "' is not declared under 'hosts:'",
          near.empty() ? "declare it: hosts: {" + n.host + ": {address: 127.0.0.1}}" : "did you mean '" + near + "'?");
    }
    if (n.executable.empty()) continue;
    const auto path = resolve_executable(n.executable, graph_dir);
    if (!path) {
      std::vector<std::string> known;
      std::error_code ec;
      for (const auto& dir : {self_dir()})
        for (const auto& e : fs::directory_iterator(dir, ec))
          if (e.is_regular_file()) known.push_back(e.path().filename().string());
      const auto near = closest(n.executable, known);
      d.error(n.mark_of("executable"), "node '" + n.id + "': executable '" + n.executable + "' not found",
              near.empty() ? "looked in " + self_dir() + " and PATH" : "did you mean '" + near + "'?");
      continue;
    }
    n.executable = *path;
    if (!opts.describe) continue;
    // The interface may depend on the node's args (fires replay FILE), so describe per both.
    const std::string key = *path + '\0' + join(n.args, "\x1f");
    if (!by_exe.count(key)) {
      Diagnostics why;
      by_exe[key] = opts.describe(*path, n.args, why);
      exe_problems[key] = why.problems;
    }
    if (by_exe[key])
      ifaces[n.id] = *by_exe[key];
    else
      for (const auto& p : exe_problems[key])
        d.error(n.mark_of("executable"), "node '" + n.id + "': " + p.message, p.hint);
  }

  // 2. outputs: types, agreement with the executable; add outputs only the executable declares
  for (auto& n : g.nodes) {
    const auto it = ifaces.find(n.id);
    const runtime::NodeInterface* iface = it == ifaces.end() ? nullptr : &it->second;
    for (auto& o : n.outputs) {
      if (!iface) {
        if (o.type.empty() && opts.describe)
          d.error(o.mark, "node '" + n.id + "' output '" + o.name + "': no message type given");
        continue;
      }
      const auto* decl = iface->find_output(o.name);
      if (!decl) {
        std::vector<std::string> names;
        for (const auto& p : iface->outputs()) names.push_back(p.name);
        const auto near = closest(o.name, names);
        d.error(o.mark, "node '" + n.id + "' has no output '" + o.name + "'",
                near.empty() ? "its outputs: " + (names.empty() ? std::string("none") : join(names))
                             : "did you mean '" + near + "'?");
        continue;
      }
      if (o.type.empty()) {
        o.type = decl->type;
      } else if (o.type != decl->type) {
        d.error(o.mark,
                "node '" + n.id + "' output '" + o.name + "' is declared here as " + short_type(o.type) +
                    " but the executable publishes " + short_type(decl->type),
                "write 'type: " + short_type(decl->type) + "' or leave the type out");
      }
    }
    if (iface)
      for (const auto& decl : iface->outputs())
        if (!n.find_output(decl.name)) {
          OutputSpec o;
          o.name = decl.name;
          o.type = decl.type;
          o.mark = n.mark;
          n.outputs.push_back(o);
        }
  }

  // 3. inputs: wiring, types, required inputs; 4. params
  for (auto& n : g.nodes) {
    const auto it = ifaces.find(n.id);
    const runtime::NodeInterface* iface = it == ifaces.end() ? nullptr : &it->second;
    for (auto& in : n.inputs) {
      const PortDecl* decl = iface ? iface->find_input(in.name) : nullptr;
      if (iface && !decl) {
        std::vector<std::string> names;
        for (const auto& p : iface->inputs()) names.push_back(p.name);
        const auto near = closest(in.name, names);
        d.error(in.mark, "node '" + n.id + "' has no input '" + in.name + "'",
                near.empty() ? "its inputs: " + (names.empty() ? std::string("none") : join(names))
                             : "did you mean '" + near + "'?");
      }
      if (in.from_node.empty()) continue;
      const NodeSpec* up = g.find_node(in.from_node);
      if (!up) {
        unknown_node(g, in.from_node,
                     "node '" + n.id + "' input '" + in.name + "' is wired to '" + in.from + "': ", in.mark, d);
        continue;
      }
      const OutputSpec* out = up->find_output(in.from_output);
      if (!out) {
        std::vector<std::string> names;
        for (const auto& o : up->outputs) names.push_back(o.name);
        const auto near = closest(in.from_output, names);
        d.error(in.mark,
                "node '" + n.id + "' input '" + in.name + "' is wired to '" + in.from + "', which does not exist",
                near.empty() ? "'" + up->id + "' has outputs: " + (names.empty() ? std::string("none") : join(names))
                             : "did you mean '" + up->id + "/" + near + "'?");
        continue;
      }
      std::string expected = in.type;
      if (decl) {
        if (!expected.empty() && expected != decl->type)
          d.error(in.mark, "node '" + n.id + "' input '" + in.name + "' is declared here as " + short_type(expected) +
                               " but the executable expects " + short_type(decl->type));
        expected = decl->type;
      }
      if (!expected.empty() && !out->type.empty() && expected != out->type)
        d.error(in.mark,
                "node '" + n.id + "' input '" + in.name + "' expects " + short_type(expected) + " but '" + in.from +
                    "' publishes " + short_type(out->type),
                "wire it to an output of type " + short_type(expected));
      if (in.type.empty()) in.type = out->type;
    }
    if (!iface) continue;
    for (const auto& decl : iface->inputs())
      if (decl.required && !n.find_input(decl.name))
        d.error(
            n.mark_of("id"),
            "node '" + n.id + "': required input '" + decl.name + "' (" + short_type(decl.type) + ") is not connected",
            "add 'inputs: {" + decl.name + ": NODE/OUTPUT}'");
    resolve_params(n, *iface, d);
  }

  // 5. endpoints: valid and unique
  std::map<std::string, std::string> bound;
  for (const auto& n : g.nodes) {
    std::vector<std::string> outs;
    for (const auto& o : n.outputs) outs.push_back(o.name);
    outs.push_back(runtime::kStatsOutput);
    outs.push_back(runtime::kDiagOutput);
    for (const auto& o : outs) {
      Endpoint ep;
      try {
        ep = output_endpoint(g, n.id, o);
      } catch (const std::exception& e) {
        d.error(n.mark, e.what());
        continue;
      }
      const std::string topic = n.id + "/" + o;
      if (ep.bind.starts_with("ipc://") && ep.bind.size() - 6 > 107)
        d.error(n.mark, "endpoint of '" + topic + "' is too long for a Unix socket (" + ep.bind + ")",
                "set FIRES_RUN_DIR to a shorter directory");
      auto [it, fresh] = bound.emplace(ep.bind, topic);
      if (!fresh) {
        const auto* spec = n.find_output(o);
        d.error(spec ? spec->mark : n.mark,
                "'" + topic + "' and '" + it->second + "' use the same endpoint " + ep.bind);
      }
    }
  }
  return ifaces;
}

// ---- one node's configuration ---------------------------------------------------------------

runtime::NodeConfig node_config(const GraphSpec& graph, const std::string& id, const runtime::NodeInterface& iface,
                                Diagnostics& d) {
  runtime::NodeConfig cfg;
  cfg.id = id;
  GraphSpec g = graph;
  if (g.ns.empty()) g.ns = g.name;
  NodeSpec* spec = g.find_node(id);
  if (!spec) {
    d.error({}, "the graph '" + g.path + "' has no node '" + id + "'");
    return cfg;
  }
  const std::size_t problems_before = d.problems.size();
  // Outputs the executable declares but the graph leaves out (or leaves untyped) still exist.
  for (auto& o : spec->outputs) {
    const auto* decl = iface.find_output(o.name);
    if (!decl) {
      d.error(o.mark, "node '" + id + "': this executable has no output '" + o.name + "'");
      continue;
    }
    if (o.type.empty()) o.type = decl->type;
    if (o.type != decl->type)
      d.error(o.mark, "node '" + id + "': output '" + o.name + "' is " + o.type + " in the graph but " + decl->type +
                          " in this executable");
  }
  for (const auto& decl : iface.outputs())
    if (!spec->find_output(decl.name)) {
      OutputSpec o;
      o.name = decl.name;
      o.type = decl.type;
      spec->outputs.push_back(o);
    }
  cfg.params = resolve_params(*spec, iface, d);
  auto add_output = [&](const std::string& name, const std::string& type, int hwm) {
    cfg.outputs.push_back({name, type, output_endpoint(g, id, name).bind, subscribers_of(g, id, name), hwm});
  };
  for (const auto& o : spec->outputs) add_output(o.name, o.type, o.hwm > 0 ? o.hwm : 1000);
  add_output(runtime::kStatsOutput, std::string(msgs::type_name<msgs::Stats>()), 100);
  add_output(runtime::kDiagOutput, std::string(msgs::type_name<msgs::Diagnostic>()), 1000);

  for (const auto& in : spec->inputs) {
    const auto* decl = iface.find_input(in.name);
    if (!decl) {
      d.error(in.mark, "node '" + id + "': this executable has no input '" + in.name + "'");
      continue;
    }
    const auto* up = g.find_node(in.from_node);
    if (!up) {
      d.error(in.mark, "node '" + id + "' input '" + in.name + "': no node '" + in.from_node + "'");
      continue;
    }
    const auto* up_out = up->find_output(in.from_output);
    const std::string type = in.type.empty() ? (up_out && !up_out->type.empty() ? up_out->type : decl->type) : in.type;
    if (type != decl->type) {
      d.error(in.mark, "node '" + id + "' input '" + in.name + "' receives " + type + " but this executable expects " +
                           decl->type);
      continue;
    }
    cfg.inputs.push_back({in.name, in.from, in.from_node, output_endpoint(g, in.from_node, in.from_output).connect,
                          type, in.policy, in.effective_depth(), in.input_timeout_s});
  }
  for (const auto& decl : iface.inputs())
    if (decl.required && !spec->find_input(decl.name))
      d.error(spec->mark, "node '" + id + "': required input '" + decl.name + "' is not wired in the graph");
  cfg.heartbeat_interval_s = g.heartbeat_interval_s;
  cfg.stats_interval_s = g.stats_interval_s;
  cfg.drain_timeout_s = g.drain_timeout_s;
  cfg.end_streams_on_exit = spec->restart_policy != RestartPolicy::Always;
  if (d.problems.size() > problems_before) {  // half a configuration is no configuration
    cfg.outputs.clear();
    cfg.inputs.clear();
  }
  return cfg;
}

// ---- endpoints --------------------------------------------------------------------------

std::vector<std::string> subscribers_of(const GraphSpec& g, const std::string& node, const std::string& output) {
  std::vector<std::string> subs;
  for (const auto& n : g.nodes)
    for (const auto& in : n.inputs)
      if (in.from_node == node && in.from_output == output) subs.push_back(n.id + "/" + in.name);
  return subs;
}

Endpoint output_endpoint(const GraphSpec& g, const std::string& node, const std::string& output) {
  const NodeSpec* n = g.find_node(node);
  if (!n) throw std::logic_error("no node '" + node + "' in graph '" + g.name + "'");
  const OutputSpec* o = n->find_output(output);
  if (!o && output != runtime::kStatsOutput && output != runtime::kDiagOutput)
    throw std::logic_error("node '" + node + "' has no output '" + output + "'");
  const std::string addr = host_address(g, n->host);
  if (o && !o->endpoint.empty()) {
    Endpoint ep{o->endpoint, o->endpoint};
    if (ep.connect.starts_with("tcp://*:") || ep.connect.starts_with("tcp://0.0.0.0:"))
      ep.connect = "tcp://" + addr + ep.connect.substr(ep.connect.rfind(':'));
    return ep;
  }
  bool tcp = g.transport == Transport::Tcp || (o && o->port != 0);
  if (!tcp && o) {
    for (const auto& other : g.nodes)
      for (const auto& in : other.inputs)
        if (in.from_node == node && in.from_output == output && other.host != n->host) tcp = true;
  }
  if (tcp) {
    const int port = (o && o->port) ? o->port : g.tcp_base_port + global_output_index(g, node, output);
    return runtime::tcp_endpoint(host_bind(g, n->host), addr, port);
  }
  return runtime::ipc_output_endpoint(g.ns.empty() ? g.name : g.ns, node, output);
}

std::string control_endpoint(const GraphSpec& g, const std::string& host) {
  return runtime::control_endpoint(g.ns.empty() ? g.name : g.ns, host);
}

}  // namespace fires::graph_file
