// meshproc remesh: adaptive remeshing (§2.2): STEP 0 + AR, STEP 0 + LF, or AR / LF alone.
#include "common.hpp"

#include <cmath>
#include <optional>
#include <sstream>
#include <string>

#include "fires/geometry/mesh_measures.hpp"
#include "fires/geometry/remesh/remesh.hpp"
#include "fires/geometry/remesh/remesh_metrics.hpp"
#include "fires/geometry/solvers.hpp"

namespace fires::meshproc {
namespace {
using namespace fires::geometry;

int cmd_remesh(int argc, char** argv) {
  CLI::App app{
      "Remesh IN into OUT (thesis §2.2). adaptive (default): split/collapse/flip towards a target edge length that "
      "follows the curvature within the approximation bound, then the adaptive regularization AR; uniform: a constant "
      "target, then the Laplacian flow LF; ar, lf: the regularizations alone (connectivity unchanged). Vertices are "
      "re-projected onto the input surface; sharp edges (dihedral angle above --feature-angle) and their corners are "
      "kept. Without a size option the approximation bound is 0.001 of the bounding-box diagonal (adaptive) or the "
      "target is the input's mean edge length (uniform). --json adds the quality and Table 2.3 measures (costs extra "
      "time, not counted in 'seconds')."};
  app.name("meshproc remesh");
  std::string in, out, method_name = "adaptive", diffusivity_name = "rational";
  std::optional<int> iterations, steps;
  std::optional<double> edge_length, error, lambda1, feature_tolerance;
  std::optional<long long> vertices;
  double feature_angle = 44.0;
  bool repair = false, as_json = false, binary = false, no_quality = false;
  app.add_option("IN", in, "input mesh")->required();
  app.add_option("OUT", out, "output mesh")->required();
  app.add_option("--method", method_name, "adaptive | uniform | ar | lf (default adaptive)");
  app.add_option("--iterations", iterations, "iterations (default 10 for adaptive/uniform, 20 for ar/lf)");
  auto* el = app.add_option("--edge-length", edge_length,
                            "uniform: the target edge length; adaptive: as many vertices as a uniform mesh of this "
                            "edge length would have, placed by curvature (mesh units)");
  auto* nv = app.add_option("--vertices", vertices, "the number of vertices to aim for");
  auto* er = app.add_option("--error", error,
                            "the approximation bound in mesh units (adaptive; uniform: the constant "
                            "length that meets it at the 95th-percentile curvature)");
  el->excludes(nv)->excludes(er);
  nv->excludes(er);
  app.add_option("--feature-angle", feature_angle, "dihedral angle above which an edge is sharp, degrees (default 44)");
  app.add_option(
      "--feature-tolerance", feature_tolerance,
      "also keep the output's feature edges within this fraction of the bounding-box diagonal of the input's "
      "feature polylines, by pinning the polyline vertices that needs (default: feature vertices slide on "
      "the polylines, feature edges are chords within the approximation bound)");
  app.add_option("--steps", steps, "n_MAX, explicit regularization steps per iteration (default 10)");
  app.add_option("--lambda1", lambda1, "AR: weight of the area gap in eq. 2.44, lambda2 = 1 - lambda1 (default 0.5)");
  app.add_option("--diffusivity", diffusivity_name, "AR: eq. 2.41 as 'printed' or 'rational' (default rational)");
  app.add_flag("--no-quality-pass", no_quality, "skip the final pass on angles below 30 degrees");
  app.add_flag("--repair", repair, "repair the input instead of refusing it");
  app.add_flag("--binary", binary, "binary PLY/STL output");
  app.add_flag("--json", as_json, "print one JSON object as the last line");
  parse(app, argc, argv);

  RemeshOptions o;
  try {
    o.method = parse_remesh_method(method_name);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--method: ") + e.what() + ".");
  }
  const bool connectivity = o.method == RemeshMethod::Adaptive || o.method == RemeshMethod::Uniform;
  if (iterations && *iterations < 1) throw UsageError("--iterations must be at least 1.");
  if (steps && *steps < 1) throw UsageError("--steps must be at least 1.");
  if (edge_length && !(*edge_length > 0 && std::isfinite(*edge_length)))
    throw UsageError("--edge-length must be a positive number.");
  if (vertices && *vertices < 4) throw UsageError("--vertices must be at least 4.");
  if (error && !(*error > 0 && std::isfinite(*error))) throw UsageError("--error must be a positive number.");
  if (!connectivity && (edge_length || vertices || error))
    throw UsageError("--edge-length, --vertices and --error apply to --method adaptive and uniform only.");
  if (!(feature_angle > 0 && feature_angle < 180)) throw UsageError("--feature-angle must lie between 0 and 180.");
  if (lambda1 && !(*lambda1 >= 0 && *lambda1 <= 1)) throw UsageError("--lambda1 must lie in [0, 1].");
  if (feature_tolerance && !(*feature_tolerance >= 0 && *feature_tolerance < 1))
    throw UsageError("--feature-tolerance must lie in [0, 1).");
  if (diffusivity_name != "printed" && diffusivity_name != "rational")
    throw UsageError("--diffusivity must be 'printed' or 'rational'.");
  require_output_path(out);
  if (iterations) o.iterations = *iterations;
  if (steps) o.regularization.steps = *steps;
  if (edge_length) o.edge_length = *edge_length;
  if (vertices) o.vertices = static_cast<std::size_t>(*vertices);
  if (error) o.error = *error;
  if (lambda1) o.regularization.lambda1 = *lambda1, o.regularization.lambda2 = 1.0 - *lambda1;
  o.regularization.diffusivity = diffusivity_name == "printed" ? Diffusivity::Printed : Diffusivity::Rational;
  o.feature_angle_deg = feature_angle;
  if (feature_tolerance) o.pin_tolerance_fraction = *feature_tolerance;
  o.quality_pass = !no_quality;

  json j = {{"file", in}, {"output", out}, {"method", method_name}};
  Clock clock;
  LoadedTriMesh m = load(in, repair, &j);
  const double load_s = clock.seconds();
  const TriMesh input = m.mesh;
  Progress progress("remesh " + method_name);
  std::string last_stage;
  o.progress = [&](const std::string& stage, int done, int total) {
    if (stage != last_stage) progress.note(stage), last_stage = stage;
    progress(done, total);
  };
  const RemeshReport rep = remesh(m.mesh, o);
  progress.note("writing " + out);
  Clock write_clock;
  write_mesh(m.mesh, out, {.binary = binary});
  const double write_s = write_clock.seconds();
  const double seconds = clock.seconds();

  const MeshQuality q = mesh_quality(m.mesh, feature_angle);
  const double diag = bounding_box_diagonal(input);
  j.update({{"vertices", q.vertices},
            {"faces", q.faces},
            {"input_vertices", input.n_vertices()},
            {"input_faces", input.n_faces()},
            {"iterations", rep.iterations},
            {"stop", rep.stop},
            {"error", rep.error},
            {"min_edge_length", rep.min_length},
            {"max_edge_length", rep.max_length},
            {"predicted_vertices", rep.predicted_vertices},
            {"sharp_edges", rep.sharp_edges},
            {"boundary_edges", rep.boundary_edges},
            {"corners", rep.corners},
            {"pinned_vertices", rep.pinned},
            {"reverted_moves", rep.reverted_vertices},
            {"min_angle_deg", q.min_angle_deg},
            {"max_angle_deg", q.max_angle_deg},
            {"angles_below_30_pct", q.below_30_pct},
            {"valence6_pct", q.valence6_pct},
            {"min_angle_outside_narrow_sectors_deg", q.min_angle_outside_sectors_deg},
            {"narrow_sectors", q.narrow_sectors},
            {"bbox_diagonal", diag},
            {"remesh_seconds", rep.seconds},
            {"load_seconds", load_s},
            {"write_seconds", write_s},
            {"seconds", seconds}});
  json history = json::array();
  for (const auto& h : rep.history)
    history.push_back({{"splits", h.splits},
                       {"collapses", h.collapses},
                       {"flips", h.flips},
                       {"vertices", h.vertices},
                       {"area_variance", h.area_variance}});
  j["history"] = history;
  if (as_json) {
    progress.note("measuring");
    Clock metrics_clock;
    const RegularizationMetrics r = regularization_metrics(input, m.mesh);
    const SampledDistance in_out = sampled_distance(input, m.mesh), out_in = sampled_distance(m.mesh, input);
    j.update({{"area_variance", r.area_variance},
              {"area_variance_input", r.area_variance_original},
              {"delta_h_pct", r.delta_h_pct},
              {"delta_var_e_pct", r.delta_var_e_pct},
              {"delta_var_a_pct", r.delta_var_a_pct},
              {"delta_var_h_pct", r.delta_var_h_pct},
              {"mean_distance", r.mean_distance},
              {"mean_distance_diagonal", r.mean_distance_diagonal},
              {"mean_distance_edge", r.mean_distance_edge},
              {"hausdorff_in_out_diagonal", diag > 0 ? in_out.max / diag : 0.0},
              {"hausdorff_out_in_diagonal", diag > 0 ? out_in.max / diag : 0.0},
              {"hausdorff_in_out", in_out.max},
              {"hausdorff_out_in", out_in.max},
              {"metrics_seconds", metrics_clock.seconds()}});
  }
  std::ostringstream h;
  h << method_name << ": " << input.n_vertices() << " -> " << q.vertices << " vertices, " << rep.iterations
    << " iterations (" << rep.stop << "), min angle " << q.min_angle_deg << " deg, valence 6 " << q.valence6_pct
    << " %, " << seconds << " s; written to " << out << "\n";
  finish(as_json, j, h.str());
  return 0;
}

}  // namespace

MESHPROC_COMMAND("remesh", "adaptive remeshing: STEP 0 + AR, uniform + LF, AR or LF alone (§2.2)", cmd_remesh, 45);

}  // namespace fires::meshproc
