// Model tab > Simplification: the multilevel simplification of §2.4 (p-Laplacian clustering +
// quadric decimation, fires/geometry/simplify), with the parameters of the simplify CLI.
#include <imgui.h>

#include <cstdio>

#include "app.hpp"
#include "fires/geometry/curvature.hpp"
#include "fires/geometry/simplify/multilevel_simplification.hpp"
#include "fires/geometry/simplify/p_laplacian_flow.hpp"
#include "panel.hpp"
#include "widgets.hpp"

namespace fires::meshviz {
namespace {

using namespace fires::geometry;

std::vector<double> curvature_of(const TriMesh& mesh) {
  const Eigen::VectorXd h = mean_curvature(mesh);  // H = k1 + k2 (eq. 1.28)
  return std::vector<double>(h.data(), h.data() + h.size());
}

const std::vector<std::string> kClustering = {"guide (edge length only)", "surface (along flat directions)",
                                              "move (literal)"};

class SimplificationPanel : public Panel {
 public:
  void draw(App& app) override {
    ui::slider_double("Percentage", &percentage_, 1, 99, "%.0f %%",
                      "PER: percent of the original edges to remove, split over the levels by eq. 2.99.");
    ui::slider_int("Levels", &levels_, 1, 6, "nlev: clustering + decimation rounds (the simplify CLI's --iterations).");
    ui::checkbox("Clustering flow", &smoothing_, "Run the p-Laplacian clustering flow before each decimation.");
    ImGui::BeginDisabled(!smoothing_);
    ui::slider_double("p", &flow_.p, 0.05, 2.0, "%.2f", "Exponent of the p-Laplacian (p < 1 gathers vertices).");
    ui::slider_double("lambda", &flow_.lambda, 0.0, 5.0, "%.2f", "Fidelity of the flow (eq. 2.97/2.98).");
    ui::slider_int("Flow steps", &flow_.steps, 0, 20, "Implicit time steps of the clustering flow.");
    ui::checkbox("Adaptive fidelity", &flow_.adaptive, "Lambda scaled by sqrt(|H| + eps) per vertex (eq. 2.98).");
    if (ui::combo("Clustering use", &clustering_, kClustering,
                  "How the clustered positions enter the decimation (multilevel_simplification.hpp)."))
      app.refresh_operator();
    ImGui::EndDisabled();
    ui::checkbox("Keep curvature", &keep_curvature_, "Compute H on the original mesh and carry it through collapses.");
    ui::checkbox("Optimal placement", &decimate_.optimal_placement,
                 "Place a collapsed vertex at the quadric minimiser (off: best of the end points and the midpoint).");
    ImGui::TextUnformatted("Shape-factor exponents (eq. 2.100)");
    ui::slider_double("garland", &decimate_.exponents.garland, 0, 3, "%.2f", "Exponent of the quadric error.");
    ui::slider_double("length", &decimate_.exponents.length, 0, 3, "%.2f", "Exponent of the edge length.");
    ui::slider_double("curvature", &decimate_.exponents.curvature, 0, 3, "%.2f",
                      "Exponent of the edge's mean-curvature magnitude.");
    ui::slider_double("valence", &decimate_.exponents.valence, 0, 3, "%.2f", "Exponent of the edge valence.");
    ui::slider_double("curvdiff", &decimate_.exponents.curvdiff, 0, 3, "%.2f",
                      "Exponent of the curvature difference of the end points.");
    ImGui::BeginDisabled(!app.has_document() || app.jobs().active());
    if (ui::button("Run simplification", "Simplify the current mesh in the worker thread; Undo restores it.")) run(app);
    ImGui::EndDisabled();
  }

  // The clustering flow's displacement ‖X̃_i − X_i‖: where the p-Laplacian flow moves vertices.
  OperatorSpec current_operator() const override {
    const PLaplacianParams flow = flow_;
    char name[96];
    std::snprintf(name, sizeof name, "p-Laplacian flow displacement (p %.2f, %d steps)", flow.p, flow.steps);
    return {name, [flow](const TriMesh& mesh) -> Eigen::MatrixXd {
              const std::vector<Vec3> moved = p_laplacian_flow(mesh, curvature_of(mesh), flow);
              Eigen::MatrixXd d(mesh.n_vertices(), 3);
              for (auto v : mesh.vertices()) {
                const Vec3 delta = moved[v.idx()] - mesh.point(v);
                d.row(v.idx()) << delta[0], delta[1], delta[2];
              }
              return d;
            }};
  }

 public:
  bool run(App& app) override {
    MultilevelParams params;
    params.percentage = percentage_;
    params.levels = levels_;
    params.smoothing = smoothing_ && flow_.steps > 0;
    params.keep_curvature = keep_curvature_;
    params.clustering = clustering_ == 1   ? ClusteringUse::surface
                        : clustering_ == 2 ? ClusteringUse::move
                                           : ClusteringUse::guide;
    params.flow = flow_;
    params.decimate = decimate_;
    char label[96];
    std::snprintf(label, sizeof label, "simplification %.0f %% in %d levels", percentage_, levels_);
    Log* log = &app.log();
    const int levels = levels_;
    return app.run_mesh_job(
        label,
        [params, log, levels](const TriMesh& input, JobProgress& p) mutable {
          TriMesh mesh = input;
          params.progress = [&p, levels](const std::string& stage, int level, double f) {
            p.update((level + f) / levels, "level " + std::to_string(level + 1) + " " + stage);
          };
          const MultilevelResult r = simplify_multilevel(mesh, params, curvature_of);
          log->info("simplification: " + std::to_string(r.edges_in) + " -> " + std::to_string(mesh.n_edges()) +
                    " edges (target " + std::to_string(r.target_edges) + ")" +
                    (r.reached_target ? "" : ": stopped early, no legal collapse left"));
          return mesh;
        },
        false);
  }

 private:
  double percentage_ = 50;
  int levels_ = 2;
  bool smoothing_ = true, keep_curvature_ = false;
  int clustering_ = 0;
  PLaplacianParams flow_;
  DecimationParams decimate_;
};

}  // namespace

MESHVIZ_PANEL(SimplificationPanel, "Simplification", 20);

}  // namespace fires::meshviz
