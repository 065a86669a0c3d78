// remesh-table — Table 2.3 of the thesis (§2.2.3): AR against LF, regularization only (fixed
// connectivity, no STEP 0, no re-projection, as the thesis measured it), on fandisk and igea.
//
//   remesh-table [--meshes DIR] [--out DIR] [--iterations N] [--no-sweep]
//
// Rows: AR with the library's defaults (the row the goal is judged on), LF, AR with eq. 2.41 as
// printed and with the rational reading for several normalisations of H (the quantile q of |H|
// that is "one", q = 1 as printed), AR with the umbrella weights (the remesher's choice), and a
// λ1 sweep of eq. 2.44 (λ2 = 1 − λ1). Prints a Markdown
// table (also OUT/table.md) and writes every record to OUT/results.json; the last line says
// whether the goal holds (AR better than LF on ΔH and d̄h on both meshes, and our AR/LF ratios of
// ΔH and d̄h at least as good as the thesis's). Exit 0 when it ran (whatever the goal says), 2 on
// bad usage or missing meshes.
#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "fires/geometry/mesh_measures.hpp"
#include "fires/geometry/mesh_validation.hpp"
#include "fires/geometry/remesh/regularization.hpp"
#include "fires/geometry/remesh/remesh_metrics.hpp"

namespace fs = std::filesystem;
using namespace fires::geometry;
using json = nlohmann::json;

namespace {

struct Thesis {
  double dh, dve, dva, dvh, mean_distance;
};

// The normalisation of H chosen by this table (the quantile of |H| that counts as one).
constexpr double kChosenQuantile = 0.9;

struct Run {
  std::string label;
  RegularizationOptions options;
};

std::string fmt(double v, int digits = 1) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}

std::string sci(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.2e", v);
  return b;
}

}  // namespace

int main(int argc, char** argv) {
  std::string meshes, out = "/tmp/fires-remesh-table";
  int iterations = 20;
  bool sweep = true;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "remesh-table: " << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--meshes") {
      meshes = value();
    } else if (a == "--out") {
      out = value();
    } else if (a == "--iterations") {
      iterations = std::atoi(value().c_str());
    } else if (a == "--no-sweep") {
      sweep = false;
    } else if (a == "-h" || a == "--help") {
      std::cout << "usage: remesh-table [--meshes DIR] [--out DIR] [--iterations N] [--no-sweep]\n"
                   "Table 2.3 (AR vs LF, regularization only) on fandisk.off and igea.ply.\n";
      return 0;
    } else {
      std::cerr << "remesh-table: unknown option '" << a << "' (try --help)\n";
      return 2;
    }
  }
  if (iterations < 1) {
    std::cerr << "remesh-table: --iterations must be at least 1\n";
    return 2;
  }
  if (meshes.empty()) {
    for (const char* env : {std::getenv("FIRES_SHARED_DIR")})
      if (env && fs::is_directory(fs::path(env) / "meshes")) meshes = (fs::path(env) / "meshes").string();
    for (const char* d : {"../shared/meshes", "/work/shared/meshes"})
      if (meshes.empty() && fs::is_directory(d)) meshes = d;
  }
  if (meshes.empty() || !fs::is_directory(meshes)) {
    std::cerr << "remesh-table: no meshes folder (pass --meshes DIR)\n";
    return 2;
  }
  std::error_code ec;
  fs::create_directories(out, ec);
  if (!fs::is_directory(out)) {
    std::cerr << "remesh-table: cannot create the output folder " << out << "\n";
    return 2;
  }

  struct Row {
    const char* file;
    const char* name;
    Thesis ar, lf;
  };
  const std::vector<Row> rows = {
      {"fandisk.off", "fandisk", {4.7, 51.7, 55.2, 0.8, 0.005}, {30.3, 74.4, 31.0, 5.9, 0.013}},
      {"igea.ply", "igea", {12.9, 57.3, 41.4, 5.2, 0.004}, {27.5, 64.9, 41.5, 34.3, 0.005}}};

  // The thesis's setting (eq. 2.48's τ alone, as printed) for every reading; the row the goal is
  // judged on is "AR" (the reading chosen below); "library defaults" rows use the library's
  // defaults (τ also capped for stability, docs/thesis-readings.md "Remeshing").
  std::vector<Run> runs;
  auto add = [&](std::string label, RegularizationMethod m, auto change) {
    Run r{std::move(label), {}};
    r.options.method = m;
    r.options.limit_step = false;
    r.options.curvature_quantile = kChosenQuantile;
    change(r.options);
    r.options.iterations = iterations;
    runs.push_back(r);
  };
  auto same = [](RegularizationOptions&) {};
  add("AR", RegularizationMethod::AR, same);
  add("LF", RegularizationMethod::LF, same);
  add("AR, g printed, q = 1", RegularizationMethod::AR, [](RegularizationOptions& o) {
    o.diffusivity = Diffusivity::Printed;
    o.curvature_quantile = 1.0;
  });
  for (double q : {1.0, 0.99, 0.95, 0.9})
    add("AR, g rational, q = " + fmt(q, 2), RegularizationMethod::AR, [q](RegularizationOptions& o) {
      o.diffusivity = Diffusivity::Rational;
      o.curvature_quantile = q;
    });
  add("AR, library defaults", RegularizationMethod::AR, [](RegularizationOptions& o) { o = RegularizationOptions{}; });
  add("LF, library defaults", RegularizationMethod::LF, [](RegularizationOptions& o) {
    o = RegularizationOptions{};
    o.method = RegularizationMethod::LF;
  });
  add("AR, umbrella w", RegularizationMethod::AR, [](RegularizationOptions& o) { o.weights = ArWeights::Uniform; });
  if (sweep)
    for (double l1 : {0.0, 0.25, 0.75, 1.0})
      add("AR, λ1 = " + fmt(l1, 2), RegularizationMethod::AR, [l1](RegularizationOptions& o) {
        o.lambda1 = l1;
        o.lambda2 = 1.0 - l1;
      });

  json records = json::array();
  std::ostringstream md;
  md << "| mesh | method | its | ΔH % | ΔVar(E) % | ΔVar(A) % | ΔVar(H) % | d̄h | d̄h / diag | d̄h / ē "
        "| Var(A) / Var(A0) | reverted | s |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  struct Ratio {
    double dh_ar = 0, dh_lf = 0, d_ar = 0, d_lf = 0;
  };
  std::vector<Ratio> ratios;
  bool goal = true;
  std::ostringstream verdict;
  for (const auto& row : rows) {
    const std::string path = (fs::path(meshes) / row.file).string();
    if (!fs::exists(path)) {
      std::cerr << "remesh-table: " << path << " not found\n";
      return 2;
    }
    const TriMesh original = load_trimesh(path).mesh;
    const double diag = bounding_box_diagonal(original), ebar = edge_lengths(original).mean;
    md << "| " << row.name << " | thesis AR | 20 | " << fmt(row.ar.dh) << " | " << fmt(row.ar.dve) << " | "
       << fmt(row.ar.dva) << " | " << fmt(row.ar.dvh) << " | " << row.ar.mean_distance << " | | | | | |\n";
    md << "| " << row.name << " | thesis LF | 20 | " << fmt(row.lf.dh) << " | " << fmt(row.lf.dve) << " | "
       << fmt(row.lf.dva) << " | " << fmt(row.lf.dvh) << " | " << row.lf.mean_distance << " | | | | | |\n";
    Ratio ratio;
    for (const auto& run : runs) {
      std::cerr << "remesh-table: " << row.name << ": " << run.label << "\n";
      TriMesh mesh = original;
      const auto t0 = std::chrono::steady_clock::now();
      const RegularizationReport rep = regularize(mesh, run.options);
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const RegularizationMetrics m = regularization_metrics(original, mesh);
      const MeshQuality q = mesh_quality(mesh);
      md << "| " << row.name << " | " << run.label << " | " << rep.iterations << " | " << fmt(m.delta_h_pct) << " | "
         << fmt(m.delta_var_e_pct) << " | " << fmt(m.delta_var_a_pct) << " | " << fmt(m.delta_var_h_pct) << " | "
         << sci(m.mean_distance) << " | " << sci(m.mean_distance_diagonal) << " | " << sci(m.mean_distance_edge)
         << " | " << fmt(m.area_variance / m.area_variance_original, 3) << " | " << rep.reverted_vertices << " | "
         << fmt(seconds, 2) << " |\n";
      records.push_back({{"mesh", row.name},
                         {"method", run.label},
                         {"regularization", to_string(run.options.method)},
                         {"diffusivity", to_string(run.options.diffusivity)},
                         {"weights", to_string(run.options.weights)},
                         {"lambda1", run.options.lambda1},
                         {"curvature_quantile", run.options.curvature_quantile},
                         {"limit_step", run.options.limit_step},
                         {"iterations", rep.iterations},
                         {"delta_h_pct", m.delta_h_pct},
                         {"delta_var_e_pct", m.delta_var_e_pct},
                         {"delta_var_a_pct", m.delta_var_a_pct},
                         {"delta_var_h_pct", m.delta_var_h_pct},
                         {"mean_distance", m.mean_distance},
                         {"mean_distance_diagonal", m.mean_distance_diagonal},
                         {"mean_distance_edge", m.mean_distance_edge},
                         {"area_variance", m.area_variance},
                         {"area_variance_input", m.area_variance_original},
                         {"area_variance_history", rep.area_variance},
                         {"min_angle_deg", q.min_angle_deg},
                         {"angles_below_30_pct", q.below_30_pct},
                         {"reverted_vertices", rep.reverted_vertices},
                         {"bbox_diagonal", diag},
                         {"mean_edge_length", ebar},
                         {"seconds", seconds}});
      if (run.label == "AR") ratio.dh_ar = m.delta_h_pct, ratio.d_ar = m.mean_distance;
      if (run.label == "LF") ratio.dh_lf = m.delta_h_pct, ratio.d_lf = m.mean_distance;
    }
    const double ours_h = ratio.dh_ar / ratio.dh_lf, ours_d = ratio.d_ar / ratio.d_lf;
    const double thesis_h = row.ar.dh / row.lf.dh, thesis_d = row.ar.mean_distance / row.lf.mean_distance;
    const bool ok = ours_h < 1 && ours_d < 1 && ours_h <= thesis_h && ours_d <= thesis_d;
    goal = goal && ok;
    verdict << row.name << ": AR/LF ΔH " << fmt(ours_h, 3) << " (thesis " << fmt(thesis_h, 3) << "), d̄h "
            << fmt(ours_d, 3) << " (thesis " << fmt(thesis_d, 3) << ")" << (ok ? "" : " — goal missed") << "\n";
  }
  const std::string table = md.str() + "\n" + verdict.str();
  std::cout << table;
  std::ofstream(fs::path(out) / "table.md") << table;
  std::ofstream(fs::path(out) / "results.json") << records.dump(1) << "\n";
  std::cout << (goal ? "goal met: AR beats LF on ΔH and d̄h on both meshes, with AR/LF ratios at least as good "
                       "as the thesis's\n"
                     : "goal NOT met (see the ratios above)\n");
  return 0;
}
