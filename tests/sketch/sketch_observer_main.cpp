// fires-test-sketch-observer: records what the ISS editor publishes in a sketch graph (tests/sketch)
// — every network (revision, counts, border edges, sharp curves), every diagnostic, the pen events
// and the smoother's curves, each with its CLOCK_MONOTONIC receive time — and rewrites the JSON
// report `report` atomically after each message, so a test can poll it while the graph runs.
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "fires/graph_file/run_node.hpp"
#include "fires/runtime/clock.hpp"
#include "fires/runtime/node.hpp"

namespace {
using namespace fires;
using namespace fires::runtime;
namespace m = fires::msgs;
using nlohmann::json;

json network_summary(const m::PolylineMesh& n, std::int64_t received_ns) {
  const auto size = [](const auto* v) { return v ? static_cast<int>(v->size()) : 0; };
  // An edge walked by one face only lies on a border of the surface.
  std::map<int, int> uses;
  if (n.faces())
    for (const auto* f : *n.faces())
      if (f->curves())
        for (const int c : *f->curves()) ++uses[c >= 0 ? c : -c - 1];
  int border = 0, sharp = 0;
  json sharp_ids = json::array();
  for (int e = 0; e < size(n.curves()); ++e) {
    border += uses[e] == 1;
    const auto* c = n.curves()->Get(static_cast<flatbuffers::uoffset_t>(e));
    if (c->sharpness() >= 0.5f) {
      ++sharp;
      sharp_ids.push_back(c->id());
    }
  }
  const int V = size(n.network_vertices()), E = size(n.curves()), F = size(n.faces());
  return {{"revision", n.revision()},  {"vertices", V},          {"edges", E},           {"faces", F},
          {"euler", V - E + F},        {"border_edges", border}, {"sharp_edges", sharp}, {"sharp_curve_ids", sharp_ids},
          {"received_ns", received_ns}};
}
}  // namespace

int main(int argc, char** argv) {
  NodeInterface iface("test_sketch_observer", "records the ISS editor's networks and diagnostics (test fixture)");
  iface.input<m::PolylineMesh>("network", "the editor's network")
      .input<m::Diagnostic>("diagnostics", "the editor's diagnostics", false)
      .input<m::PenEvent>("events", "the pen driver's events", false)
      .input<m::SmoothedCurve>("curves", "the smoother's curves", false)
      .param("report", std::string("sketch-observer.json"), "JSON report path (rewritten after each message)");
  return graph_file::run_node(argc, argv, iface, [](Node& node) {
    auto report = std::make_shared<json>(json{{"networks", json::array()},
                                              {"diagnostics", json::array()},
                                              {"events", json::array()},
                                              {"curves", json::array()}});
    const std::string path = node.param<std::string>("report");
    auto write = [report, path]() {
      const std::string tmp = path + ".tmp";
      std::ofstream(tmp) << report->dump() << "\n";
      std::rename(tmp.c_str(), path.c_str());
    };
    node.on_message<m::PolylineMesh>("network", [report, write](const Message<m::PolylineMesh>& msg) {
      (*report)["networks"].push_back(network_summary(*msg.operator->(), now_ns()));
      write();
    });
    if (node.input_connected("diagnostics"))
      node.on_message<m::Diagnostic>("diagnostics", [report, write](const Message<m::Diagnostic>& d) {
        const auto str = [](const flatbuffers::String* s) { return s ? s->str() : std::string(); };
        (*report)["diagnostics"].push_back({{"code", str(d->code())},
                                            {"text", str(d->text())},
                                            {"subject", str(d->subject())},
                                            {"received_ns", now_ns()}});
        write();
      });
    if (node.input_connected("events"))
      node.on_message<m::PenEvent>("events", [report, write](const Message<m::PenEvent>& e) {
        if (e->kind() == m::PenEventKind::ButtonsChanged) return;
        (*report)["events"].push_back({{"kind", m::EnumNamePenEventKind(e->kind())},
                                       {"tool", m::EnumNameTool(e->tool())},
                                       {"host_receive_ns", e->host_receive_ns()}});
        write();
      });
    if (node.input_connected("curves"))
      node.on_message<m::SmoothedCurve>("curves", [report, write](const Message<m::SmoothedCurve>& c) {
        (*report)["curves"].push_back({{"stroke_id", c->stroke_id()},
                                       {"points", c->points() ? c->points()->size() : 0u},
                                       {"sharp", c->sharp()},
                                       {"tool", m::EnumNameTool(c->tool())},
                                       {"end_ns", c->end_ns()},
                                       {"received_ns", now_ns()}});
        write();
      });
  });
}
