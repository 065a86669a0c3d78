// deformation-peer-cgal: CGAL 5.5 Surface_mesh_deformation (ORIGINAL_ARAP or SRE_ARAP) under the
// protocol deformation-bench writes (DIR/rest.off, fixed.txt, handle.txt, protocol.json): the
// region of interest is every vertex but F, the control vertices are H, each frame sets H's
// targets to its rest positions plus frame·step and runs deform(iterations, 0). Prints one JSON
// line (setup = preprocess(), i.e. the Laplacian and its sparse LU; per-frame CPU and wall time)
// and writes DIR/cgal-<algorithm>-<iterations>it.off. Benchmark-only peer, built by run.sh.
//
//   deformation-peer-cgal DIR (arap|sr-arap) ITERATIONS [SETTLE_FRAMES]
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_deformation.h>
#include <CGAL/boost/graph/IO/OFF.h>
#include <time.h>

#include <chrono>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

using Kernel = CGAL::Simple_cartesian<double>;
using Mesh = CGAL::Surface_mesh<Kernel::Point_3>;
using Vertex = boost::graph_traits<Mesh>::vertex_descriptor;

namespace {

double thread_cpu() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}
double wall() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }
std::vector<int> read_ids(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::vector<int> ids;
  int v;
  while (in >> v) ids.push_back(v);
  return ids;
}

template <CGAL::Deformation_algorithm_tag TAG>
int run(const std::string& dir, const std::string& name, unsigned iterations, int settle) {
  Mesh mesh;
  if (!CGAL::IO::read_OFF(dir + "/rest.off", mesh) || mesh.number_of_vertices() == 0) {
    std::cerr << "deformation-peer-cgal: cannot read " << dir << "/rest.off\n";
    return 2;
  }
  nlohmann::json proto;
  std::ifstream(dir + "/protocol.json") >> proto;
  const std::vector<int> fixed = read_ids(dir + "/fixed.txt"), handle = read_ids(dir + "/handle.txt");
  const int frames = proto["frames"];
  const Kernel::Vector_3 step(proto["step"][0].get<double>(), proto["step"][1].get<double>(),
                              proto["step"][2].get<double>());
  std::vector<char> is_fixed(mesh.number_of_vertices(), 0);
  for (const int v : fixed) is_fixed[static_cast<std::size_t>(v)] = 1;
  std::vector<Kernel::Point_3> rest;
  for (const Vertex v : mesh.vertices()) rest.push_back(mesh.point(v));

  using Deformation = CGAL::Surface_mesh_deformation<Mesh, CGAL::Default, CGAL::Default, TAG>;
  const double c0 = thread_cpu(), w0 = wall();
  Deformation deform(mesh);
  std::vector<Vertex> roi;
  for (const Vertex v : mesh.vertices())
    if (!is_fixed[v.idx()]) roi.push_back(v);
  deform.insert_roi_vertices(roi.begin(), roi.end());
  for (const int h : handle) deform.insert_control_vertex(Vertex(static_cast<Mesh::size_type>(h)));
  if (!deform.preprocess()) {
    std::cerr << "deformation-peer-cgal: preprocess() failed\n";
    return 1;
  }
  const double setup_cpu = thread_cpu() - c0, setup_wall = wall() - w0;
  std::vector<double> fc, fw;
  for (int f = 1; f <= frames; ++f) {
    for (const int h : handle)
      deform.set_target_position(Vertex(static_cast<Mesh::size_type>(h)), rest[static_cast<std::size_t>(h)] + f * step);
    const double c1 = thread_cpu(), w1 = wall();
    deform.deform(iterations, 0.0);
    fc.push_back(thread_cpu() - c1);
    fw.push_back(wall() - w1);
  }
  const std::string out = dir + "/cgal-" + name + "-" + std::to_string(iterations) + "it.off";
  if (!CGAL::IO::write_OFF(out, mesh, CGAL::parameters::stream_precision(17))) {
    std::cerr << "deformation-peer-cgal: cannot write " << out << "\n";
    return 1;
  }
  // settling: further frames with the handle still, until CGAL's relative energy change < 1e-6
  // between frames (its own criterion; -1 if not within settle frames)
  int settled = -1;
  double last = -1;
  for (int s = 1; s <= settle; ++s) {
    deform.deform(iterations, 0.0);
    double e = 0;
    for (const Vertex v : mesh.vertices()) e += CGAL::squared_distance(mesh.point(v), rest[v.idx()]);
    if (last > 0 && std::abs(e - last) <= 1e-6 * last) {
      settled = s;
      break;
    }
    last = e;
  }
  double mc = 0, mw = 0, xc = 0, xw = 0;
  for (std::size_t k = 0; k < fc.size(); ++k) {
    mc += fc[k] / static_cast<double>(fc.size());
    mw += fw[k] / static_cast<double>(fw.size());
    xc = std::max(xc, fc[k]);
    xw = std::max(xw, fw[k]);
  }
  std::cout << nlohmann::json{{"label", "cgal-" + name + "-" + std::to_string(iterations) + "it"},
                              {"method", "cgal-" + name},
                              {"iterations_per_frame_mean", iterations},
                              {"setup_cpu_s", setup_cpu},
                              {"setup_wall_s", setup_wall},
                              {"frame_cpu_ms_mean", 1e3 * mc},
                              {"frame_cpu_ms_max", 1e3 * xc},
                              {"frame_wall_ms_mean", 1e3 * mw},
                              {"frame_wall_ms_max", 1e3 * xw},
                              {"settle_frames", settled >= 0 ? nlohmann::json(settled) : nlohmann::json(nullptr)},
                              {"result", out}}
                   .dump()
            << std::endl;
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::cerr << "usage: deformation-peer-cgal DIR (arap|sr-arap) ITERATIONS [SETTLE_FRAMES]\n";
    return 2;
  }
  const std::string dir = argv[1], algo = argv[2];
  const int it = std::atoi(argv[3]);
  const int settle = argc > 4 ? std::atoi(argv[4]) : 30;
  if (it < 1) {
    std::cerr << "deformation-peer-cgal: ITERATIONS must be at least 1\n";
    return 2;
  }
  try {
    if (algo == "arap") return run<CGAL::ORIGINAL_ARAP>(dir, algo, static_cast<unsigned>(it), settle);
    if (algo == "sr-arap") return run<CGAL::SRE_ARAP>(dir, algo, static_cast<unsigned>(it), settle);
  } catch (const std::exception& e) {
    std::cerr << "deformation-peer-cgal: " << e.what() << "\n";
    return 1;
  }
  std::cerr << "deformation-peer-cgal: algorithm must be arap or sr-arap\n";
  return 2;
}
