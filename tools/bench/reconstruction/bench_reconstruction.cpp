// bench-reconstruction — how long a curve network takes to become a surface (issue 15):
//   * V1 (S = 2 basic refinement steps, 2 Catmull–Clark steps) and V2 (n_MAX = 5, 5 outer iterations,
//     2 Catmull–Clark steps), from a PolylineMesh in memory to the final surface with its curvature
//     (what the reconstructor node will publish, without the message), on networks of 10, 50, 200
//     and 1,000 faces;
//   * the peer, in the same run: OpenSubdiv 3.5 refining the same cage (the Refined Mesh with its
//     creases) 2 levels from scratch (TopologyDescriptor → TopologyRefinerFactory::Create →
//     RefineUniform → PrimvarRefiner::Interpolate), and our subdivision step alone on that cage;
//   * wall and thread-CPU p50/p99 over the repetitions (the machine is shared: CPU time is the
//     steadier number);
//   * where V2's flow spends its CPU time (SurfaceDiffusionReport's phase profile, medians over the
//     repetitions), printed as a second table after the first.
// Networks: an open quad sheet of nu × nv faces on a wavy surface, its curves sampled with 17
// points each (what the curve smoother hands the ISS editor), two curves sharp.
#include <CLI/CLI.hpp>
#include <opensubdiv/far/primvarRefiner.h>
#include <opensubdiv/far/topologyDescriptor.h>
#include <opensubdiv/far/topologyRefinerFactory.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <functional>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "fires/args/parse.hpp"
#include "fires/geometry/reconstruction/example_networks.hpp"
#include "fires/geometry/reconstruction/reconstruct.hpp"
#include "sheet_network.hpp"

using namespace fires::geometry;
namespace Far = OpenSubdiv::Far;
namespace Sdc = OpenSubdiv::Sdc;

namespace {

double thread_cpu() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}
double wall() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

struct Stats {
  double wall_p50 = 0, wall_p99 = 0, cpu_p50 = 0, cpu_p99 = 0;
};
double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const double k = p * (v.size() - 1);
  const std::size_t i = static_cast<std::size_t>(std::floor(k));
  const std::size_t j = std::min(i + 1, v.size() - 1);
  return v[i] + (k - i) * (v[j] - v[i]);
}
Stats measure(int repeats, const std::function<void()>& run) {
  run();  // warm-up (allocator, caches)
  std::vector<double> w, c;
  for (int r = 0; r < repeats; ++r) {
    const double w0 = wall(), c0 = thread_cpu();
    run();
    c.push_back(thread_cpu() - c0);
    w.push_back(wall() - w0);
  }
  return {percentile(w, 0.5), percentile(w, 0.99), percentile(c, 0.5), percentile(c, 0.99)};
}

struct OsdPoint {
  double p[3];
  void Clear(void* = nullptr) { p[0] = p[1] = p[2] = 0; }
  void AddWithWeight(const OsdPoint& s, double w) {
    p[0] += w * s.p[0];
    p[1] += w * s.p[1];
    p[2] += w * s.p[2];
  }
};

// The peer: OpenSubdiv from scratch on the cage, `levels` uniform levels, positions interpolated.
std::size_t opensubdiv_refine(const ControlMesh& cage, int levels) {
  std::vector<int> sizes(cage.num_faces());
  for (int f = 0; f < cage.num_faces(); ++f) sizes[f] = cage.face_size(f);
  std::vector<int> pairs;
  std::vector<float> weights;
  for (const auto& c : cage.creases) {
    pairs.push_back(c.a);
    pairs.push_back(c.b);
    weights.push_back(static_cast<float>(c.sharpness));
  }
  Far::TopologyDescriptor desc;
  desc.numVertices = cage.num_vertices();
  desc.numFaces = cage.num_faces();
  desc.numVertsPerFace = sizes.data();
  desc.vertIndicesPerFace = cage.face_vertices.data();
  desc.numCreases = static_cast<int>(weights.size());
  desc.creaseVertexIndexPairs = pairs.data();
  desc.creaseWeights = weights.data();
  Sdc::Options sdc;
  sdc.SetVtxBoundaryInterpolation(Sdc::Options::VTX_BOUNDARY_EDGE_AND_CORNER);
  using Factory = Far::TopologyRefinerFactory<Far::TopologyDescriptor>;
  std::unique_ptr<Far::TopologyRefiner> refiner(Factory::Create(desc, Factory::Options(Sdc::SCHEME_CATMARK, sdc)));
  Far::TopologyRefiner::UniformOptions uniform(levels);
  uniform.fullTopologyInLastLevel = true;
  refiner->RefineUniform(uniform);
  std::vector<OsdPoint> buffer(refiner->GetNumVerticesTotal());
  for (int i = 0; i < cage.num_vertices(); ++i) buffer[i] = {{cage.points[i][0], cage.points[i][1], cage.points[i][2]}};
  Far::PrimvarRefinerReal<double> primvar(*refiner);
  OsdPoint* src = buffer.data();
  for (int level = 1; level <= levels; ++level) {
    OsdPoint* dst = src + refiner->GetLevel(level - 1).GetNumVertices();
    primvar.Interpolate(level, src, dst);
    src = dst;
  }
  return static_cast<std::size_t>(refiner->GetLevel(levels).GetNumFaces());
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Reconstruction benchmark: V1 and V2 from a PolylineMesh, beside OpenSubdiv on the same cage.",
               "bench-reconstruction"};
  std::vector<int> sizes = {10, 50, 200, 1000};
  int repeats = 30;
  bool json = false;
  app.add_option("--faces", sizes, "network face counts (10, 50, 200, 1000)");
  app.add_option("--repeat", repeats, "repetitions per row (fewer for 1,000 faces: repeat/10, at least 3)");
  app.add_flag("--json", json, "print every row as one JSON object on the last line");
  if (const int code = fires::args::parse(app, argc, argv); code >= 0) return code;
  nlohmann::json rows = nlohmann::json::array();
  std::vector<std::string> profile_rows;
  std::printf(
      "| faces | method | out faces | wall p50 ms | wall p99 ms | CPU p50 ms | CPU p99 ms | OpenSubdiv 2 levels CPU "
      "p50 ms | "
      "ratio (CPU p50) | our subdivision alone CPU p50 ms |\n|---|---|---|---|---|---|---|---|---|---|\n");
  for (int n : sizes) {
    const auto shape = fires::bench::sheet_shape(n);
    const PolylineMesh net = fires::bench::sheet_network(shape.first, shape.second, 17);
    const int reps = n >= 1000 ? std::max(3, repeats / 10) : n >= 200 ? std::max(5, repeats / 3) : repeats;
    std::cerr << "bench-reconstruction: " << n << " faces (" << shape.first << " x " << shape.second << "), " << reps
              << " repetitions\n";
    for (auto method : {ReconstructionMethod::V1, ReconstructionMethod::V2}) {
      ReconstructionOptions o;
      o.method = method;
      o.basic_refinement_steps = 2;
      o.subdivision = parse_subdivision("cc", 2);
      Reconstruction last;
      const Stats total = measure(reps, [&] { last = reconstruct(net, o); });
      const ControlMesh cage = to_control_mesh(last.refined);
      std::size_t peer_faces = 0;
      const Stats peer = measure(reps, [&] { peer_faces = opensubdiv_refine(cage, 2); });
      const Stats ours = measure(reps, [&] { (void)subdivide(last.refined, o.subdivision); });
      const double ratio = total.cpu_p50 / peer.cpu_p50;
      std::printf("| %d | %s | %d | %.2f | %.2f | %.2f | %.2f | %.2f | %.1f | %.2f |\n", n, to_string(method),
                  last.surface.num_faces(), 1e3 * total.wall_p50, 1e3 * total.wall_p99, 1e3 * total.cpu_p50,
                  1e3 * total.cpu_p99, 1e3 * peer.cpu_p50, ratio, 1e3 * ours.cpu_p50);
      std::fflush(stdout);
      if (peer_faces != static_cast<std::size_t>(last.surface.num_faces()))
        std::cerr << "bench-reconstruction: face counts differ (" << peer_faces << " vs " << last.surface.num_faces()
                  << ")\n";
      double cached_cpu_p50 = 0, cached_cpu_p99 = 0;
      if (method == ReconstructionMethod::V2) {
        // An edit that keeps the topology: the same network again with a cache (analysis reused).
        ReconstructionCache cache;
        (void)reconstruct(net, o, &cache);
        std::vector<SurfaceDiffusionReport> flows;
        const Stats cached = measure(reps, [&] {
          last = reconstruct(net, o, &cache);
          flows.push_back(last.stats.diffusion);
        });
        auto median_ms = [&](double SurfaceDiffusionReport::*field) {
          std::vector<double> v;
          for (const auto& f : flows) v.push_back(f.*field);
          return 1e3 * percentile(v, 0.5);
        };
        char line[512];
        std::snprintf(line, sizeof line, "| %d | %d | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f |", n,
                      static_cast<int>(last.refined.vertices.size()),
                      median_ms(&SurfaceDiffusionReport::cpu_seconds_setup),
                      median_ms(&SurfaceDiffusionReport::cpu_seconds_assemble),
                      median_ms(&SurfaceDiffusionReport::cpu_seconds_step_one),
                      median_ms(&SurfaceDiffusionReport::cpu_seconds_step_two_assemble),
                      median_ms(&SurfaceDiffusionReport::cpu_seconds_step_two_factorise),
                      median_ms(&SurfaceDiffusionReport::cpu_seconds_step_two_solve),
                      1e3 * percentile(
                                [&] {
                                  std::vector<double> v;
                                  for (const auto& f : flows) v.push_back(f.seconds);
                                  return v;
                                }(),
                                0.5));
        profile_rows.push_back(line);
        cached_cpu_p50 = cached.cpu_p50;
        cached_cpu_p99 = cached.cpu_p99;
        std::printf("| %d | v2, same topology (cache) | %d | %.2f | %.2f | %.2f | %.2f | | | |\n", n,
                    last.surface.num_faces(), 1e3 * cached.wall_p50, 1e3 * cached.wall_p99, 1e3 * cached.cpu_p50,
                    1e3 * cached.cpu_p99);
        std::fflush(stdout);
      }
      rows.push_back({{"faces", n},
                      {"cached_cpu_p50", cached_cpu_p50},
                      {"cached_cpu_p99", cached_cpu_p99},
                      {"method", to_string(method)},
                      {"out_faces", last.surface.num_faces()},
                      {"refined_faces", last.refined.faces.size()},
                      {"wall_p50", total.wall_p50},
                      {"wall_p99", total.wall_p99},
                      {"cpu_p50", total.cpu_p50},
                      {"cpu_p99", total.cpu_p99},
                      {"opensubdiv_cpu_p50", peer.cpu_p50},
                      {"opensubdiv_wall_p50", peer.wall_p50},
                      {"our_subdivision_cpu_p50", ours.cpu_p50},
                      {"ratio_cpu_p50", ratio},
                      {"repetitions", reps}});
    }
  }
  std::printf(
      "\nV2 flow profile, same topology (cache): CPU ms per reconstruction, medians\n"
      "| faces | flow vertices | setup | assemble L̄, H | STEP 1 | STEP 2 matrix | STEP 2 factorise | STEP 2 solve | "
      "flow wall |\n|---|---|---|---|---|---|---|---|---|\n");
  for (const auto& line : profile_rows) std::printf("%s\n", line.c_str());
  if (json) std::cout << nlohmann::json{{"rows", rows}}.dump() << std::endl;
  return 0;
}
