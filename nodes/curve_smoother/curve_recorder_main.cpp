// fires-curve-recorder: keeps every SmoothedCurve (and, when wired, every raw Stroke) of a run in
// a JSON-lines file — one object per curve — rewritten atomically (temp file + rename) after
// each message, so the file on disk is always complete. Restarted by the launcher (FIRES_RESTART > 0)
// it goes on with the lines already in the file.
#include <cstdio>
#include <cstdlib>
#include <fstream>

#include <nlohmann/json.hpp>

#include "fires/graph_file/run_node.hpp"
#include "fires/runtime/node.hpp"

namespace {
using namespace fires;
using namespace fires::runtime;
namespace m = fires::msgs;
using nlohmann::json;

json points_json(const flatbuffers::Vector<const m::Vec3*>* v) {
  json a = json::array();
  if (v)
    for (const auto* p : *v) a.push_back({p->x(), p->y(), p->z()});
  return a;
}

class Recorder {
 public:
  /// resume: go on with the lines already in the file (a restart by the launcher) instead of
  /// starting it over, so a restarted recorder loses no curve recorded before.
  Recorder(std::string path, bool resume) : path_(std::move(path)) {
    if (path_.empty()) throw std::invalid_argument("path must name the JSON-lines file to write");
    if (resume) {
      std::ifstream f(path_);
      for (std::string line; std::getline(f, line);)
        if (!line.empty() && json::accept(line)) lines_.push_back(line);  // written whole (rename), but be safe
    }
    write();  // a valid file from the start (and an early error for an unwritable path)
  }
  void curve(const Message<m::SmoothedCurve>& msg) {
    json j;
    j["type"] = "curve";
    j["stroke_id"] = msg->stroke_id();
    j["points"] = points_json(msg->points());
    j["spacing"] = msg->spacing();
    j["sharp"] = msg->sharp();
    j["length"] = msg->length();
    j["rms_residual"] = msg->rms_residual();
    j["control_points"] = points_json(msg->control_points());
    j["begin_ns"] = msg->begin_ns();
    j["end_ns"] = msg->end_ns();
    j["raw_samples"] = msg->raw_samples();
    j["sampled_points"] = msg->sampled_points();
    j["tool"] = static_cast<int>(msg->tool());
    j["source_ns"] = msg.info.source_ns;
    lines_.push_back(j.dump());
    write();
  }
  void stroke(const Message<m::Stroke>& msg) {
    json j;
    j["type"] = "stroke";
    j["stroke_id"] = msg->stroke_id();
    j["points"] = points_json(msg->points());
    json t = json::array();
    if (msg->times_ns())
      for (auto v : *msg->times_ns()) t.push_back(v);
    j["times_ns"] = t;
    json c = json::array();
    if (msg->confidence())
      for (auto v : *msg->confidence()) c.push_back(v);
    j["confidence"] = c;
    lines_.push_back(j.dump());
    write();
  }

 private:
  void write() const {
    const std::string tmp = path_ + ".tmp";
    {
      std::ofstream f(tmp, std::ios::trunc);
      if (!f) throw std::runtime_error("cannot write " + tmp);
      for (const auto& l : lines_) f << l << '\n';
      f.flush();
      if (!f) throw std::runtime_error("writing " + tmp + " failed");
    }
    if (std::rename(tmp.c_str(), path_.c_str()) != 0) throw std::runtime_error("cannot rename " + tmp + " to " + path_);
  }
  std::string path_;
  std::vector<std::string> lines_;
};
}  // namespace

int main(int argc, char** argv) {
  NodeInterface iface("curve_recorder", "records smoothed curves (and raw strokes) to a JSON-lines file");
  iface.input<m::SmoothedCurve>("curves", "final curves (curve_smoother)")
      .input<m::Stroke>("strokes", "raw strokes (optional)", false)
      .param("path", "curves.jsonl", "output file; rewritten atomically after every message");
  return graph_file::run_node(argc, argv, iface, [](Node& node) {
    std::shared_ptr<Recorder> r;
    try {
      // FIRES_RESTART: set by the launcher, how often it restarted this node.
      const char* restart = std::getenv("FIRES_RESTART");
      r = std::make_shared<Recorder>(node.param<std::string>("path"), restart && std::atoi(restart) > 0);
    } catch (const std::runtime_error& e) {
      throw std::invalid_argument(e.what());
    }
    node.on_message<m::SmoothedCurve>("curves", [r](const auto& msg) { r->curve(msg); });
    if (node.input_connected("strokes"))
      node.on_message<m::Stroke>("strokes", [r](const auto& msg) { r->stroke(msg); });
  });
}
