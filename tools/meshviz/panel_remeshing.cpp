#include "panel_remeshing.hpp"

#include <imgui.h>

#include <cstdio>
#include <stdexcept>

#include "app.hpp"
#include "fires/geometry/mesh_measures.hpp"
#include "fires/geometry/remesh/remesh_metrics.hpp"
#include "widgets.hpp"

namespace fires::meshviz {

using namespace fires::geometry;

namespace {

const std::vector<std::string> kMethods = {"adaptive (STEP 0 + AR)", "uniform (STEP 0 + LF)", "AR only", "LF only"};
const std::vector<std::string> kSizes = {"default error", "edge length", "vertices", "error"};
const std::vector<std::string> kDiffusivity = {"printed (eq. 2.41)", "rational 1/(1+(s/a)^2)"};

RemeshMethod method_of(int i) {
  switch (i) {
    case 1: return RemeshMethod::Uniform;
    case 2: return RemeshMethod::AR;
    case 3: return RemeshMethod::LF;
    default: return RemeshMethod::Adaptive;
  }
}
int index_of(RemeshMethod m) {
  switch (m) {
    case RemeshMethod::Uniform: return 1;
    case RemeshMethod::AR: return 2;
    case RemeshMethod::LF: return 3;
    default: return 0;
  }
}

// The job's progress: remesh() reports "features and sizing", then each iteration, then "quality
// pass". After Cancel the bar stays where it was: the remesher stops at its next pass boundary.
void report_progress(JobProgress& p, const std::string& stage, int done, int total) {
  if (p.cancelled()) return;
  double f = 0.02;
  std::string text = stage;
  if (stage == "quality pass") {
    f = 0.92;
  } else if (stage != "features and sizing") {
    f = 0.05 + 0.85 * static_cast<double>(done) / std::max(1, total);
    text = stage + " iteration " + std::to_string(done) + "/" + std::to_string(total);
  }
  try {
    p.update(f, text);
  } catch (const JobCancelled&) {
    // Cancel came between the test above and the update: the next pass boundary stops the run.
  }
}

}  // namespace

RemeshOptions RemeshingPanel::options_for(double mean_edge) const {
  RemeshOptions o = settings.options;
  o.edge_length = 0;
  o.vertices = 0;
  o.error = 0;
  o.pin_tolerance_fraction = settings.pin ? settings.pin_fraction : -1.0;
  o.progress = nullptr;
  o.observer = nullptr;
  o.cancel = nullptr;
  // AR and LF keep the connectivity: the size controls (disabled for them) do not apply.
  if (o.method == RemeshMethod::AR || o.method == RemeshMethod::LF) return o;
  switch (settings.size) {
    case Size::EdgeLength:
      o.edge_length = settings.edge_length > 0 ? settings.edge_length : mean_edge;
      if (!(o.edge_length > 0)) throw std::invalid_argument("Remeshing: the edge length must be positive.");
      break;
    case Size::Vertices:
      if (settings.vertices < 4) throw std::invalid_argument("Remeshing: ask for at least 4 vertices.");
      o.vertices = static_cast<std::size_t>(settings.vertices);
      break;
    case Size::Error:
      if (!(settings.error > 0)) throw std::invalid_argument("Remeshing: the error bound must be positive.");
      o.error = settings.error;
      break;
    case Size::Default: break;
  }
  return o;
}

void RemeshingPanel::draw(App& app) {
  RemeshOptions& o = settings.options;
  int method = index_of(o.method);
  if (ui::combo("Method", &method, kMethods,
                "adaptive: split/collapse/flip towards a curvature-driven edge length, then AR (the default of "
                "meshproc remesh); uniform: a constant length, then LF; AR/LF: the regularization alone."))
    o.method = method_of(method);
  const bool connectivity = o.method == RemeshMethod::Adaptive || o.method == RemeshMethod::Uniform;
  ui::slider_int("Iterations", &o.iterations, 0, 50,
                 "Iterations (0: 10 for adaptive/uniform, 20 for AR/LF); the run stops earlier once nothing changes.");
  ImGui::BeginDisabled(!connectivity);
  int size = static_cast<int>(settings.size);
  if (ui::combo("Size", &size, kSizes,
                "How fine: the default error (a fraction of the diagonal), a target edge length, a vertex budget, "
                "or the approximation error bound in mesh units."))
    settings.size = static_cast<Size>(size);
  if (settings.size == Size::Default)
    ui::slider_double("Error / diagonal", &o.error_fraction, 1e-4, 1e-2, "%.5f",
                      "The default approximation bound as a fraction of the bounding-box diagonal.", true);
  else if (settings.size == Size::EdgeLength)
    ui::input_double("Edge length", &settings.edge_length, "%.6g",
                     "Target edge length in mesh units (0: the mesh's mean edge length). Adaptive: as many vertices "
                     "as a uniform mesh of this length, placed by curvature.");
  else if (settings.size == Size::Vertices)
    ui::slider_int("Vertices", &settings.vertices, 100, 200000, "The vertex budget (predicted from the sizing field).");
  else
    ui::input_double("Error", &settings.error, "%.6g",
                     "Approximation bound in mesh units: the edge length follows it and the curvature.");
  ui::slider_double("Gradation", &o.gradation, 0.05, 1.0, "%.2f",
                    "How fast the target edge length may grow from vertex to vertex (sizing.hpp).");
  ui::slider_double("Flip limit", &o.flip_normal_deg, 5, 90, "%.0f deg",
                    "Largest angle between the two face normals at an edge that a valence flip may change.");
  ui::checkbox("Quality pass", &o.quality_pass,
               "After the iterations: flips, collapses and moves that raise the smallest angle of bad faces.");
  ImGui::BeginDisabled(!o.quality_pass);
  ui::slider_double("Quality angle", &o.quality_angle_deg, 10, 40, "%.0f deg",
                    "Faces with an angle below this are improved by the quality pass.");
  ImGui::EndDisabled();
  ImGui::EndDisabled();
  ui::slider_double("Feature angle", &o.feature_angle_deg, 5, 180, "%.0f deg",
                    "Dihedral angle above which an edge is sharp: sharp edges are kept, their corners never move.");
  ui::checkbox("Pin feature vertices", &settings.pin,
               "Also fix the polyline vertices a Douglas-Peucker simplification keeps, so output feature edges stay "
               "within the tolerance of the input's (costs vertices).");
  ImGui::BeginDisabled(!settings.pin);
  ui::slider_double("Pin tolerance", &settings.pin_fraction, 1e-7, 1e-2, "%.1e",
                    "Douglas-Peucker tolerance as a fraction of the diagonal.", true);
  ImGui::EndDisabled();
  ImGui::TextUnformatted("Regularization (eqs. 2.37-2.48)");
  ui::slider_int("n_MAX steps", &o.regularization.steps, 1, 10, "Explicit steps per iteration (eq. 2.48).");
  if (ui::slider_double("lambda1", &o.regularization.lambda1, 0, 1, "%.2f",
                        "Weight of the area gap in eq. 2.44; lambda2 = 1 - lambda1 weighs the edge length."))
    o.regularization.lambda2 = 1.0 - o.regularization.lambda1;
  int diffusivity = o.regularization.diffusivity == Diffusivity::Printed ? 0 : 1;
  if (ui::combo("Diffusivity", &diffusivity, kDiffusivity,
                "g(s) of eq. 2.41 (AR): as printed or the rational reading (docs/thesis-readings.md)."))
    o.regularization.diffusivity = diffusivity == 0 ? Diffusivity::Printed : Diffusivity::Rational;
  ImGui::BeginDisabled(!app.has_document() || app.jobs().active());
  if (ui::button("Run remeshing",
                 "Remesh the current mesh in the worker thread; Cancel stops it at the next pass; "
                 "Undo restores the mesh."))
    run(app);
  ImGui::EndDisabled();
}

bool RemeshingPanel::run(App& app) {
  if (!app.state()) {
    app.log().error("Remeshing: open a mesh first.");
    return false;
  }
  RemeshOptions options;
  try {
    options = options_for(edge_lengths(app.state()->mesh()).mean);
  } catch (const std::invalid_argument& e) {
    app.log().error(e.what());
    return false;
  }
  const bool keeps_connectivity = options.method == RemeshMethod::AR || options.method == RemeshMethod::LF;
  const std::string name = std::string("remesh ") + to_string(options.method);
  Log* log = &app.log();
  return app.run_mesh_job(
      name,
      [options, log](const TriMesh& input, JobProgress& p) mutable {
        TriMesh mesh = input;
        options.progress = [&p](const std::string& stage, int done, int total) {
          report_progress(p, stage, done, total);
        };
        options.cancel = [&p] { return p.cancelled(); };
        const RemeshReport rep = remesh(mesh, options);
        char line[200];
        if (rep.cancelled) {
          std::snprintf(line, sizeof line,
                        "remesh %s: cancelled at a pass boundary after iteration %d (the mesh was valid there); "
                        "the result is dropped",
                        to_string(rep.method), rep.iterations);
          log->info(line);
          return mesh;  // run_mesh_job sees the cancel and keeps the document's mesh
        }
        const MeshQuality q = mesh_quality(mesh, options.feature_angle_deg);
        std::snprintf(line, sizeof line,
                      "remesh %s: %zu -> %zu vertices in %d iterations (%s), %.2f s; min angle %.1f deg, "
                      "%.2f %% < 30 deg, valence 6 %.1f %%",
                      to_string(rep.method), input.n_vertices(), mesh.n_vertices(), rep.iterations, rep.stop.c_str(),
                      rep.seconds, q.min_angle_deg, q.below_30_pct, q.valence6_pct);
        log->info(line);
        return mesh;
      },
      keeps_connectivity);
}

MESHVIZ_PANEL(RemeshingPanel, "Remeshing", 15);

}  // namespace fires::meshviz
