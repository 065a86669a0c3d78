// Graph file loader: structure and value checks with file:line marks (see graph_file.hpp).
#include "fires/graph_file/graph_file.hpp"

#include <algorithm>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "fires/msgs/schema.hpp"

namespace fires::graph_file {
namespace {

Mark mark_of(const YAML::Node& n) {
  const auto m = n.Mark();
  if (m.is_null()) return {};
  return {m.line + 1, m.column + 1};
}

std::string join(const std::vector<std::string>& v, const char* sep = ", ") {
  std::string out;
  for (std::size_t i = 0; i < v.size(); ++i) out += (i ? sep : "") + v[i];
  return out;
}

bool valid_name(const std::string& s) {
  static const std::regex re("[A-Za-z][A-Za-z0-9_-]*");
  return std::regex_match(s, re);
}

class Reader {
 public:
  explicit Reader(Diagnostics& d) : d_(d) {}

  /// Reports keys of `map` not in `allowed` and duplicated keys.
  void check_keys(const YAML::Node& map, const std::vector<std::string>& allowed, const std::string& where) {
    std::set<std::string> seen;
    for (auto it = map.begin(); it != map.end(); ++it) {
      const std::string key = it->first.Scalar();
      if (!seen.insert(key).second) {
        d_.error(mark_of(it->first), "duplicate field '" + key + "' in " + where);
        continue;
      }
      if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
      const std::string near = closest(key, allowed);
      d_.error(mark_of(it->first), "unknown field '" + key + "' in " + where,
               near.empty() ? "allowed fields: " + join(allowed) : "did you mean '" + near + "'?");
    }
  }

  bool is_map(const YAML::Node& n, const std::string& what) {
    if (n.IsMap()) return true;
    d_.error(mark_of(n), what + " must be a mapping");
    return false;
  }

  std::optional<std::string> scalar(const YAML::Node& n, const std::string& what) {
    if (n.IsScalar()) return n.Scalar();
    d_.error(mark_of(n), what + " must be a single value, not a " +
                             (n.IsMap()        ? "mapping"
                              : n.IsSequence() ? "list"
                                               : "null"));
    return std::nullopt;
  }

  std::optional<double> number(const YAML::Node& n, const std::string& what, double lo = -1e300) {
    auto s = scalar(n, what);
    if (!s) return std::nullopt;
    double v = 0;
    if (!YAML::convert<double>::decode(n, v) || v < lo) {
      d_.error(mark_of(n), what + " must be a number" + (lo > -1e300 ? " ≥ " + fmt(lo) : "") + ", got '" + *s + "'");
      return std::nullopt;
    }
    return v;
  }

  /// Seconds: a number, or a string with unit suffix ms/s/min.
  std::optional<double> duration(const YAML::Node& n, const std::string& what) {
    auto s = scalar(n, what);
    if (!s) return std::nullopt;
    static const std::regex re(R"(\s*([0-9]*\.?[0-9]+(?:[eE][-+]?[0-9]+)?)\s*(ms|s|min)?\s*)");
    std::smatch m;
    if (!std::regex_match(*s, m, re)) {
      d_.error(mark_of(n), what + " must be a duration in seconds (e.g. 1.5, 500ms, 2s), got '" + *s + "'");
      return std::nullopt;
    }
    double v = std::stod(m[1]);
    if (m[2] == "ms") v *= 1e-3;
    if (m[2] == "min") v *= 60;
    return v;
  }

  std::optional<int> integer(const YAML::Node& n, const std::string& what, int lo, int hi) {
    auto s = scalar(n, what);
    if (!s) return std::nullopt;
    long long v = 0;
    if (!YAML::convert<long long>::decode(n, v) || v < lo || v > hi) {
      d_.error(mark_of(n), what + " must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                               "], got '" + *s + "'");
      return std::nullopt;
    }
    return static_cast<int>(v);
  }

  std::optional<bool> boolean(const YAML::Node& n, const std::string& what) {
    auto s = scalar(n, what);
    if (!s) return std::nullopt;
    bool v = false;
    if (!YAML::convert<bool>::decode(n, v)) {
      d_.error(mark_of(n), what + " must be true or false, got '" + *s + "'");
      return std::nullopt;
    }
    return v;
  }

  template <class E>
  std::optional<E> choice(const YAML::Node& n, const std::string& what,
                          const std::vector<std::pair<std::string, E>>& options) {
    auto s = scalar(n, what);
    if (!s) return std::nullopt;
    std::vector<std::string> names;
    for (const auto& [name, value] : options) {
      if (*s == name) return value;
      names.push_back(name);
    }
    const std::string near = closest(*s, names);
    d_.error(mark_of(n), what + " must be one of " + join(names, "|") + ", got '" + *s + "'",
             near.empty() ? "" : "did you mean '" + near + "'?");
    return std::nullopt;
  }

  /// Fully qualified message type for a short or qualified name, with a hint when unknown.
  std::string message_type(const YAML::Node& n, const std::string& what) {
    auto s = scalar(n, what);
    if (!s) return {};
    if (auto q = msgs::qualify_type_name(*s)) return *q;
    std::vector<std::string> shorts;
    for (const auto& t : msgs::message_type_names()) shorts.push_back(t.substr(t.rfind('.') + 1));
    const std::string near = closest(s->substr(s->rfind('.') == std::string::npos ? 0 : s->rfind('.') + 1), shorts);
    d_.error(mark_of(n), what + ": unknown message type '" + *s + "'",
             near.empty() ? "types are defined in msgs/schemas/*.fbs" : "did you mean '" + near + "'?");
    return {};
  }

  static std::string fmt(double v) {
    std::ostringstream os;
    os << v;
    return os.str();
  }

 private:
  Diagnostics& d_;
};

const std::vector<std::string> kGraphKeys = {"graph",
                                             "description",
                                             "transport",
                                             "tcp_base_port",
                                             "startup_timeout",
                                             "heartbeat_interval",
                                             "stop_timeout",
                                             "drain_timeout",
                                             "stats_interval",
                                             "hosts",
                                             "nodes"};
const std::vector<std::string> kNodeKeys = {"id",
                                            "executable",
                                            "args",
                                            "params",
                                            "inputs",
                                            "outputs",
                                            "restart_policy",
                                            "max_restarts",
                                            "restart_window",
                                            "restart_delay",
                                            "restart_delay_max",
                                            "health_check_timeout",
                                            "critical",
                                            "host",
                                            "env",
                                            "description"};
const std::vector<std::string> kInputKeys = {"from", "type", "policy", "depth", "input_timeout"};
const std::vector<std::string> kOutputKeys = {"type", "endpoint", "port", "hwm"};
const std::vector<std::string> kHostKeys = {"address", "bind"};

void parse_input(Reader& r, Diagnostics& d, const std::string& node_id, const YAML::Node& key, const YAML::Node& val,
                 NodeSpec& node) {
  InputSpec in;
  in.name = key.Scalar();
  in.mark = mark_of(key);
  const std::string what = "node '" + node_id + "' input '" + in.name + "'";
  if (!valid_name(in.name))
    d.error(in.mark, what + ": invalid input name", "names start with a letter and use letters, digits, '_' or '-'");
  YAML::Node from;
  if (val.IsScalar()) {
    from = val;
  } else if (val.IsMap()) {
    r.check_keys(val, kInputKeys, what);
    from = val["from"];
    if (!from) d.error(mark_of(val), what + ": missing 'from: NODE/OUTPUT'");
    if (val["type"]) in.type = r.message_type(val["type"], what + " type");
    if (val["policy"])
      if (auto p = r.choice<QueuePolicy>(val["policy"], what + " policy",
                                         {{"queue", QueuePolicy::Queue}, {"keep_last", QueuePolicy::KeepLast}}))
        in.policy = *p;
    if (val["depth"])
      if (auto v = r.integer(val["depth"], what + " depth", 1, 1'000'000)) in.depth = *v;
    if (val["input_timeout"])
      if (auto v = r.duration(val["input_timeout"], what + " input_timeout")) in.input_timeout_s = *v;
  } else {
    d.error(mark_of(val), what + " must be 'NODE/OUTPUT' or a mapping with 'from:'");
  }
  if (from) {
    if (auto s = r.scalar(from, what + " 'from'")) {
      in.from = *s;
      const auto slash = s->find('/');
      if (slash == std::string::npos || slash == 0 || slash + 1 == s->size() ||
          s->find('/', slash + 1) != std::string::npos) {
        d.error(mark_of(from), what + ": '" + *s + "' is not of the form NODE/OUTPUT");
      } else {
        in.from_node = s->substr(0, slash);
        in.from_output = s->substr(slash + 1);
      }
    }
  }
  if (node.find_input(in.name)) d.error(in.mark, what + " is declared twice");
  node.inputs.push_back(std::move(in));
}

void parse_output(Reader& r, Diagnostics& d, const std::string& node_id, const YAML::Node& key, const YAML::Node& val,
                  NodeSpec& node) {
  OutputSpec out;
  out.name = key.Scalar();
  out.mark = mark_of(key);
  const std::string what = "node '" + node_id + "' output '" + out.name + "'";
  if (!valid_name(out.name))
    d.error(out.mark, what + ": invalid output name", "names start with a letter and use letters, digits, '_' or '-'");
  if (val.IsScalar()) {
    out.type = r.message_type(val, what + " type");
  } else if (val.IsMap()) {
    r.check_keys(val, kOutputKeys, what);
    if (val["type"]) out.type = r.message_type(val["type"], what + " type");
    if (val["endpoint"])
      if (auto s = r.scalar(val["endpoint"], what + " endpoint")) {
        out.endpoint = *s;
        static const std::regex re(R"((ipc://.+)|(tcp://[^:/]+:[0-9]{1,5}))");
        if (!std::regex_match(*s, re))
          d.error(mark_of(val["endpoint"]), what + ": endpoint '" + *s + "' is neither ipc://PATH nor tcp://HOST:PORT");
      }
    if (val["port"])
      if (auto v = r.integer(val["port"], what + " port", 1, 65535)) out.port = *v;
    if (val["hwm"])
      if (auto v = r.integer(val["hwm"], what + " hwm", 1, 10'000'000)) out.hwm = *v;
  } else if (!val.IsNull()) {
    d.error(mark_of(val), what + " must be a message type or a mapping with 'type:'");
  }
  if (node.find_output(out.name)) d.error(out.mark, what + " is declared twice");
  node.outputs.push_back(std::move(out));
}

void parse_node(Reader& r, Diagnostics& d, const YAML::Node& n, GraphSpec& g) {
  NodeSpec node;
  node.mark = mark_of(n);
  if (!r.is_map(n, "a node entry")) return;
  const YAML::Node id = n["id"];
  if (!id) {
    d.error(node.mark, "node entry without 'id'");
    return;
  }
  if (auto s = r.scalar(id, "node id")) node.id = *s;
  const std::string what = "node '" + node.id + "'";
  r.check_keys(n, kNodeKeys, what);
  for (auto it = n.begin(); it != n.end(); ++it) node.key_marks[it->first.Scalar()] = mark_of(it->first);
  if (!node.id.empty() && !valid_name(node.id))
    d.error(mark_of(id), "invalid node id '" + node.id + "'",
            "ids start with a letter and use letters, digits, '_' or '-'");
  if (g.find_node(node.id)) {
    d.error(mark_of(id), "duplicate node id '" + node.id + "'",
            "first defined at line " + std::to_string(g.find_node(node.id)->mark.line));
  }
  if (n["executable"]) {
    if (auto s = r.scalar(n["executable"], what + " executable")) node.executable = *s;
  } else {
    d.error(node.mark, what + ": missing 'executable'");
  }
  if (const auto a = n["args"]) {
    if (a.IsSequence()) {
      for (const auto& x : a)
        if (auto s = r.scalar(x, what + " args entry")) node.args.push_back(*s);
    } else {
      d.error(mark_of(a), what + ": args must be a list");
    }
  }
  if (const auto p = n["params"]) {
    if (p.IsMap() || p.IsNull())
      node.params = p;
    else
      d.error(mark_of(p), what + ": params must be a mapping of name: value");
  }
  if (const auto in = n["inputs"]) {
    if (in.IsMap())
      for (auto it = in.begin(); it != in.end(); ++it) parse_input(r, d, node.id, it->first, it->second, node);
    else if (!in.IsNull())
      d.error(mark_of(in), what + ": inputs must be a mapping of input: NODE/OUTPUT");
  }
  if (const auto out = n["outputs"]) {
    if (out.IsMap())
      for (auto it = out.begin(); it != out.end(); ++it) parse_output(r, d, node.id, it->first, it->second, node);
    else if (!out.IsNull())
      d.error(mark_of(out), what + ": outputs must be a mapping of output: MessageType");
  }
  if (n["restart_policy"])
    if (auto p = r.choice<RestartPolicy>(n["restart_policy"], what + " restart_policy",
                                         {{"never", RestartPolicy::Never},
                                          {"on-failure", RestartPolicy::OnFailure},
                                          {"always", RestartPolicy::Always}}))
      node.restart_policy = *p;
  if (n["max_restarts"])
    if (auto v = r.integer(n["max_restarts"], what + " max_restarts", 0, 1'000'000)) node.max_restarts = *v;
  if (n["restart_window"])
    if (auto v = r.duration(n["restart_window"], what + " restart_window")) node.restart_window_s = *v;
  if (n["restart_delay"])
    if (auto v = r.duration(n["restart_delay"], what + " restart_delay")) node.restart_delay_s = *v;
  if (n["restart_delay_max"])
    if (auto v = r.duration(n["restart_delay_max"], what + " restart_delay_max")) node.restart_delay_max_s = *v;
  if (n["health_check_timeout"])
    if (auto v = r.duration(n["health_check_timeout"], what + " health_check_timeout"))
      node.health_check_timeout_s = *v;
  if (n["critical"])
    if (auto v = r.boolean(n["critical"], what + " critical")) node.critical = *v;
  if (n["host"])
    if (auto s = r.scalar(n["host"], what + " host")) node.host = *s;
  if (const auto e = n["env"]) {
    if (e.IsMap()) {
      for (auto it = e.begin(); it != e.end(); ++it)
        if (auto s = r.scalar(it->second, what + " env " + it->first.Scalar())) node.env[it->first.Scalar()] = *s;
    } else {
      d.error(mark_of(e), what + ": env must be a mapping of NAME: value");
    }
  }
  if (node.restart_delay_max_s < node.restart_delay_s)
    d.error(node.mark_of("restart_delay_max"), what + ": restart_delay_max is smaller than restart_delay");
  g.nodes.push_back(std::move(node));
}

}  // namespace

// ---- small helpers ------------------------------------------------------------------------

const char* to_string(QueuePolicy p) { return p == QueuePolicy::Queue ? "queue" : "keep_last"; }
const char* to_string(RestartPolicy p) {
  return p == RestartPolicy::Never ? "never" : p == RestartPolicy::OnFailure ? "on-failure" : "always";
}

std::string Diagnostics::format() const {
  auto sorted = problems;
  std::stable_sort(sorted.begin(), sorted.end(), [](const Problem& a, const Problem& b) {
    return std::tie(a.mark.line, a.mark.column) < std::tie(b.mark.line, b.mark.column);
  });
  std::ostringstream os;
  for (const auto& p : sorted) {
    os << file;
    if (p.mark.line > 0) os << ':' << p.mark.line << ':' << p.mark.column;
    os << ": error: " << p.message;
    if (!p.hint.empty()) os << " (hint: " << p.hint << ")";
    os << '\n';
  }
  return os.str();
}

std::string Diagnostics::summary() const {
  std::string out;
  for (const auto& p : problems) {
    if (!out.empty()) out += "; ";
    out += p.message;
    if (!p.hint.empty()) out += " (" + p.hint + ")";
  }
  return out;
}

const InputSpec* NodeSpec::find_input(const std::string& n) const {
  for (const auto& i : inputs)
    if (i.name == n) return &i;
  return nullptr;
}
const OutputSpec* NodeSpec::find_output(const std::string& n) const {
  for (const auto& o : outputs)
    if (o.name == n) return &o;
  return nullptr;
}
Mark NodeSpec::mark_of(const std::string& key) const {
  auto it = key_marks.find(key);
  return it == key_marks.end() ? mark : it->second;
}
const NodeSpec* GraphSpec::find_node(const std::string& id) const {
  for (const auto& n : nodes)
    if (n.id == id) return &n;
  return nullptr;
}
NodeSpec* GraphSpec::find_node(const std::string& id) {
  for (auto& n : nodes)
    if (n.id == id) return &n;
  return nullptr;
}

std::string closest(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_d = std::string::npos;
  for (const auto& c : candidates) {
    // Levenshtein distance, two rows.
    std::vector<std::size_t> prev(c.size() + 1), cur(c.size() + 1);
    for (std::size_t j = 0; j <= c.size(); ++j) prev[j] = j;
    for (std::size_t i = 1; i <= word.size(); ++i) {
      cur[0] = i;
      for (std::size_t j = 1; j <= c.size(); ++j)
        cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (word[i - 1] == c[j - 1] ? 0 : 1)});
      std::swap(prev, cur);
    }
    if (prev[c.size()] < best_d) {
      best_d = prev[c.size()];
      best = c;
    }
  }
  // Close enough: at most a third of the word's letters differ (and at least one allowed).
  if (best_d == std::string::npos || best_d > std::max<std::size_t>(1, word.size() / 3)) return {};
  return best;
}

// ---- loading ------------------------------------------------------------------------------

GraphSpec parse_graph(const std::string& text, const std::string& path, Diagnostics& d) {
  d.file = path;
  GraphSpec g;
  g.path = path;
  {
    auto stem = path.substr(path.find_last_of('/') + 1);
    if (auto dot = stem.rfind('.'); dot != std::string::npos) stem = stem.substr(0, dot);
    g.name = stem;
  }
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    d.error({e.mark.line + 1, e.mark.column + 1}, "YAML syntax error: " + e.msg);
    return g;
  }
  if (root.IsNull()) {
    d.error({}, "the graph file is empty", "a graph needs at least 'nodes:'");
    return g;
  }
  Reader r(d);
  if (!r.is_map(root, "the graph file's top level")) return g;
  r.check_keys(root, kGraphKeys, "the graph");
  if (root["graph"])
    if (auto s = r.scalar(root["graph"], "graph name")) {
      g.name = *s;
      if (!valid_name(g.name)) d.error(mark_of(root["graph"]), "invalid graph name '" + g.name + "'");
    }
  if (root["description"])
    if (auto s = r.scalar(root["description"], "description")) g.description = *s;
  if (root["transport"])
    if (auto t =
            r.choice<Transport>(root["transport"], "transport", {{"ipc", Transport::Ipc}, {"tcp", Transport::Tcp}}))
      g.transport = *t;
  if (root["tcp_base_port"])
    if (auto v = r.integer(root["tcp_base_port"], "tcp_base_port", 1024, 65000)) g.tcp_base_port = *v;
  if (root["startup_timeout"])
    if (auto v = r.duration(root["startup_timeout"], "startup_timeout")) g.startup_timeout_s = *v;
  if (root["heartbeat_interval"])
    if (auto v = r.duration(root["heartbeat_interval"], "heartbeat_interval"))
      g.heartbeat_interval_s = std::max(0.01, *v);
  if (root["stop_timeout"])
    if (auto v = r.duration(root["stop_timeout"], "stop_timeout")) g.stop_timeout_s = *v;
  if (root["drain_timeout"])
    if (auto v = r.duration(root["drain_timeout"], "drain_timeout")) g.drain_timeout_s = *v;
  if (root["stats_interval"])
    if (auto v = r.duration(root["stats_interval"], "stats_interval")) g.stats_interval_s = std::max(0.05, *v);
  if (const auto hosts = root["hosts"]) {
    if (r.is_map(hosts, "hosts")) {
      for (auto it = hosts.begin(); it != hosts.end(); ++it) {
        HostSpec h;
        h.name = it->first.Scalar();
        h.mark = mark_of(it->first);
        if (!valid_name(h.name)) d.error(h.mark, "invalid host name '" + h.name + "'");
        const YAML::Node v = it->second;  // a copy: the iterator hands out a temporary
        if (v.IsMap()) {
          r.check_keys(v, kHostKeys, "host '" + h.name + "'");
          if (v["address"])
            if (auto s = r.scalar(v["address"], "host '" + h.name + "' address")) h.address = *s;
          if (v["bind"])
            if (auto s = r.scalar(v["bind"], "host '" + h.name + "' bind")) h.bind = *s;
        } else if (v.IsScalar()) {
          h.address = v.Scalar();
        } else if (!v.IsNull()) {
          d.error(mark_of(v), "host '" + h.name + "' must be an address or a mapping with 'address:'");
        }
        g.hosts[h.name] = h;
      }
    }
  }
  const auto nodes = root["nodes"];
  if (!nodes) {
    d.error(mark_of(root), "the graph has no 'nodes:' list");
  } else if (!nodes.IsSequence()) {
    d.error(mark_of(nodes), "'nodes' must be a list of node entries (each starting with '- id:')");
  } else {
    for (const auto& n : nodes) parse_node(r, d, n, g);
    if (g.nodes.empty()) d.error(mark_of(nodes), "the graph has no nodes");
  }
  g.ns = g.name;
  return g;
}

GraphSpec load_graph(const std::string& path, Diagnostics& d) {
  d.file = path;
  std::ifstream f(path, std::ios::binary);
  if (!f) {
    d.error({}, "cannot open the graph file (" + std::string(std::strerror(errno)) + ")");
    GraphSpec g;
    g.path = path;
    return g;
  }
  std::stringstream ss;
  ss << f.rdbuf();
  return parse_graph(ss.str(), path, d);
}

}  // namespace fires::graph_file
