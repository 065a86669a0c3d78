// fires-reconstruct — reconstructs the surface of a curve network (thesis §6): an ISS session file
// or a network OBJ (a coarse control mesh with one polyline per edge). See tools/reconstruct/README.md.
// Only wiring: the algorithms are geometry/'s reconstruction.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <string>

#include "fires/geometry/iss/session.hpp"
#include "fires/geometry/mesh_io.hpp"
#include "fires/geometry/polyline_mesh_io.hpp"
#include "fires/geometry/reconstruction/export.hpp"
#include "fires/geometry/reconstruction/reconstruct.hpp"

using namespace fires::geometry;

namespace {

std::string lower_extension(const std::string& path) {
  const auto dot = path.find_last_of('.');
  std::string ext = dot == std::string::npos ? "" : path.substr(dot);
  for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

PolylineMesh load_network(const std::string& input) {
  const std::string ext = lower_extension(input);
  if (ext == ".json") return iss::IssSession::load(input).network();
  if (ext == ".obj") return read_network_obj(input);
  throw MeshInputError(input + ": unknown input kind '" + ext +
                       "' (a session file .json or a network .obj with faces and polylines).");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "fires-reconstruct: the surface of a curve network (thesis §6, FIRES V1 and V2).\n"
      "INPUT is an ISS session file (.json) or a network OBJ (.obj: 'f' faces over the network\n"
      "vertices and one 'l' polyline per face side, group sharp_curves = sharp; README.md)."};
  app.set_version_flag("--version", "fires-reconstruct 1");
  std::string input, out, control_out, curves_out, method_name = "v2", subdivision_text = "cc-interp";
  int steps = 2, basic_steps = -1, split_levels = 3;
  bool json = false;
  ReconstructionOptions options;
  SurfaceDiffusionOptions& d = options.diffusion;
  app.add_option("INPUT", input, "session .json or network .obj")->required();
  app.add_option("--out", out, "surface file (.obj, .ply with mean curvature as quality, .off)")->required();
  app.add_option("--method", method_name, "v1 (Coons patches) or v2 (surface diffusion)")
      ->check(CLI::IsMember({"v1", "v2"}))
      ->capture_default_str();
  app.add_option("--subdivision", subdivision_text, "cc | cc-interp | nuliss | nulissmod | hybrid:K+M")
      ->capture_default_str();
  app.add_option("--steps", steps, "subdivision steps (not for hybrid:K+M)")
      ->check(CLI::Range(0, 6))
      ->capture_default_str();
  app.add_option("--basic-steps", basic_steps, "V1 basic refinement steps S (-1: 2, or 3 for dense curves)")
      ->check(CLI::Range(-1, 5))
      ->capture_default_str();
  app.add_option("--split-levels", split_levels, "V2 generalized Catmull-Clark splits (3: 16n quads per n-gon)")
      ->check(CLI::Range(1, 5))
      ->capture_default_str();
  app.add_option("--lambda", d.lambda, "V2 fidelity lambda (unit-diagonal network)")->capture_default_str();
  app.add_option("--sigma", d.sigma, "V2 sharpness similarity sigma (eq. 6.5)")->capture_default_str();
  app.add_option("--tau", d.tau, "V2 STEP 1 time step")->capture_default_str();
  app.add_option("--n-max", d.n_max, "V2 STEP 1 steps per iteration")->check(CLI::Range(0, 100))->capture_default_str();
  app.add_option("--iterations", d.outer_iterations, "V2 outer iterations")
      ->check(CLI::Range(0, 100))
      ->capture_default_str();
  app.add_flag("--hard-constraints", d.hard_constraints, "V2: the drawn curves' vertices are fixed exactly");
  app.add_flag("--v2-triquadrify", options.v2_triquadrify, "V2: triquadrify n-gons first (straight new polylines)");
  bool exact_curvature = false;
  app.add_flag("--exact-curvature", exact_curvature,
               "evaluate the mean curvature on the final surface (default: the Refined Mesh's, refined with it)");
  app.add_option("--control-mesh", control_out, "also write the Refined Mesh as OBJ with OpenSubdiv crease tags");
  app.add_option("--curves", curves_out, "also write the curve network as OBJ polylines");
  app.add_flag("--json", json, "print one JSON summary as the last stdout line");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    std::cerr << "fires-reconstruct: " << e.what() << " (see --help)\n";
    return 2;
  }
  try {
    options.method = parse_reconstruction_method(method_name);
    options.subdivision = parse_subdivision(subdivision_text, steps);
    options.basic_refinement_steps = basic_steps;
    options.split_levels = split_levels;
    if (exact_curvature) options.curvature = CurvatureSource::Surface;
  } catch (const std::invalid_argument& e) {
    std::cerr << "fires-reconstruct: " << e.what() << ".\n";
    return 2;
  }
  const std::string out_ext = lower_extension(out);
  if (out_ext != ".obj" && out_ext != ".ply" && out_ext != ".off") {
    std::cerr << "fires-reconstruct: " << out << ": unsupported surface format '" << out_ext
              << "' (use .obj, .ply or .off).\n";
    return 2;
  }
  try {
    const auto t0 = std::chrono::steady_clock::now();
    const PolylineMesh network = load_network(input);
    check_network(network);
    std::cerr << "fires-reconstruct: " << input << ": " << network.n_faces() << " faces, " << network.n_edges()
              << " curves; " << to_string(options.method) << " + " << to_string(options.subdivision) << "\n";
    const Reconstruction r = reconstruct(network, options);
    const CurveDistance curves = curve_distance(network, r.surface);
    const SurfaceTopology topology = surface_topology(r.surface);
    write_surface(r.surface, out, r.mean_curvature);
    if (!control_out.empty()) write_control_mesh_obj(to_control_mesh(r.refined), control_out);
    if (!curves_out.empty()) write_polyline_mesh_obj(network, curves_out);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::cerr << "fires-reconstruct: " << out << ": " << r.surface.num_vertices() << " vertices, "
              << r.surface.num_faces() << " faces in " << r.stats.seconds << " s (curves within " << curves.max
              << ")\n";
    if (json) {
      nlohmann::json j = {{"vertices", r.surface.num_vertices()},
                          {"faces", r.surface.num_faces()},
                          {"method", to_string(options.method)},
                          {"subdivision", to_string(options.subdivision)},
                          {"seconds", r.stats.seconds},
                          {"seconds_total", seconds},
                          {"max_curve_distance", curves.max},
                          {"mean_curve_distance", curves.mean},
                          {"manifold", topology.manifold},
                          {"genus", topology.genus},
                          {"boundary_loops", topology.boundary_loops},
                          {"base_faces", r.stats.base_faces},
                          {"refined_faces", r.stats.refined_faces}};
      if (options.method == ReconstructionMethod::V2) {
        j["constraint_residual"] = r.stats.diffusion.max_constraint_residual;
        j["outer_iterations"] = r.stats.diffusion.outer_iterations;
      } else {
        j["basic_refinement_steps"] = r.stats.basic_refinement_steps;
      }
      std::cout << j.dump() << std::endl;
    }
  } catch (const iss::SessionError& e) {
    std::cerr << "fires-reconstruct: " << e.what() << "\n";
    return 2;
  } catch (const MeshInputError& e) {
    std::cerr << "fires-reconstruct: " << e.what() << "\n";
    return 2;
  } catch (const PolylineMeshFormatError& e) {
    std::cerr << "fires-reconstruct: " << e.what() << "\n";
    return 2;
  } catch (const std::invalid_argument& e) {
    std::cerr << "fires-reconstruct: " << e.what() << ".\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "fires-reconstruct: internal failure: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
