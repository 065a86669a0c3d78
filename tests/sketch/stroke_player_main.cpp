// fires-test-stroke-player: a scripted person drawing for the iss_editor integration test. Publishes
// SmoothedCurve messages one at a time (a square boundary, then two crossing curves), each after the
// network of the previous one arrived, then an Undo Command; records the counts and the latency
// (network received − stroke end) of every step and writes them as JSON to `report`.
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "fires/graph_file/run_node.hpp"
#include "fires/runtime/clock.hpp"
#include "fires/runtime/node.hpp"

namespace {
using namespace fires;
using namespace fires::runtime;
namespace m = fires::msgs;

std::vector<m::Vec3> path(const std::vector<std::array<double, 2>>& corners, double z) {
  std::vector<m::Vec3> out{{corners[0][0], corners[0][1], z}};
  for (std::size_t i = 1; i < corners.size(); ++i)
    for (int k = 1; k <= 100; ++k) {
      const double t = k / 100.0;
      out.emplace_back(corners[i - 1][0] + t * (corners[i][0] - corners[i - 1][0]),
                       corners[i - 1][1] + t * (corners[i][1] - corners[i - 1][1]), z);
    }
  return out;
}

struct Player {
  Output<m::SmoothedCurve> curves;
  Output<m::Command> commands;
  std::vector<std::vector<m::Vec3>> strokes{path({{0, 0}, {0.2, 0}, {0.2, 0.2}, {0, 0.2}, {0, 0}}, 0.8),
                                            path({{0, 0.1}, {0.2, 0.1}}, 0.8), path({{0.1, 0}, {0.1, 0.2}}, 0.8)};
  std::size_t step = 0;  // strokes then the undo command
  std::int64_t sent_ns = 0;
  nlohmann::json steps = nlohmann::json::array(), diagnostics = nlohmann::json::array();

  void send_next() {
    sent_ns = now_ns();
    if (step < strokes.size()) {
      m::SmoothedCurveT c;
      c.stroke_id = step + 1;
      c.points = strokes[step];
      c.spacing = 0.002;
      c.tool = m::Tool::Draw;
      c.begin_ns = sent_ns - 1'000'000'000;
      c.end_ns = sent_ns;
      curves.publish(c, sent_ns);
    } else {
      m::CommandT u;
      u.kind = m::CommandKind::Undo;
      u.name = "undo";
      u.time_ns = sent_ns;
      commands.publish(u, sent_ns);
    }
  }
};
}  // namespace

int main(int argc, char** argv) {
  NodeInterface iface("test_stroke_player", "scripted strokes and an undo for the iss_editor test");
  iface.input<m::PolylineMesh>("network", "the editor's network")
      .input<m::Diagnostic>("diagnostics", "the editor's diagnostics", false)
      .output<m::SmoothedCurve>("curves", "scripted smoothed curves")
      .output<m::Command>("commands", "an Undo after the strokes")
      .param("report", std::string("stroke-player.json"), "JSON report path")
      .param("timeout_s", 10.0, "give up waiting for a network after this, s");
  return graph_file::run_node(argc, argv, iface, [](Node& node) {
    auto p = std::make_shared<Player>();
    p->curves = node.output<m::SmoothedCurve>("curves");
    p->commands = node.output<m::Command>("commands");
    const std::string report = node.param<std::string>("report");
    auto finish = [&node, p, report](int code) {
      std::ofstream(report) << nlohmann::json{{"steps", p->steps}, {"diagnostics", p->diagnostics}}.dump() << "\n";
      node.stop(code);
    };
    node.on_start([p]() { p->send_next(); });
    node.after(node.param<double>("timeout_s"), [finish]() { finish(1); });
    node.on_message<m::Diagnostic>("diagnostics", [p](const Message<m::Diagnostic>& d) {
      p->diagnostics.push_back(d->text() ? d->text()->str() : "");
    });
    node.on_message<m::PolylineMesh>("network", [&node, p, finish](const Message<m::PolylineMesh>& msg) {
      if (msg->revision() != p->step + 1) return;  // the start-up network, or a stale one
      const auto size = [](const auto* v) { return v ? v->size() : 0u; };
      p->steps.push_back({{"revision", msg->revision()},
                          {"vertices", size(msg->network_vertices())},
                          {"edges", size(msg->curves())},
                          {"faces", size(msg->faces())},
                          {"latency_s", (now_ns() - p->sent_ns) * 1e-9}});
      // The last diagnostics travel on their own socket: give them 0.3 s to arrive.
      if (++p->step > p->strokes.size()) return (void)node.after(0.3, [finish]() { finish(0); });
      p->send_next();
    });
  });
}
