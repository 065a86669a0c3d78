// deform-table: the three deformation cases of the thesis's Figs. 2.14–2.16 (bumpy plane,
// cylinder, cube; generated, fires/geometry/deformation/figure_cases.hpp) for every method of
// §2.3 — setup and solve time, iterations, edge-length change, normal change, the detail lost
// (dihedral change), the handle error and, on the cylinder, the cross-section radius and shear.
// Writes OUT/table.md, OUT/results.json and every result as OUT/<case>-<method>.ply with vertex
// colours (F red, H green, free blue, the figures' colours) for side-by-side renders.
//
//   deform-table [--out DIR] [--resolution R] [--iterations N]
//
// request_vertex_colors() instantiates OpenMesh's PropertyT<Vec3uc>::push_back, which copies a
// default-constructed (deliberately uninitialised) VectorT: GCC 12 warns inside the library
// headers. Every colour is written before the file is.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <Eigen/Eigenvalues>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>

#include "fires/args/parse.hpp"
#include "fires/geometry/deformation/deformation_measures.hpp"
#include "fires/geometry/deformation/deformer.hpp"
#include "fires/geometry/deformation/figure_cases.hpp"
#include "fires/geometry/mesh_io.hpp"

namespace fs = std::filesystem;
using json = nlohmann::json;
using namespace fires::geometry;

namespace {

// cross-section rings of the generated cylinder (radius 0.05): worst radius change and shear
struct Rings {
  double radius_pct = 0, shear_deg = 0;
};
Rings cylinder_rings(const Coordinates& X, const Coordinates& Y, double radius) {
  std::map<long, std::vector<int>> rings;
  for (Eigen::Index i = 0; i < X.rows(); ++i)
    if (std::hypot(X(i, 0), X(i, 1)) > radius * (1 - 1e-9)) rings[std::lround(X(i, 2) * 1e6)].push_back(i);
  std::vector<Eigen::Vector3d> c, nrm;
  Rings out;
  for (const auto& [z, ids] : rings) {
    Eigen::Vector3d m = Eigen::Vector3d::Zero();
    for (const int i : ids) m += Y.row(i).transpose();
    m /= static_cast<double>(ids.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    double r = 0;
    for (const int i : ids) {
      const Eigen::Vector3d d = Y.row(i).transpose() - m;
      cov += d * d.transpose();
      r += d.norm() / static_cast<double>(ids.size());
    }
    out.radius_pct = std::max(out.radius_pct, 100 * std::abs(r / radius - 1));
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
    c.push_back(m);
    nrm.push_back(es.eigenvectors().col(0));
  }
  for (std::size_t k = 1; k + 1 < c.size(); ++k) {
    const Eigen::Vector3d axis = (c[k + 1] - c[k - 1]).normalized();
    out.shear_deg = std::max(out.shear_deg, std::acos(std::min(1.0, std::abs(axis.dot(nrm[k])))) * 180 / M_PI);
  }
  return out;
}

void write_coloured(const DeformationCase& c, const Coordinates& Y, const std::string& path) {
  TriMesh m = c.mesh;
  set_vertex_positions(m, Y);
  m.request_vertex_colors();
  for (const auto v : m.vertices()) m.set_color(v, TriMesh::Color(60, 90, 200));
  for (const int f : c.fixed) m.set_color(m.vertex_handle(static_cast<unsigned>(f)), TriMesh::Color(210, 40, 40));
  for (const int h : c.handle) m.set_color(m.vertex_handle(static_cast<unsigned>(h)), TriMesh::Color(40, 180, 60));
  write_mesh(m, path, {.binary = true, .vertex_colors = true});
}

std::string fixed(double v, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"The deformation table of Figs. 2.14-2.16: every method of §2.3 on the three generated cases.",
               "deform-table"};
  std::string out = "build/experiments/deform-table";
  double resolution = 1.0;
  int iterations = 200;
  app.add_option("--out", out, "output folder (created)");
  app.add_option("--resolution", resolution, "mesh resolution factor (1: the default meshes)");
  app.add_option("--iterations", iterations, "nonlinear methods: at most this many iterations");
  if (const int code = fires::args::parse(app, argc, argv); code >= 0) return code;
  if (!(resolution > 0) || iterations < 1) {
    std::cerr << "deform-table: --resolution must be positive and --iterations at least 1.\n";
    return 2;
  }
  std::error_code ec;
  fs::create_directories(out, ec);
  if (!fs::is_directory(out)) {
    std::cerr << "deform-table: cannot create the output folder '" << out << "'.\n";
    return 2;
  }
  try {
    json all = json::array();
    std::ostringstream md;
    md << "| case (V) | method | setup s | solve s | iterations | edge-length change RMS % | max % | normal change ° "
          "| dihedral change ° | area change % | handle error m | radius change % | shear ° |\n"
       << "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    struct Variant {
      std::string label;
      DeformOptions options;
    };
    const std::vector<Variant> variants = {
        {"stretch", {.method = DeformMethod::Stretch}},
        {"bend", {.method = DeformMethod::Bend}},
        {"combined", {.method = DeformMethod::Combined}},
        {"bend (soft)", {.method = DeformMethod::Bend, .constraints = ConstraintMode::Soft}},
        {"total-alt", {.method = DeformMethod::TotalAlternating}},
        {"total-gn", {.method = DeformMethod::TotalGaussNewton}},
        {"total, thesis J=0 step", {.method = DeformMethod::TotalGaussNewton, .step = NonlinearStep::FixedPoint}},
        {"laplacian", {.method = DeformMethod::Laplacian}},
    };
    for (const DeformationCase& c : {bumpy_plane_case(resolution), cylinder_case(resolution), cube_case(resolution)}) {
      std::cerr << "deform-table: " << c.name << " (" << c.mesh.n_vertices() << " vertices): " << c.description << "\n";
      write_coloured(c, vertex_positions(c.mesh), out + "/" + c.name + "-rest.ply");
      for (const Variant& v : variants) {
        Deformer d(c.mesh, c.fixed, c.handle, v.options);
        const auto t0 = std::chrono::steady_clock::now();
        const Coordinates& Y = d.solve(c.transform, iterations);
        const double solve_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const DeformationDistortion dist = deformation_distortion(c.mesh, d.rest_positions(), Y);
        const double herr = max_handle_error(d.rest_positions(), Y, c.handle, c.transform);
        const DeformFrame& f = d.last_frame();
        json j = {{"case", c.name},
                  {"vertices", c.mesh.n_vertices()},
                  {"method", v.label},
                  {"seconds_setup", d.setup_seconds()},
                  {"seconds_solve", solve_s},
                  {"iterations", f.iterations},
                  {"converged", f.converged},
                  {"stalled", f.stalled},
                  {"residual_initial", f.residual_history.empty() ? 0.0 : f.residual_history.front()},
                  {"residual", f.residual},
                  {"edge_length_change_rms_pct", dist.edge_length_change_rms_pct},
                  {"edge_length_change_max_pct", dist.edge_length_change_max_pct},
                  {"normal_change_deg_mean", dist.normal_change_deg_mean},
                  {"dihedral_change_deg_mean", dist.dihedral_change_deg_mean},
                  {"area_change_pct", dist.area_change_pct},
                  {"max_handle_error", herr}};
        std::string radius = "", shear = "";
        if (c.name == "cylinder") {
          const Rings r = cylinder_rings(d.rest_positions(), Y, 0.05);
          j["radius_change_pct"] = r.radius_pct;
          j["shear_deg"] = r.shear_deg;
          radius = fixed(r.radius_pct, 2);
          shear = fixed(r.shear_deg, 1);
        }
        std::string file = v.label;
        for (char& ch : file)
          if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '-';
        write_coloured(c, Y, out + "/" + c.name + "-" + file + ".ply");
        all.push_back(j);
        std::cout << j.dump() << std::endl;
        const std::string its = is_linear(v.options.method)
                                    ? "-"
                                    : std::to_string(f.iterations) + (f.converged ? ""
                                                                      : f.stalled ? " (stalled)"
                                                                                  : " (not converged)");
        md << "| " << c.name << " (" << c.mesh.n_vertices() << ") | " << v.label << " | " << fixed(d.setup_seconds(), 3)
           << " | " << fixed(solve_s, 3) << " | " << its << " | " << fixed(dist.edge_length_change_rms_pct, 2) << " | "
           << fixed(dist.edge_length_change_max_pct, 1) << " | " << fixed(dist.normal_change_deg_mean, 2) << " | "
           << fixed(dist.dihedral_change_deg_mean, 3) << " | " << fixed(dist.area_change_pct, 2) << " | "
           << (herr == 0 ? std::string("0") : fixed(herr, 6)) << " | " << radius << " | " << shear << " |\n";
      }
    }
    std::ofstream(out + "/results.json") << all.dump(1) << "\n";
    std::ofstream(out + "/table.md") << md.str();
    std::cerr << md.str();
    std::cerr << "deform-table: wrote " << out << "/table.md, results.json and the coloured PLY results\n";
  } catch (const std::exception& e) {
    std::cerr << "deform-table: internal error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
