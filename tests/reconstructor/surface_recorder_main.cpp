// fires-test-surface-recorder: a test sink that records the reconstructor's surfaces (revisions,
// sizes, the radius range about the origin) and reports, and writes them as one JSON document at
// exit (temp file + rename) for the integration tests to check.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "fires/graph_file/run_node.hpp"
#include "fires/runtime/node.hpp"

using nlohmann::json;

int main(int argc, char** argv) {
  using namespace fires;
  using namespace fires::runtime;
  namespace m = fires::msgs;
  NodeInterface iface("test_surface_recorder", "records surfaces and reconstruction reports as JSON (tests)");
  iface.input<m::SurfaceMesh>("surface", "surfaces", false)
      .input<m::ReconstructionReport>("diagnostics", "reconstruction reports", false)
      .param("out", "", "JSON file written at exit");
  return graph_file::run_node(argc, argv, iface, [](Node& node) {
    const auto path = node.param<std::string>("out");
    if (path.empty()) throw std::invalid_argument("out must name a file");
    auto doc = std::make_shared<json>(json{{"surfaces", json::array()}, {"reports", json::array()}});
    node.on_message<m::SurfaceMesh>("surface", [doc](const Message<m::SurfaceMesh>& msg) {
      double rmin = INFINITY, rmax = 0;
      const auto n = msg->vertices() ? msg->vertices()->size() : 0u;
      for (flatbuffers::uoffset_t i = 0; i < n; ++i) {
        const auto* p = msg->vertices()->Get(i);
        const double r = std::sqrt(p->x() * p->x() + p->y() * p->y() + p->z() * p->z());
        rmin = std::min(rmin, r);
        rmax = std::max(rmax, r);
      }
      (*doc)["surfaces"].push_back({{"revision", msg->revision()},
                                    {"source_revision", msg->source_revision()},
                                    {"vertices", n},
                                    {"quads", msg->quads() ? msg->quads()->size() / 4 : 0u},
                                    {"method", msg->method() ? msg->method()->str() : ""},
                                    {"radius_min", n ? rmin : 0.0},
                                    {"radius_max", rmax},
                                    {"source_ns", msg.info.source_ns},
                                    {"receive_ns", msg.info.receive_ns}});
    });
    node.on_message<m::ReconstructionReport>("diagnostics", [doc](const Message<m::ReconstructionReport>& msg) {
      const auto& r = msg.msg;
      (*doc)["reports"].push_back({{"source_revision", r.source_revision()},
                                   {"surface_revision", r.surface_revision()},
                                   {"ok", r.ok()},
                                   {"error", r.error() ? r.error()->str() : ""},
                                   {"seconds", r.seconds()},
                                   {"latency_s", r.latency_s()},
                                   {"surface_faces", r.surface_faces()},
                                   {"networks_received", r.networks_received()},
                                   {"networks_dropped", r.networks_dropped()},
                                   {"rebuilds_failed", r.rebuilds_failed()}});
    });
    node.on_stop([doc, path] {
      const std::string tmp = path + ".tmp";
      {
        std::ofstream f(tmp);
        f << doc->dump() << "\n";
      }
      std::filesystem::rename(tmp, path);
    });
  });
}
