// Model tab > Smoothing: the flows of §2.1 (MCF, BLF, AMCF, TVF, SDF, NL-SDF) from
// fires/geometry/smoothing, with their parameters, run in the worker thread.
#include <imgui.h>

#include <cstdio>

#include "app.hpp"
#include "fires/geometry/coordinates.hpp"
#include "fires/geometry/smoothing/amcf.hpp"
#include "fires/geometry/smoothing/blf.hpp"
#include "fires/geometry/smoothing/mcf.hpp"
#include "fires/geometry/smoothing/nlsdf.hpp"
#include "fires/geometry/smoothing/tvf.hpp"
#include "panel.hpp"
#include "widgets.hpp"

namespace fires::meshviz {
namespace {

using namespace fires::geometry;

enum Method { kMcf, kMcfExplicit, kBlf, kAmcf, kTvf, kSdf, kNlsdf };
const std::vector<std::string> kMethods = {
    "MCF (implicit, eq. 2.4)", "MCF (explicit, eq. 2.3)", "BLF (bi-Laplacian)",    "AMCF (anisotropic)",
    "TVF (total variation)",   "SDF (surface diffusion)", "NL-SDF (non-local SDF)"};
const std::vector<std::string> kWeights = {"cotangent", "uniform", "scaled umbrella", "mean value"};

class SmoothingPanel : public Panel {
 public:
  void draw(App& app) override {
    ui::combo("Model", &method_, kMethods,
              "The smoothing flow of thesis section 2.1. Controls a model does not use are disabled.");
    ui::slider_int("Iterations", &iterations_, 1, method_ == kTvf ? 2000 : 100,
                   method_ == kTvf ? "Dual (Chambolle) iterations of the total-variation solve."
                                   : "Time steps of the flow (NL-SDF: n_MAX of step 1).");
    ui::checkbox("Automatic tau", &auto_tau_,
                 "Choose the time step from the mesh: eq. 1.45 (explicit MCF: eq. 1.44 and the stability limit).");
    ImGui::BeginDisabled(auto_tau_);
    ui::input_double("tau", &tau_, "%.6g", "The time step (must be positive).");
    ImGui::EndDisabled();
    const bool laplacian =
        method_ == kMcf || method_ == kMcfExplicit || method_ == kBlf || method_ == kSdf || method_ == kNlsdf;
    ImGui::BeginDisabled(!laplacian);
    if (ui::combo("Laplacian", &weights_, kWeights,
                  "Weights of the Laplace-Beltrami operator (eqs. 1.18-1.22); AMCF and TVF always use the cotangent "
                  "one."))
      app.refresh_operator();
    ImGui::EndDisabled();
    ImGui::BeginDisabled(method_ != kNlsdf);
    ui::slider_double("sigma", &sigma_, 0.05, 2.0, "%.2f", "NL-SDF: width of the similarity weights (eq. 2.30).");
    ImGui::EndDisabled();
    ImGui::BeginDisabled(method_ != kSdf && method_ != kNlsdf);
    ui::slider_double("lambda", &lambda_, 0.0, 2.0, "%.2f", "SDF/NL-SDF: fidelity of step 2 (the thesis: 0.5).");
    ui::checkbox("Scalar H", &scalar_, "SDF/NL-SDF: diffuse the scalar mean curvature (noise along the normal only).");
    ui::checkbox("Keep volume", &volume_, "SDF/NL-SDF: hold the enclosed volume.");
    ImGui::EndDisabled();
    ImGui::BeginDisabled(method_ != kAmcf);
    ui::input_double("threshold", &threshold_, "%.4g",
                     "AMCF: curvature threshold v in units of 1/mean edge length (0: from the mesh).");
    ui::checkbox("Isotropic", &isotropic_, "AMCF: the isotropic variant (eq. 2.11).");
    ImGui::EndDisabled();
    ui::checkbox("Fix boundary", &fix_boundary_, "Keep boundary vertices where they are (Dirichlet constraints).");
    ImGui::BeginDisabled(!app.has_document() || app.jobs().active() || (!auto_tau_ && !(tau_ > 0)));
    if (ui::button("Run smoothing", "Smooth the current mesh in the worker thread; Undo restores it.")) run(app);
    ImGui::EndDisabled();
  }

  OperatorSpec current_operator() const override {
    const LaplacianWeights w = weights();
    const bool squared = method_ == kBlf;
    const std::string name = std::string(squared ? "L(L X)" : "L X") + " (" + kWeights[weights_] + ", geometric D)";
    return {name, [w, squared](const TriMesh& mesh) -> Eigen::MatrixXd {
              const Laplacian L = laplacian(mesh, {w, LaplacianNormalization::Geometric});
              const Eigen::MatrixXd lx = L.apply(vertex_positions(mesh));
              return squared ? L.apply(lx) : lx;
            }};
  }

 private:
  LaplacianWeights weights() const {
    switch (weights_) {
      case 1: return LaplacianWeights::Uniform;
      case 2: return LaplacianWeights::ScaledUmbrella;
      case 3: return LaplacianWeights::MeanValue;
      default: return LaplacianWeights::Cotangent;
    }
  }

 public:
  bool run(App& app) override {
    const int method = method_, iterations = iterations_;
    const double tau = auto_tau_ ? 0 : tau_, sigma = sigma_, lambda = lambda_, threshold = threshold_;
    const bool scalar = scalar_, volume = volume_, isotropic = isotropic_, fix = fix_boundary_;
    const LaplacianWeights w = weights();
    const std::string name = kMethods[method] + ", " + std::to_string(iterations) + " iterations";
    Log* log = &app.log();
    return app.run_mesh_job(
        name,
        [=](const TriMesh& input, JobProgress& p) {
          TriMesh mesh = input;
          ProgressCallback progress = [&p, name](int done, int total) {
            p.update(static_cast<double>(done) / std::max(1, total),
                     std::to_string(done) + "/" + std::to_string(total));
          };
          SmoothingReport rep;
          // What every flow takes from the panel: steps, time step, fixed boundary, progress.
          const auto common = [&](auto& o) {
            o.iterations = iterations;
            o.tau = tau;
            o.fix_boundary = fix;
            o.progress = progress;
          };
          switch (method) {
            case kMcf:
            case kMcfExplicit: {
              McfOptions o;
              common(o);
              o.explicit_scheme = method == kMcfExplicit;
              o.weights = w;
              rep = mean_curvature_flow(mesh, o);
              break;
            }
            case kBlf: {
              BlfOptions o;
              common(o);
              o.weights = w;
              rep = bilaplacian_flow(mesh, o);
              break;
            }
            case kAmcf: {
              AmcfOptions o;
              common(o);
              o.threshold = threshold;
              o.anisotropic = !isotropic;
              rep = anisotropic_mean_curvature_flow(mesh, o);
              break;
            }
            case kTvf: {
              TvfOptions o;
              common(o);
              rep = total_variation_flow(mesh, o);
              break;
            }
            default: {
              NlsdfOptions o;
              common(o);
              o.sigma = sigma;
              o.lambda = lambda;
              o.nonlocal = method == kNlsdf;
              o.scalar = scalar;
              o.preserve_volume = volume;
              o.weights = w;
              rep = nonlocal_surface_diffusion_flow(mesh, o);
              break;
            }
          }
          char line[160];
          std::snprintf(line, sizeof line, "%s: tau %.6g%s, %.2f s", rep.method.c_str(), rep.tau,
                        rep.tau_auto ? " (automatic)" : "", rep.seconds);
          log->info(line);
          for (const auto& n : rep.notes) log->info("  " + n);
          return mesh;
        },
        true);
  }

 private:
  int method_ = kNlsdf;
  int iterations_ = 10;
  bool auto_tau_ = true;
  double tau_ = 0.1;
  int weights_ = 0;
  double sigma_ = 0.6, lambda_ = 0.5, threshold_ = 0;
  bool scalar_ = false, volume_ = true, isotropic_ = false, fix_boundary_ = true;
};

}  // namespace

MESHVIZ_PANEL(SmoothingPanel, "Smoothing", 10);

}  // namespace fires::meshviz
