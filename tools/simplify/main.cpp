// simplify — the command-line front end of the multilevel mesh simplification (thesis §2.4,
// Appendix A "Simplification in Meshviz"). See tools/simplify/README.md.
#include <unistd.h>

#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "fires/args/parse.hpp"
#include "fires/geometry/simplify/hausdorff.hpp"
#include "fires/geometry/simplify/multilevel_simplification.hpp"
#include "fires/geometry/curvature.hpp"
#include "fires/geometry/mesh_io.hpp"
#include "fires/geometry/mesh_validation.hpp"

namespace fs = std::filesystem;
using namespace fires::geometry;

namespace {

const char* kUsage =
    "usage: simplify --in FILE --percentage NUM [--iterations NUM] [--smoothing-iterations NUM]\n"
    "       [--ple FLOAT] [--lambda FLOAT] [--exp-length FLOAT] [--exp-garland FLOAT]\n"
    "       [--exp-curvature FLOAT] [--exp-valence FLOAT] [--exp-curvdiff FLOAT]\n"
    "       [--no-adaptive] [--out FILE] [--no-smoothing] [--no-decimation] [--no-sort]\n"
    "       [--keep-mc] [--no-optimal] [--dist] [--help]\n"
    "       [--json] [--levels-out PREFIX] [--clustering guide|surface|move] [--repair]\n";

const char* kHelp =
    "parameters:\n"
    "    --in mesh.obj\n"
    "        Specify the input mesh (OBJ, OFF or PLY; polygons are triangulated with a notice).\n"
    "    --percentage N\n"
    "        The percentage of edges to remove (of the input's edges; 0 < N < 100).\n"
    "    --iterations N\n"
    "        The number of \"outer\" iterations (levels) of the simplification algorithm; level k\n"
    "        removes the share of eq. 2.99 of the edges. (Default: 2)\n"
    "    --smoothing-iterations N\n"
    "        The number of \"inner\" p-laplacian smoothing iterations. (Default: 3)\n"
    "    --ple FLOAT\n"
    "        The value of the p-laplacian exponent. (Default: 0.100)\n"
    "    --lambda FLOAT\n"
    "        Defines the fidelity parameter lambda in the solution of the smoothing model.\n"
    "        (Default: 1.000)\n"
    "    --exp-length FLOAT\n"
    "        Defines how much the edge length influences the edge shape factor. (Default: 0.000)\n"
    "    --exp-garland FLOAT\n"
    "        Defines how much the garland quadric error influences the edge shape factor.\n"
    "        (Default: 1.000; with every exponent 0 all edges would tie)\n"
    "    --exp-curvature FLOAT\n"
    "        Defines how much the edge curvature influences the edge shape factor. (Default: 0.000)\n"
    "    --exp-valence FLOAT\n"
    "        Defines how much the edge valence influences the edge shape factor. (Default: 0.000)\n"
    "    --exp-curvdiff FLOAT\n"
    "        Defines how much the edge local curvature difference influences the edge shape\n"
    "        factor. (Default: 0.000)\n"
    "    --no-adaptive\n"
    "        Disable the curvature adaptivity of the fidelity parameter lambda in the solution of\n"
    "        the smoothing model.\n"
    "    --no-sort\n"
    "        Disable sorting of edges in decimation. Enable threshold-based decimation.\n"
    "    --no-smoothing\n"
    "        Do not perform the smoothing step in each simplification iteration.\n"
    "        (With the default --clustering guide and --exp-length 0 it is skipped anyway.)\n"
    "    --no-decimation\n"
    "        Do not perform the decimation step in each simplification iteration (the output is\n"
    "        then the smoothed mesh).\n"
    "    --keep-mc\n"
    "        Keep original curvatures after collapse without recomputing them after each outer\n"
    "        iteration. (Default: disabled)\n"
    "    --no-optimal\n"
    "        Place a collapsed vertex at the better of the edge's end points and midpoint instead\n"
    "        of the optimal (quadric-minimising) position. (Default: optimal)\n"
    "    --dist\n"
    "        Compute and print the hausdorff distance (original vertices to simplified surface,\n"
    "        max/mean/rms in the mesh's units) at the end of the simplification.\n"
    "    --out FILE\n"
    "        Specify the output mesh file (.obj, .off or .ply).\n"
    "    --json\n"
    "        Print a one-line JSON summary as the last line of standard output.\n"
    "    --levels-out PREFIX\n"
    "        Also write every intermediate mesh X^(k) as PREFIX<k>.<ext of --out, or off>.\n"
    "    --repair\n"
    "        Repair a defective input (non-manifold edges or vertices, unused vertices, duplicate\n"
    "        or degenerate faces, inconsistent orientation) and report each change, instead of\n"
    "        refusing it.\n"
    "    --clustering guide|surface|move\n"
    "        How the smoothed (clustered) positions enter the decimation: 'guide' measures the\n"
    "        edge-length shape factor on them while the vertices stay where they are (so with\n"
    "        --exp-length 0 the smoothing step is skipped: nothing would read it); 'surface'\n"
    "        moves the vertices only along the directions in which their quadric is flat;\n"
    "        'move' decimates the moved mesh itself (the thesis's literal reading).\n"
    "        (Default: guide)\n"
    "    --help\n"
    "        Print this help.\n"
    "example: simplify --in dinosaur.obj --percentage 80 --iterations 2 --out simplified.obj\n";

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Options {
  std::string in, out, levels_out, clustering = "guide";
  std::optional<double> percentage;
  int iterations = 2;
  int smoothing_iterations = 3;
  double ple = 0.1, lambda = 1.0;
  ShapeExponents exps;
  bool no_adaptive = false, no_smoothing = false, no_decimation = false, no_sort = false;
  bool keep_mc = false, no_optimal = false, dist = false, json = false, repair = false;
};

double parse_double(const std::string& opt, const std::string& s) {
  double v = 0;
  const char* end = s.data() + s.size();
  auto [p, ec] = std::from_chars(s.data(), end, v);
  if (ec != std::errc() || p != end || !std::isfinite(v)) throw UsageError(opt + " needs a number, got '" + s + "'");
  return v;
}

int parse_int(const std::string& opt, const std::string& s) {
  int v = 0;
  const char* end = s.data() + s.size();
  auto [p, ec] = std::from_chars(s.data(), end, v);
  if (ec != std::errc() || p != end) throw UsageError(opt + " needs an integer, got '" + s + "'");
  return v;
}

/// The checks across options (kept in their old order, so the first problem is named).
void validate(const Options& o) {
  if (o.in.empty()) throw UsageError("--in FILE is required (try --help)");
  if (!o.percentage) throw UsageError("--percentage NUM is required (try --help)");
  if (!(*o.percentage > 0 && *o.percentage < 100))
    throw UsageError("--percentage must be greater than 0 and less than 100, got " + std::to_string(*o.percentage));
  if (o.iterations < 1) throw UsageError("--iterations must be at least 1");
  if (o.smoothing_iterations < 0) throw UsageError("--smoothing-iterations must not be negative");
  if (!(o.ple > 0)) throw UsageError("--ple must be greater than 0");
  if (o.lambda < 0) throw UsageError("--lambda must not be negative");
  if (o.clustering != "guide" && o.clustering != "move" && o.clustering != "surface")
    throw UsageError("--clustering must be 'guide', 'surface' or 'move', got '" + o.clustering + "'");
  if (!o.out.empty() && !is_supported_mesh_extension(o.out))
    throw UsageError("--out '" + o.out + "' must end in .obj, .off, .ply or .stl");
}

/// The command line into `o` through CLI11 (fires/args/parse.hpp): `--opt VALUE` or `--opt=VALUE`,
/// a repeated option takes its last value. Numbers are read as text and converted here, so a bad
/// one is named in simplify's own words. Returns 0 after --help, 2 after a usage error, -1 to go on.
int parse_command_line(Options& o, int argc, char** argv) {
  CLI::App app("multilevel mesh simplification (thesis §2.4, App. A)", "simplify");
  app.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  std::string percentage, iterations, smoothing_iterations, ple, lambda;
  std::string exp_length, exp_garland, exp_curvature, exp_valence, exp_curvdiff;
  const std::vector<std::pair<const char*, std::string*>> values = {{"--in", &o.in},
                                                                    {"--out", &o.out},
                                                                    {"--levels-out", &o.levels_out},
                                                                    {"--clustering", &o.clustering},
                                                                    {"--percentage", &percentage},
                                                                    {"--iterations", &iterations},
                                                                    {"--smoothing-iterations", &smoothing_iterations},
                                                                    {"--ple", &ple},
                                                                    {"--lambda", &lambda},
                                                                    {"--exp-length", &exp_length},
                                                                    {"--exp-garland", &exp_garland},
                                                                    {"--exp-curvature", &exp_curvature},
                                                                    {"--exp-valence", &exp_valence},
                                                                    {"--exp-curvdiff", &exp_curvdiff}};
  for (const auto& [name, target] : values) app.add_option(name, *target);
  const std::vector<std::pair<const char*, bool*>> flags = {{"--no-adaptive", &o.no_adaptive},
                                                            {"--no-smoothing", &o.no_smoothing},
                                                            {"--no-decimation", &o.no_decimation},
                                                            {"--no-sort", &o.no_sort},
                                                            {"--keep-mc", &o.keep_mc},
                                                            {"--no-optimal", &o.no_optimal},
                                                            {"--dist", &o.dist},
                                                            {"--json", &o.json},
                                                            {"--repair", &o.repair}};
  for (const auto& [name, target] : flags) app.add_flag(name, *target)->disable_flag_override();
  const int code = fires::args::parse(app, argc, argv, std::string(kUsage) + kHelp);
  if (code >= 0) return code;
  if (app.count("--percentage")) o.percentage = parse_double("--percentage", percentage);
  if (app.count("--iterations")) o.iterations = parse_int("--iterations", iterations);
  if (app.count("--smoothing-iterations"))
    o.smoothing_iterations = parse_int("--smoothing-iterations", smoothing_iterations);
  if (app.count("--ple")) o.ple = parse_double("--ple", ple);
  if (app.count("--lambda")) o.lambda = parse_double("--lambda", lambda);
  if (app.count("--exp-length")) o.exps.length = parse_double("--exp-length", exp_length);
  if (app.count("--exp-garland")) o.exps.garland = parse_double("--exp-garland", exp_garland);
  if (app.count("--exp-curvature")) o.exps.curvature = parse_double("--exp-curvature", exp_curvature);
  if (app.count("--exp-valence")) o.exps.valence = parse_double("--exp-valence", exp_valence);
  if (app.count("--exp-curvdiff")) o.exps.curvdiff = parse_double("--exp-curvdiff", exp_curvdiff);
  validate(o);
  return -1;
}

std::vector<std::string> g_notices;
void notice(const std::string& s) {
  std::cerr << "simplify: " << s << "\n";
  g_notices.push_back(s);
}

/// Reads, validates and (with --repair) repairs the input through the geometry core's reader;
/// polygons are triangulated. Reports what happened on stderr.
TriMesh load_input(const std::string& path, bool repair) {
  LoadOptions lo;
  lo.repair = repair;
  LoadedTriMesh l = load_trimesh(path, lo);  // throws MeshInputError with one sentence
  if (l.dropped_unused_vertices)
    notice("dropped " + std::to_string(l.dropped_unused_vertices) + " unused vertices of '" + path +
           "' (no face refers to them; the output has that many fewer vertices)");
  if (l.triangulated_polygons)
    notice("triangulated " + std::to_string(l.triangulated_polygons) + " polygon faces of '" + path + "'");
  for (const auto& c : l.repair.changes) notice("repaired '" + path + "': " + c);
  if (l.result.boundary_edges)
    notice("'" + path + "' has " + std::to_string(l.result.boundary_edges) + " boundary edges in " +
           std::to_string(l.result.boundary_loops) + " loops; boundary vertices stay on the boundary");
  l.mesh.update_normals();
  return std::move(l.mesh);
}

void write_output(const TriMesh& mesh, const std::string& path) {
  WriteOptions wo;
  wo.binary = false;
  wo.precision = 17;
  write_mesh(mesh, path, wo);  // temp file + rename; throws MeshInputError or runtime_error
}

std::vector<double> curvature_of(const TriMesh& mesh) {
  const Eigen::VectorXd h = mean_curvature(mesh);  // H = κ1 + κ2 (eq. 1.28)
  return std::vector<double>(h.data(), h.data() + h.size());
}

class ProgressBar {
 public:
  ProgressBar() : tty_(::isatty(2) != 0), start_(std::chrono::steady_clock::now()) {}
  void update(const std::string& stage, int level, int levels, double f) {
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    if (t < 1.0 && f < 1.0) return;  // short runs stay quiet
    if (tty_) {
      const int width = 30, full = static_cast<int>(f * width + 0.5);
      std::fprintf(stderr, "\rlevel %d/%d %-10s [%s%s] %3d%%", level + 1, levels, stage.c_str(),
                   std::string(full, '#').c_str(), std::string(width - full, ' ').c_str(), static_cast<int>(f * 100));
      dirty_ = true;
    } else if (stage != last_stage_ || level != last_level_) {
      std::fprintf(stderr, "simplify: level %d/%d %s (%.1f s)\n", level + 1, levels, stage.c_str(), t);
    }
    last_stage_ = stage;
    last_level_ = level;
  }
  void done() {
    if (dirty_) std::fprintf(stderr, "\n");
    dirty_ = false;
  }

 private:
  bool tty_, dirty_ = false;
  std::chrono::steady_clock::time_point start_;
  std::string last_stage_;
  int last_level_ = -1;
};

int run(const Options& o) {
  const auto t0 = std::chrono::steady_clock::now();
  TriMesh mesh = load_input(o.in, o.repair);
  const TriMesh original = o.dist ? mesh : TriMesh();

  MultilevelParams p;
  p.percentage = *o.percentage;
  p.levels = o.iterations;
  p.smoothing = !o.no_smoothing && o.smoothing_iterations > 0;
  p.decimation = !o.no_decimation;
  p.keep_curvature = o.keep_mc;
  p.clustering = o.no_decimation || o.clustering == "move" ? ClusteringUse::move
                 : o.clustering == "surface"               ? ClusteringUse::surface
                                                           : ClusteringUse::guide;
  p.flow.p = o.ple;
  p.flow.lambda = o.lambda;
  p.flow.adaptive = !o.no_adaptive;
  p.flow.steps = o.smoothing_iterations;
  p.decimate.exponents = o.exps;
  p.decimate.sort = !o.no_sort;
  p.decimate.optimal_placement = !o.no_optimal;
  if (o.exps.all_zero()) notice("every shape-factor exponent is 0: all edges tie and collapse in index order");
  ProgressBar bar;
  p.progress = [&](const std::string& stage, int level, double f) { bar.update(stage, level, o.iterations, f); };
  std::string ext = o.out.empty() ? ".off" : fs::path(o.out).extension().string();
  std::vector<std::string> level_files;
  if (!o.levels_out.empty())
    p.on_level = [&](int level, const TriMesh& m) {
      level_files.push_back(o.levels_out + std::to_string(level + 1) + ext);
      write_output(m, level_files.back());
    };
  const MultilevelResult r = simplify_multilevel(mesh, p, curvature_of);
  bar.done();
  if (!r.reached_target)
    notice("stopped at " + std::to_string(mesh.n_edges()) + " edges: no legal collapse left before the target of " +
           std::to_string(r.target_edges));
  if (!o.out.empty()) write_output(mesh, o.out);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  nlohmann::json j;
  j["in"] = o.in;
  j["faces_in"] = r.faces_in;
  j["faces_out"] = mesh.n_faces();
  j["edges_in"] = r.edges_in;
  j["edges_out"] = mesh.n_edges();
  j["vertices_in"] = r.vertices_in;
  j["vertices_out"] = mesh.n_vertices();
  j["target_edges"] = r.target_edges;
  j["seconds"] = seconds;
  if (!o.out.empty()) j["out"] = o.out;
  if (!level_files.empty()) j["levels_out"] = level_files;
  nlohmann::json levels = nlohmann::json::array();
  for (const auto& l : r.levels)
    levels.push_back({{"level", l.level + 1},
                      {"percentage", l.percentage},
                      {"target_edges", l.target_edges},
                      {"edges", l.edges},
                      {"faces", l.faces},
                      {"refused", l.refused}});
  j["levels"] = levels;
  j["notices"] = g_notices;
  std::printf("simplify: %zu -> %zu edges, %zu -> %zu faces in %.3f s\n", r.edges_in, mesh.n_edges(), r.faces_in,
              mesh.n_faces(), seconds);
  if (o.dist) {
    const SymmetricDistance d = hausdorff_symmetric(original, mesh);
    std::printf("hausdorff max=%.9g mean=%.9g rms=%.9g\n", d.forward.max, d.forward.mean, d.forward.rms);
    j["hausdorff"] = {{"max", d.forward.max}, {"mean", d.forward.mean}, {"rms", d.forward.rms}};
    j["hausdorff_symmetric"] = {{"max", d.max}, {"backward_max", d.backward.max}};
  }
  if (o.json) std::printf("%s\n", j.dump().c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    Options o;
    if (const int code = parse_command_line(o, argc, argv); code >= 0) return code;
    return run(o);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "simplify: %s\n", e.what());
    return 2;
  } catch (const MeshInputError& e) {
    std::fprintf(stderr, "simplify: %s\n", e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "simplify: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "simplify: internal error: %s\n", e.what());
    return 1;
  }
}
