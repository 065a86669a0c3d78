// meshproc smooth: smooth by MCF, BLF, AMCF, TVF, SDF or NL-SDF (§2.1).
#include "common.hpp"

#include <cmath>
#include <optional>
#include <sstream>
#include <string>

#include "fires/geometry/curvature_map.hpp"
#include "fires/geometry/mesh_measures.hpp"
#include "fires/geometry/metrics.hpp"
#include "fires/geometry/noise.hpp"
#include "fires/geometry/smoothing/amcf.hpp"
#include "fires/geometry/smoothing/blf.hpp"
#include "fires/geometry/smoothing/mcf.hpp"
#include "fires/geometry/smoothing/nlsdf.hpp"
#include "fires/geometry/smoothing/tvf.hpp"
#include "fires/geometry/solvers.hpp"

namespace fires::meshproc {
namespace {
using namespace fires::geometry;

int cmd_smooth(int argc, char** argv) {
  CLI::App app{
      "Smooth a mesh by one of the flows of §2.1. Without options the parameters come from the mesh (tau by eq. 1.45) "
      "and the thesis (lambda 0.5), except NL-SDF's default rule (--weights guided: similarity from a Taubin-smoothed "
      "guide's normals, the uniform Laplacian, tau 0.15); --weights thesis is eq. 2.30 with the thesis's defaults."};
  app.name("meshproc smooth");
  std::string in, out, method, normalization_name = "identity", solver_name = "auto", weights_name = "guided";
  std::optional<int> iterations;
  std::optional<std::string> laplacian_name, tau_text;
  std::optional<double> sigma;
  double lambda = 0.5, threshold = 0;
  bool repair = false, as_json = false, binary = false, scalar = false, no_volume = false, free_boundary = false,
       update_laplacian = false, update_weights = false, isotropic = false;
  app.add_option("IN", in, "input mesh")->required();
  app.add_option("OUT", out, "output mesh")->required();
  app.add_option("--method", method, "mcf | mcf-explicit | blf | amcf | tvf | sdf | nlsdf")->required();
  app.add_option("--iterations", iterations, "time steps (default 10; tvf: 300 dual iterations)");
  app.add_option("--tau", tau_text,
                 "time step, or 'auto' (eq. 1.45; explicit MCF: eq. 1.44 and the stability limit); default auto, "
                 "nlsdf with guided weights 0.15");
  app.add_option(
      "--weights", weights_name,
      "NL-SDF: similarity weights, guided (default: normals of a Taubin-smoothed guide) | thesis (eq. 2.30)");
  app.add_option("--sigma", sigma,
                 "NL-SDF: sigma of the weights (default: guided 0.0437 = 2(1 - cos 12 deg), thesis 0.6)");
  app.add_option("--lambda", lambda, "SDF/NL-SDF: fidelity of step 2 (default 0.5)");
  app.add_option("--threshold", threshold,
                 "AMCF: curvature threshold v in units of 1/mean edge length (default: from the mesh)");
  app.add_option("--laplacian", laplacian_name,
                 "cotan | uniform | scaled | meanvalue (default cotan; nlsdf with guided weights: uniform)");
  app.add_option("--normalization", normalization_name, "identity (D = I, default) | unit (rows sum to 1) | geometric");
  app.add_option("--solver", solver_name, "auto | ldlt | cholmod | pcg | cg | bicgstab | lu");
  app.add_flag("--scalar", scalar, "SDF/NL-SDF: diffuse the scalar mean curvature (normal-only noise)");
  app.add_flag("--no-volume-constraint", no_volume, "SDF/NL-SDF: do not hold the enclosed volume");
  app.add_flag("--free-boundary", free_boundary, "let boundary vertices move (default: fixed)");
  app.add_flag("--update-laplacian", update_laplacian, "MCF/BLF: re-assemble L every step");
  app.add_flag("--update-weights", update_weights, "NL-SDF: recompute the similarity weights every step");
  app.add_flag("--isotropic", isotropic, "AMCF: the isotropic variant (eq. 2.11)");
  app.add_flag("--repair", repair, "repair the input instead of refusing it");
  app.add_flag("--binary", binary, "binary PLY/STL output");
  app.add_flag("--json", as_json, "print one JSON object as the last line");
  parse(app, argc, argv);

  static const char* methods[] = {"mcf", "mcf-explicit", "blf", "amcf", "tvf", "sdf", "nlsdf"};
  if (std::find_if(std::begin(methods), std::end(methods), [&](const char* m) { return method == m; }) ==
      std::end(methods)) {
    throw UsageError("unknown --method '" + method + "' (use mcf, mcf-explicit, blf, amcf, tvf, sdf or nlsdf).");
  }
  double tau = 0;  // 0: 'auto'
  if (tau_text && *tau_text != "auto") {
    char* end = nullptr;
    tau = std::strtod(tau_text->c_str(), &end);
    if (end == tau_text->c_str() || *end != '\0' || !(tau > 0) || !std::isfinite(tau))
      throw UsageError("--tau must be a positive number or 'auto'.");
  }
  if (iterations && *iterations < 1) throw UsageError("--iterations must be at least 1.");
  if (sigma && !(*sigma > 0 && std::isfinite(*sigma))) throw UsageError("--sigma must be a positive number.");
  NlsdfSimilarity similarity;
  try {
    similarity = parse_nlsdf_similarity(weights_name);
  } catch (const std::invalid_argument& e) {
    throw UsageError("--weights: " + std::string(e.what()) + ".");
  }
  if (update_weights && similarity != NlsdfSimilarity::Thesis)
    throw UsageError("--update-weights re-computes the thesis's curvature weights: add --weights thesis.");
  const double sigma_used = sigma.value_or(default_sigma(similarity));
  if (!(lambda >= 0)) throw UsageError("--lambda must be non-negative.");
  if (!(threshold >= 0)) throw UsageError("--threshold must be non-negative.");
  LaplacianWeights weights;
  SolverKind solver;
  try {
    // Without --laplacian: cotangent, except NL-SDF's guided rule, which uses the uniform one.
    NlsdfOptions defaults;
    defaults.nonlocal = method == "nlsdf";
    defaults.similarity = similarity;
    weights = laplacian_name ? parse_laplacian_weights(*laplacian_name) : default_laplacian(defaults);
    solver = parse_solver_kind(solver_name);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string(e.what()) + ".");
  }
  if (solver == SolverKind::Cholmod && !cholmod_available())
    throw UsageError("--solver cholmod: this build has no CHOLMOD.");
  LaplacianNormalization normalization;
  if (normalization_name == "identity")
    normalization = LaplacianNormalization::Identity;
  else if (normalization_name == "unit")
    normalization = LaplacianNormalization::Unit;
  else if (normalization_name == "geometric")
    normalization = LaplacianNormalization::Geometric;
  else
    throw UsageError("unknown --normalization '" + normalization_name + "' (use identity, unit or geometric).");
  if ((method == "amcf" || method == "tvf") && weights != LaplacianWeights::Cotangent) {
    throw UsageError(
        "--method " + method +
        " discretises its operator by linear finite elements, whose Laplacian is the cotangent one; drop --laplacian.");
  }
  require_output_path(out);

  json j = {{"file", in}, {"output", out}, {"method", method}};
  Clock clock;
  LoadedTriMesh m = load(in, repair, &j);
  const double load_s = clock.seconds();
  const TriMesh input = m.mesh;
  Progress progress("smooth " + method);
  const bool fix_boundary = !free_boundary;
  SolverOptions so{solver};
  SmoothingReport rep;
  // The options MCF and BLF share: the same flags mean the same for both.
  const auto laplacian_flow = [&](auto& o) {
    o.iterations = iterations.value_or(10);
    o.tau = tau;
    o.weights = weights;
    o.normalization = normalization;
    o.update_laplacian = update_laplacian;
    o.fix_boundary = fix_boundary;
    o.solver = so;
    o.progress = std::ref(progress);
  };
  if (method == "mcf" || method == "mcf-explicit") {
    McfOptions o;
    laplacian_flow(o);
    o.explicit_scheme = method == "mcf-explicit";
    rep = mean_curvature_flow(m.mesh, o);
  } else if (method == "blf") {
    BlfOptions o;
    laplacian_flow(o);
    rep = bilaplacian_flow(m.mesh, o);
  } else if (method == "amcf") {
    AmcfOptions o;
    o.iterations = iterations.value_or(10);
    o.tau = tau;
    o.threshold = threshold;
    o.anisotropic = !isotropic;
    o.fix_boundary = fix_boundary;
    o.solver = so;
    o.progress = std::ref(progress);
    rep = anisotropic_mean_curvature_flow(m.mesh, o);
  } else if (method == "tvf") {
    TvfOptions o;
    o.iterations = iterations.value_or(300);
    o.tau = tau;
    o.fix_boundary = fix_boundary;
    o.progress = std::ref(progress);
    rep = total_variation_flow(m.mesh, o);
  } else {
    NlsdfOptions o;
    o.iterations = iterations.value_or(10);
    if (tau_text) o.tau = tau;  // unset: the rule's default (guided 0.15, otherwise eq. 1.45)
    o.similarity = similarity;
    o.sigma = sigma_used;
    o.lambda = lambda;
    o.nonlocal = method == "nlsdf";
    o.scalar = scalar;
    o.update_weights = update_weights;
    o.preserve_volume = !no_volume;
    o.fix_boundary = fix_boundary;
    o.weights = weights;
    o.normalization = normalization;
    o.step1_solver = so;
    o.step2_solver = so;
    o.progress = std::ref(progress);
    rep = nonlocal_surface_diffusion_flow(m.mesh, o);
  }
  progress.note("writing " + out);
  Clock write_clock;
  write_mesh(m.mesh, out, {.binary = binary});
  const double write_s = write_clock.seconds();
  const bool closed = m.result.closed();
  const double dv = closed ? volume_change_percent(input, m.mesh) : std::nan("");
  j.update({{"vertices", m.mesh.n_vertices()},
            {"faces", m.mesh.n_faces()},
            {"iterations", rep.iterations},
            {"tau", rep.tau},
            {"tau_auto", rep.tau_auto},
            {"laplacian", to_string(weights)},
            {"normalization", normalization_name},
            {"solver", to_string(rep.solver)},
            {"max_solver_iterations", rep.max_solver_iterations},
            {"flow_seconds", rep.seconds},
            {"load_seconds", load_s},
            {"write_seconds", write_s},
            {"total_seconds", clock.seconds()},
            {"volume_change_pct", closed ? json(dv) : json(nullptr)},
            {"notes", rep.notes}});
  if (method == "sdf") j.update({{"lambda", lambda}});
  if (method == "nlsdf") j.update({{"weights", to_string(similarity)}, {"sigma", sigma_used}, {"lambda", lambda}});
  std::ostringstream h;
  h << method << ": " << rep.iterations << " iterations, tau " << rep.tau << (rep.tau_auto ? " (auto)" : "") << ", "
    << rep.seconds << " s";
  if (closed) h << ", volume change " << dv << " %";
  h << "; written to " << out << "\n";
  for (const auto& n : rep.notes) h << "  " << n << "\n";
  finish(as_json, j, h.str());
  return 0;
}

}  // namespace

MESHPROC_COMMAND("smooth", "smooth by MCF, BLF, AMCF, TVF, SDF or NL-SDF (§2.1)", cmd_smooth, 40);

}  // namespace fires::meshproc
