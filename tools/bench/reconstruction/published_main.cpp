// bench-reconstruction-published — the "published" part of the reconstruction benchmark (issue 15):
// a node that publishes a PolylineMesh to a running fires-reconstructor and times until the
// SurfaceMesh of that revision arrives (decoding, reconstruction, encoding, transport and
// verification: what the sketch session waits for), one network at a time so nothing is dropped.
// For each face count: `repeat` rebuilds alternating two sheets of the same face count but
// different topology (nu × nv and nv × nu: nothing cached) and `repeat` rebuilds of one sheet
// again (an edit that keeps the topology: V2's analyses reused). Writes a markdown table to `out`
// and the rows as JSON to `json` at exit. Run by run-published.sh, which launches published.yaml.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>

#include <nlohmann/json.hpp>

#include "fires/graph_file/run_node.hpp"
#include "fires/mesh_codec/polyline_mesh_codec.hpp"
#include "fires/runtime/clock.hpp"
#include "fires/runtime/node.hpp"
#include "sheet_network.hpp"

namespace {
using namespace fires;
using namespace fires::runtime;
namespace m = fires::msgs;

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const double k = p * static_cast<double>(v.size() - 1);
  const auto i = static_cast<std::size_t>(std::floor(k));
  const std::size_t j = std::min(i + 1, v.size() - 1);
  return v[i] + (k - static_cast<double>(i)) * (v[j] - v[i]);
}

struct Sent {
  std::size_t row = 0;
  std::int64_t publish_ns = 0;
  bool warmup = false;
};
struct Row {
  int faces = 0;
  bool cached = false;
  std::vector<geometry::PolylineMesh> networks;  // alternated
  std::vector<double> latency, reconstruct;
  std::uint32_t surface_faces = 0;
};
}  // namespace

int main(int argc, char** argv) {
  NodeInterface iface("bench_reconstruction_published", "times PolylineMesh published -> SurfaceMesh received");
  iface.output<m::PolylineMesh>("network", "one network at a time")
      .input<m::SurfaceMesh>("surface", "the reconstructor's surfaces")
      .input<m::ReconstructionReport>("diagnostics", "the reconstructor's reports")
      .param("faces", std::vector<double>{10, 50, 200, 1000}, "network face counts")
      .param("repeat", 20, "timed rebuilds per row (a third of it at 200 faces, a tenth at 1,000; at least 3)")
      .param("label", "", "method label for the table")
      .param("out", "", "markdown table written at exit")
      .param("json", "", "JSON rows written at exit");
  return graph_file::run_node(argc, argv, iface, [](Node& node) {
    auto rows = std::make_shared<std::vector<Row>>();
    const int repeat = node.param<int>("repeat");
    for (double f : node.param<std::vector<double>>("faces")) {
      const int n = static_cast<int>(f);
      const auto [nu, nv] = bench::sheet_shape(n);
      for (bool cached : {false, true}) {
        Row r;
        r.faces = n;
        r.cached = cached;
        r.networks.push_back(bench::sheet_network(nu, nv, 17));
        if (!cached) r.networks.push_back(bench::sheet_network(nv, nu, 17));
        rows->push_back(std::move(r));
      }
    }
    auto plan = std::make_shared<std::vector<Sent>>();  // per revision − 1
    for (std::size_t i = 0; i < rows->size(); ++i) {
      const int n = (*rows)[i].faces;
      const int reps = std::max(3, n >= 1000 ? repeat / 10 : n >= 200 ? repeat / 3 : repeat);
      for (int k = 0; k < reps + 1; ++k) plan->push_back({i, 0, k == 0});
    }
    auto out = node.output<m::PolylineMesh>("network");
    auto send = [&node, rows, plan, out](std::uint64_t revision) mutable {
      if (revision > plan->size()) {
        node.stop(0);
        return;
      }
      auto& s = (*plan)[revision - 1];
      const Row& r = (*rows)[s.row];
      const auto& net = r.networks[revision % r.networks.size()];
      auto& b = out.builder();
      const auto root = mesh_codec::build_message(b, net, revision);
      s.publish_ns = now_ns();
      out.publish(root, s.publish_ns);
    };
    node.on_start([send]() mutable { send(1); });
    auto reconstruct_s = std::make_shared<std::map<std::uint64_t, double>>();
    node.on_message<m::ReconstructionReport>("diagnostics", [reconstruct_s](const Message<m::ReconstructionReport>& x) {
      (*reconstruct_s)[x->source_revision()] = x->ok() ? x->seconds_reconstruct() : NAN;
    });
    node.on_message<m::SurfaceMesh>("surface", [&node, rows, plan, send](const Message<m::SurfaceMesh>& x) mutable {
      const std::uint64_t rev = x->source_revision();
      if (rev == 0 || rev > plan->size()) return;
      const auto& s = (*plan)[rev - 1];
      Row& r = (*rows)[s.row];
      r.surface_faces = x->quads() ? x->quads()->size() / 4 : 0;
      if (!s.warmup) r.latency.push_back(ns_to_s(x.info.receive_ns - s.publish_ns));
      node.log().debug("revision {}: {:.1f} ms", rev, 1e3 * ns_to_s(x.info.receive_ns - s.publish_ns));
      send(rev + 1);
    });
    node.on_stop([&node, rows, plan, reconstruct_s] {
      for (std::size_t rev = 1; rev <= plan->size(); ++rev)
        if (auto it = reconstruct_s->find(rev); it != reconstruct_s->end() && !(*plan)[rev - 1].warmup)
          (*rows)[(*plan)[rev - 1].row].reconstruct.push_back(it->second);
      const auto label = node.param<std::string>("label");
      std::string md =
          "| faces | method | topology | out faces | published→received p50 ms | p99 ms | in-node reconstruction "
          "p50 ms | messaging + codec p50 ms | n |\n|---|---|---|---|---|---|---|---|---|\n";
      auto js = nlohmann::json::array();
      for (const auto& r : *rows) {
        const double p50 = percentile(r.latency, 0.5), p99 = percentile(r.latency, 0.99);
        const double rec = percentile(r.reconstruct, 0.5);
        md += fmt::format("| {} | {} | {} | {} | {:.1f} | {:.1f} | {:.1f} | {:.1f} | {} |\n", r.faces, label,
                          r.cached ? "same (cache)" : "new", r.surface_faces, 1e3 * p50, 1e3 * p99, 1e3 * rec,
                          1e3 * (p50 - rec), r.latency.size());
        js.push_back({{"faces", r.faces},
                      {"method", label},
                      {"cached", r.cached},
                      {"out_faces", r.surface_faces},
                      {"p50_s", p50},
                      {"p99_s", p99},
                      {"reconstruct_p50_s", rec},
                      {"samples", r.latency.size()}});
      }
      if (const auto path = node.param<std::string>("out"); !path.empty()) std::ofstream(path) << md;
      if (const auto path = node.param<std::string>("json"); !path.empty())
        std::ofstream(path) << nlohmann::json{{"rows", js}}.dump() << "\n";
    });
  });
}
