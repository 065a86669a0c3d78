// deformation-bench: our deformation methods on a real mesh under the benchmark protocol of
// tools/bench/deformation/README.md (bottom 10 % fixed, top 5 % a handle moved by 2 % of the
// height per frame, 20 frames, then the handle stops), and the evaluation of any result file
// (edge-length distortion, ARAP energy) so that the CGAL peer is measured by the same code.
//
//   deformation-bench run MESH --out DIR [--axis X] [--move-axis X] [--frames 20] [--step 0.02]
//                         [--methods a,b,...] [--iterations-per-frame N] [--budget-ms-linear 2]
//                         [--budget-ms-laplacian 16] [--budget-ms-total 33] [--settle-frames 30]
//   deformation-bench evaluate REST RESULT [--handle FILE --translate X,Y,Z]
//
// `run` writes DIR/rest.off (the repaired mesh the peer reads), DIR/fixed.txt, DIR/handle.txt,
// DIR/protocol.json (axis, step, frames) and per method DIR/<method>[-budget].off and one JSON
// line per configuration on stdout. Exit 0 success, 2 bad usage/input, 1 internal failure.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <time.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "fires/args/parse.hpp"
#include "fires/geometry/deformation/deformation_measures.hpp"
#include "fires/geometry/deformation/deformer.hpp"
#include "fires/geometry/deformation/vertex_selection.hpp"
#include "fires/geometry/mesh_io.hpp"
#include "fires/geometry/mesh_measures.hpp"
#include "fires/geometry/mesh_validation.hpp"
#include "fires/geometry/solvers.hpp"

namespace fs = std::filesystem;
using json = nlohmann::json;
using namespace fires::geometry;

namespace {

double thread_cpu() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}
double wall() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

void write_ids(const std::string& path, const std::vector<int>& ids) {
  std::ofstream o(path);
  for (const int i : ids) o << i << "\n";
  if (!o) throw std::runtime_error("cannot write " + path);
}
int axis_of(const std::string& s) {
  if (s == "x") return 0;
  if (s == "y") return 1;
  if (s == "z") return 2;
  throw std::invalid_argument("axis must be x, y or z");
}

struct Stats {
  double mean = 0, max = 0;
};
Stats stats(const std::vector<double>& v) {
  Stats s;
  for (const double x : v) {
    s.mean += x;
    s.max = std::max(s.max, x);
  }
  if (!v.empty()) s.mean /= static_cast<double>(v.size());
  return s;
}

int run(int argc, char** argv) {
  CLI::App app{"Run our deformation methods under the benchmark protocol."};
  app.name("deformation-bench run");
  std::string mesh_path, out, axis_name = "auto", move_name = "auto",
                              methods_text = "stretch,bend,combined,laplacian,total-alt,total-gn";
  int frames = 20, ipf = 5, settle = 30, gmres = 4, anderson = DeformOptions{}.anderson_depth;
  double forcing = DeformOptions{}.gmres_forcing;
  std::string step_kind = "default";
  bool wall_budget = false;
  double step = 0.02, budget_laplacian = 16, budget_total = 33;
  app.add_option("MESH", mesh_path)->required();
  app.add_option("--out", out)->required();
  app.add_option("--axis", axis_name, "height axis x|y|z (auto: the longest extent)");
  app.add_option("--move-axis", move_name, "direction of the handle motion (auto: the next axis)");
  app.add_option("--frames", frames);
  app.add_option("--step", step, "handle motion per frame as a fraction of the height");
  app.add_option("--methods", methods_text);
  app.add_option("--iterations-per-frame", ipf, "nonlinear: fixed iterations per frame (CGAL gets the same)");
  app.add_option("--budget-ms-laplacian", budget_laplacian);
  app.add_option("--budget-ms-total", budget_total);
  app.add_option("--settle-frames", settle, "frames allowed after the handle stops");
  app.add_option("--step-kind", step_kind, "nonlinear step: default | fixed-point | gauss-newton");
  app.add_option("--gmres", gmres, "Gauss-Newton: inner GMRES iterations at most");
  app.add_option("--anderson", anderson, "alternating method: Anderson acceleration depth");
  app.add_option("--forcing", forcing, "Gauss-Newton: inner relative residual");
  app.add_flag("--wall-budget", wall_budget, "frame budgets in wall time (default: this thread's CPU time)");
  if (const int code = fires::args::parse(app, argc, argv); code >= 0) return code;
  std::error_code ec;
  fs::create_directories(out, ec);
  LoadedTriMesh m = load_trimesh(mesh_path, {.repair = true});
  const TriMesh& mesh = m.mesh;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  for (const auto v : mesh.vertices())
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], mesh.point(v)[k]);
      hi[k] = std::max(hi[k], mesh.point(v)[k]);
    }
  int axis = 0;
  if (axis_name == "auto")
    (hi - lo).maxCoeff(&axis);
  else
    axis = axis_of(axis_name);
  const int move = move_name == "auto" ? (axis + 1) % 3 : axis_of(move_name);
  const double height = hi[axis] - lo[axis];
  const std::vector<int> fixed = vertices_in_slab(mesh, axis, 0.0, 0.10);
  const std::vector<int> handle = vertices_in_slab(mesh, axis, 0.95, 1.0);
  write_mesh(mesh, out + "/rest.off");
  write_ids(out + "/fixed.txt", fixed);
  write_ids(out + "/handle.txt", handle);
  Eigen::Vector3d dir = Eigen::Vector3d::Zero();
  dir[move] = step * height;
  {
    std::ofstream p(out + "/protocol.json");
    p << json{{"mesh", mesh_path},
              {"vertices", mesh.n_vertices()},
              {"faces", mesh.n_faces()},
              {"axis", axis},
              {"move_axis", move},
              {"height", height},
              {"step", {dir[0], dir[1], dir[2]}},
              {"frames", frames},
              {"fixed", fixed.size()},
              {"handle", handle.size()},
              {"iterations_per_frame", ipf}}
             .dump()
      << "\n";
  }
  std::stringstream ms(methods_text);
  std::string name;
  while (std::getline(ms, name, ',')) {
    const DeformMethod method = parse_deform_method(name);
    std::vector<std::pair<std::string, DeformOptions>> configs;
    DeformOptions o;
    o.method = method;
    o.gmres_iterations = gmres;
    o.anderson_depth = anderson;
    o.gmres_forcing = forcing;
    o.frame_cpu_clock = !wall_budget;
    if (step_kind == "fixed-point")
      o.step = NonlinearStep::FixedPoint;
    else if (step_kind == "gauss-newton")
      o.step = NonlinearStep::GaussNewton;
    else if (step_kind != "default")
      throw std::invalid_argument("--step-kind must be default, fixed-point or gauss-newton");
    if (is_linear(method)) {
      configs.push_back({name, o});
    } else {
      o.iterations_per_frame = ipf;
      configs.push_back({name + "-" + std::to_string(ipf) + "it", o});
      o.frame_seconds = 1e-3 * (method == DeformMethod::Laplacian ? budget_laplacian : budget_total);
      configs.push_back({name + "-budget", o});
    }
    for (const auto& [label, opt] : configs) {
      const double c0 = thread_cpu(), w0 = wall();
      Deformer d(mesh, fixed, handle, opt);
      const double setup_cpu = thread_cpu() - c0, setup_wall = wall() - w0;
      std::vector<double> frame_cpu, frame_wall, frame_it;
      Eigen::Affine3d T = Eigen::Affine3d::Identity();
      for (int f = 1; f <= frames; ++f) {
        T = Eigen::Translation3d(static_cast<double>(f) * dir);
        const double c1 = thread_cpu(), w1 = wall();
        d.drag(T);
        frame_cpu.push_back(thread_cpu() - c1);
        frame_wall.push_back(wall() - w1);
        frame_it.push_back(d.last_frame().iterations);
      }
      const Coordinates after = d.positions();
      int settle_frames = 0;
      bool converged = d.last_frame().converged;
      while (!converged && settle_frames < settle) {
        d.drag(T);
        ++settle_frames;
        converged = d.last_frame().converged;
      }
      TriMesh res = mesh;
      set_vertex_positions(res, after);
      write_mesh(res, out + "/" + label + ".off");
      const DeformationDistortion dist = deformation_distortion(mesh, d.rest_positions(), after);
      const Stats sc = stats(frame_cpu), sw = stats(frame_wall), si = stats(frame_it);
      json j = {{"label", label},
                {"method", name},
                {"setup_cpu_s", setup_cpu},
                {"setup_wall_s", setup_wall},
                {"frame_cpu_ms_mean", 1e3 * sc.mean},
                {"frame_cpu_ms_max", 1e3 * sc.max},
                {"frame_wall_ms_mean", 1e3 * sw.mean},
                {"frame_wall_ms_max", 1e3 * sw.max},
                {"iterations_per_frame_mean", si.mean},
                {"settle_frames", converged ? json(settle_frames) : json(nullptr)},
                {"edge_length_change_rms_pct", dist.edge_length_change_rms_pct},
                {"dihedral_change_deg_mean", dist.dihedral_change_deg_mean},
                {"arap_energy", arap_energy(mesh, d.rest_positions(), after)},
                {"max_handle_error", max_handle_error(d.rest_positions(), after, handle, T)},
                {"residual", d.last_frame().residual}};
      std::cout << j.dump() << std::endl;
    }
  }
  return 0;
}

int evaluate(int argc, char** argv) {
  CLI::App app{"Distortion of a deformed mesh against its rest mesh (same connectivity)."};
  app.name("deformation-bench evaluate");
  std::string rest_path, result_path;
  app.add_option("REST", rest_path)->required();
  app.add_option("RESULT", result_path)->required();
  if (const int code = fires::args::parse(app, argc, argv); code >= 0) return code;
  const LoadedTriMesh rest = load_trimesh(rest_path);
  const PolygonSoup res = read_polygon_soup(result_path);
  if (res.points.size() != rest.mesh.n_vertices())
    throw MeshInputError(result_path + ": the result has a different vertex count than " + rest_path);
  const Coordinates X = vertex_positions(rest.mesh);
  Coordinates Y(X.rows(), 3);
  for (std::size_t i = 0; i < res.points.size(); ++i)
    Y.row(static_cast<Eigen::Index>(i)) << res.points[i][0], res.points[i][1], res.points[i][2];
  const DeformationDistortion dist = deformation_distortion(rest.mesh, X, Y);
  std::cout << json{{"result", result_path},
                    {"edge_length_change_rms_pct", dist.edge_length_change_rms_pct},
                    {"dihedral_change_deg_mean", dist.dihedral_change_deg_mean},
                    {"arap_energy", arap_energy(rest.mesh, X, Y)}}
                   .dump()
            << std::endl;
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string cmd = argc > 1 ? argv[1] : "";
  try {
    if (cmd == "run") return run(argc - 1, argv + 1);
    if (cmd == "evaluate") return evaluate(argc - 1, argv + 1);
    std::cerr << "usage: deformation-bench run MESH --out DIR [...] | evaluate REST RESULT (--help for details)\n";
    return cmd == "--help" || cmd == "-h" ? 0 : 2;
  } catch (const MeshInputError& e) {
    std::cerr << "deformation-bench: " << e.what() << "\n";
    return 2;
  } catch (const std::invalid_argument& e) {
    std::cerr << "deformation-bench: " << e.what() << ".\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "deformation-bench: internal error: " << e.what() << "\n";
    return 1;
  }
}
