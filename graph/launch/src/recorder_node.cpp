#include "fires/launch/recorder_node.hpp"

#include <filesystem>

#include <fmt/format.h>

#include "fires/launch/discovery.hpp"

namespace fs = std::filesystem;

namespace fires::launch {

using namespace graph_file;  // works on the graph model throughout
using runtime::kDiagOutput;
using runtime::kStatsOutput;

std::string add_recorder_node(GraphSpec& g, const RecorderNodeOptions& o) {
  if (o.output.empty()) return "--record needs a file name";
  std::error_code exists_ec;
  if (!o.overwrite && fs::exists(o.output, exists_ec))
    return "--record: " + o.output + " already exists (pass --record-overwrite to replace it)";
  std::string id = "fires_record";
  for (int i = 2; g.find_node(id); ++i) id = "fires_record" + std::to_string(i);

  std::vector<std::string> topics = o.topics;
  const auto all = topics_of(g);
  if (topics.empty()) {
    for (const auto& n : g.nodes) {
      if (n.host != o.host) continue;
      for (const auto& out : n.outputs) topics.push_back(n.id + "/" + out.name);
      topics.push_back(n.id + "/" + kStatsOutput);
      topics.push_back(n.id + "/" + kDiagOutput);
    }
  }
  NodeSpec r;
  r.id = id;
  std::error_code ec;
  const auto self = fs::read_symlink("/proc/self/exe", ec);
  r.executable = ec ? "fires" : self.string();
  const std::string path = fs::absolute(o.output).lexically_normal().string();
  // Supervised like any node: a restarted recorder goes on in the same file (--append: a new
  // segment, counts continue, what it missed counted as lost). So --record-overwrite replaces
  // the old file below, once, and never on a restart.
  r.args = {"record", "-o", path, "--append"};
  r.critical = true;  // a recording graph without its recorder is pointless: giving up stops it
  r.host = o.host;
  for (const auto& t : topics) {
    const auto slash = t.find('/');
    const NodeSpec* n = slash == std::string::npos ? nullptr : g.find_node(t.substr(0, slash));
    const std::string out = slash == std::string::npos ? "" : t.substr(slash + 1);
    const OutputSpec* os = n ? n->find_output(out) : nullptr;
    if (!n || (!os && out != kStatsOutput && out != kDiagOutput)) {
      const auto near = closest(t, all);
      return "--record-topic '" + t + "': graph '" + g.name + "' has no such topic" +
             (near.empty() ? "" : " (did you mean '" + near + "'?)");
    }
    if (n->host != o.host)
      return "--record-topic '" + t + "': node '" + n->id + "' runs on host '" + n->host +
             "'; record it with the launcher of that host";
    InputSpec in;
    in.name = fmt::format("t{}", r.inputs.size());
    in.from = t;
    in.from_node = n->id;
    in.from_output = out;
    in.type = os ? os->type : out == kStatsOutput ? "fires.msgs.Stats" : "fires.msgs.Diagnostic";
    r.inputs.push_back(std::move(in));
  }
  if (r.inputs.empty()) return "--record: no topic to record";
  if (o.overwrite)
    for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(path + suffix, exists_ec);
  g.nodes.push_back(std::move(r));
  return {};
}

}  // namespace fires::launch
