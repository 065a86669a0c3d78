// meshproc deform: move a handle region of a mesh and let the surface follow (§2.3) — the linear
// variational models, the total-curvature model by the alternating method or Gauss–Newton, and
// Laplacian editing with rotated Laplacian coordinates (fires/geometry/deformation/deformer.hpp).
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include "common.hpp"
#include "fires/geometry/deformation/deformation_measures.hpp"
#include "fires/geometry/deformation/deformer.hpp"
#include "fires/geometry/deformation/vertex_selection.hpp"

namespace fires::meshproc {
namespace {
using namespace fires::geometry;

// `shown` is the argument as the user wrote it (for the message)
std::vector<double> numbers(const std::string& text, std::size_t count, const std::string& what,
                            const std::string& shown = "") {
  const std::string arg = shown.empty() ? text : shown;
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    const double x = std::strtod(item.c_str(), &end);
    if (item.empty() || end == item.c_str() || *end != '\0' || !std::isfinite(x))
      throw UsageError(what + ": '" + arg + "' is not a list of " + std::to_string(count) + " numbers.");
    v.push_back(x);
  }
  if (v.size() != count)
    throw UsageError(what + ": '" + arg + "' must have " + std::to_string(count) + " comma-separated numbers.");
  return v;
}

// SEL: sphere:X,Y,Z,R | box:X0,Y0,Z0,X1,Y1,Z1 | a file of vertex ids
std::vector<int> selection(const TriMesh& mesh, const std::string& sel, const std::string& what) {
  std::vector<int> ids;
  const auto n = mesh.n_vertices();
  if (sel.rfind("sphere:", 0) == 0) {
    const auto v = numbers(sel.substr(7), 4, what, sel);
    if (!(v[3] >= 0)) throw UsageError(what + ": the sphere radius in '" + sel + "' must not be negative.");
    ids = vertices_in_sphere(mesh, Vec3(v[0], v[1], v[2]), v[3]);
  } else if (sel.rfind("box:", 0) == 0) {
    const auto v = numbers(sel.substr(4), 6, what, sel);
    ids = vertices_in_box(mesh, Vec3(v[0], v[1], v[2]), Vec3(v[3], v[4], v[5]));
  } else {
    std::ifstream in(sel);
    if (!in)
      throw UsageError(what + ": cannot read the vertex-id file '" + sel +
                       "' (a selection is a file of vertex ids, sphere:X,Y,Z,R or box:X0,Y0,Z0,X1,Y1,Z1).");
    std::string line;
    int line_no = 0;
    while (std::getline(in, line)) {
      ++line_no;
      if (const auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
      for (char& c : line)
        if (c == ',') c = ' ';
      std::stringstream ls(line);
      std::string tok;
      while (ls >> tok) {
        char* end = nullptr;
        const long id = std::strtol(tok.c_str(), &end, 10);
        if (end == tok.c_str() || *end != '\0')
          throw UsageError(what + ": '" + sel + "' line " + std::to_string(line_no) + ": '" + tok +
                           "' is not a vertex id.");
        if (id < 0 || static_cast<std::size_t>(id) >= n)
          throw UsageError(what + ": vertex id " + tok + " in '" + sel + "' is out of range (the mesh has " +
                           std::to_string(n) + " vertices).");
        ids.push_back(static_cast<int>(id));
      }
    }
    if (ids.empty()) throw UsageError(what + ": '" + sel + "' holds no vertex id.");
  }
  if (ids.empty()) throw UsageError(what + ": '" + sel + "' matches no vertex of the mesh.");
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  return ids;
}

int cmd_deform(int argc, char** argv) {
  CLI::App app{
      "Deform a mesh (§2.3): the handle region H is moved by --translate and/or --rotate, the fixed region F stays, "
      "the rest follows by the chosen method. Without --fixed, F is empty and the whole mesh moves rigidly."};
  app.name("meshproc deform");
  std::string in, out, fixed_sel, handle_sel, translate_text, rotate_text, about_text, method_name = "laplacian",
                                                                                       constraints_name = "hard";
  int iterations = 100;
  double soft_weight = 1e3, lambda2 = 100, ks = 1, kb = 1, tolerance = 1e-6;
  bool repair = false, as_json = false, binary = false;
  app.add_option("IN", in, "input mesh")->required();
  app.add_option("OUT", out, "output mesh")->required();
  app.add_option("--fixed", fixed_sel, "fixed region F: a file of vertex ids, sphere:X,Y,Z,R or box:X0,Y0,Z0,X1,Y1,Z1");
  app.add_option("--handle", handle_sel, "handle region H (same forms)")->required();
  app.add_option("--translate", translate_text, "move H by X,Y,Z (metres, after any rotation)");
  app.add_option("--rotate", rotate_text, "rotate H: AXIS,DEG with AXIS x|y|z, or AX,AY,AZ,DEG");
  app.add_option("--about", about_text, "centre of --rotate X,Y,Z (default: the centroid of H)");
  app.add_option("--method", method_name, "stretch | bend | combined | total-alt | total-gn | laplacian (default)");
  app.add_option("--iterations", iterations, "nonlinear methods: at most this many iterations (default 100)");
  app.add_option("--constraints", constraints_name, "linear methods: hard (default) | soft (eqs. 2.63-2.66)");
  app.add_option("--soft-weight", soft_weight, "soft constraints: lambda = W x mean diagonal of the system (1000)");
  app.add_option("--lambda2", lambda2, "total-curvature methods: weight of the detail term of eq. 2.67 (100)");
  app.add_option("--ks", ks, "combined: stretching factor k_s of eq. 2.59 (1)");
  app.add_option("--kb", kb, "combined: bending factor k_b of eq. 2.59 (1)");
  app.add_option("--tolerance", tolerance, "nonlinear: stop when no vertex moves more than this x bbox diagonal");
  app.add_flag("--repair", repair, "repair the input instead of refusing it");
  app.add_flag("--binary", binary, "binary PLY/STL output");
  app.add_flag("--json", as_json, "print one JSON object as the last line");
  parse(app, argc, argv);

  DeformMethod method;
  try {
    method = parse_deform_method(method_name);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string(e.what()) + ".");
  }
  if (translate_text.empty() && rotate_text.empty())
    throw UsageError("give the handle's motion with --translate X,Y,Z and/or --rotate AXIS,DEG.");
  if (!about_text.empty() && rotate_text.empty()) throw UsageError("--about needs --rotate.");
  if (iterations < 1) throw UsageError("--iterations must be at least 1.");
  if (constraints_name != "hard" && constraints_name != "soft") throw UsageError("--constraints must be hard or soft.");
  if (constraints_name == "soft" && !is_linear(method))
    throw UsageError("--constraints soft applies to the linear methods (stretch, bend, combined) only.");
  if (!(soft_weight > 0)) throw UsageError("--soft-weight must be positive.");
  if (!(lambda2 > 0)) throw UsageError("--lambda2 must be positive.");
  if (!(ks >= 0) || !(kb >= 0) || !(ks + kb > 0)) throw UsageError("--ks and --kb must be >= 0 and not both 0.");
  if (!(tolerance > 0)) throw UsageError("--tolerance must be positive.");
  Eigen::Vector3d translation = Eigen::Vector3d::Zero(), axis = Eigen::Vector3d::UnitZ();
  double degrees = 0;
  if (!translate_text.empty()) {
    const auto t = numbers(translate_text, 3, "--translate");
    translation = {t[0], t[1], t[2]};
  }
  if (!rotate_text.empty()) {
    const auto comma = rotate_text.find(',');
    const std::string head = rotate_text.substr(0, comma);
    if (head == "x" || head == "y" || head == "z") {
      if (comma == std::string::npos) throw UsageError("--rotate: '" + rotate_text + "' needs AXIS,DEG.");
      degrees = numbers(rotate_text.substr(comma + 1), 1, "--rotate", rotate_text)[0];
      axis = head == "x" ? Eigen::Vector3d::UnitX() : head == "y" ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitZ();
    } else {
      if (std::count(rotate_text.begin(), rotate_text.end(), ',') != 3)
        throw UsageError("--rotate: '" + rotate_text + "' must be AXIS,DEG with AXIS x, y or z, or AX,AY,AZ,DEG.");
      const auto v = numbers(rotate_text, 4, "--rotate");
      axis = {v[0], v[1], v[2]};
      degrees = v[3];
      if (!(axis.norm() > 0)) throw UsageError("--rotate: the axis in '" + rotate_text + "' is zero.");
      axis.normalize();
    }
  }
  require_output_path(out);

  json j = {{"file", in}, {"output", out}, {"method", to_string(method)}};
  Clock clock;
  LoadedTriMesh m = load(in, repair, &j);
  const std::vector<int> fixed = fixed_sel.empty() ? std::vector<int>{} : selection(m.mesh, fixed_sel, "--fixed");
  const std::vector<int> handle = selection(m.mesh, handle_sel, "--handle");
  {
    std::vector<int> both;
    std::set_intersection(fixed.begin(), fixed.end(), handle.begin(), handle.end(), std::back_inserter(both));
    if (!both.empty())
      throw UsageError("--fixed and --handle overlap in " + std::to_string(both.size()) + " vertices (e.g. vertex " +
                       std::to_string(both.front()) + "); F and H must be disjoint.");
  }
  Eigen::Vector3d about = Eigen::Vector3d::Zero();
  if (!about_text.empty()) {
    const auto c = numbers(about_text, 3, "--about");
    about = {c[0], c[1], c[2]};
  } else {
    for (const int h : handle) about += to_eigen(m.mesh.point(m.mesh.vertex_handle(static_cast<unsigned>(h))));
    about /= static_cast<double>(handle.size());
  }
  const Eigen::Affine3d T = Eigen::Translation3d(translation) * Eigen::Translation3d(about) *
                            Eigen::AngleAxisd(degrees * M_PI / 180.0, axis) * Eigen::Translation3d(-about);

  DeformOptions o;
  o.method = method;
  o.constraints = constraints_name == "soft" ? ConstraintMode::Soft : ConstraintMode::Hard;
  o.soft_weight = soft_weight;
  o.lambda2 = lambda2;
  o.k_stretch = ks;
  o.k_bend = kb;
  o.tolerance = tolerance;
  Progress progress("deform " + std::string(to_string(method)));
  Deformer d(m.mesh, fixed, handle, o);
  progress.note("set up in " + std::to_string(d.setup_seconds()) + " s");
  Clock solve_clock;
  int done = 0;
  bool converged = false;
  double residual = 0, residual0 = -1;
  bool monotone = true;
  if (is_linear(method) || fixed.empty()) {
    d.drag(T);
    converged = true;
  } else {
    while (done < iterations && !converged) {
      d.solve(T, std::min(10, iterations - done));
      const DeformFrame& f = d.last_frame();
      if (residual0 < 0 && !f.residual_history.empty()) residual0 = f.residual_history.front();
      for (std::size_t k = 1; k < f.residual_history.size(); ++k)
        if (f.residual_history[k] > f.residual_history[k - 1]) monotone = false;
      done += f.iterations;
      converged = f.converged;
      residual = f.residual;
      progress(done, iterations);
      if (f.iterations == 0) break;
    }
  }
  const double solve_s = solve_clock.seconds();
  const Coordinates& Y = d.positions();
  const DeformationDistortion dist = deformation_distortion(m.mesh, d.rest_positions(), Y);
  const double handle_error = max_handle_error(d.rest_positions(), Y, handle, T);
  TriMesh result = m.mesh;
  set_vertex_positions(result, Y);
  progress.note("writing " + out);
  write_mesh(result, out, {.binary = binary});
  j.update({{"vertices", m.mesh.n_vertices()},
            {"faces", m.mesh.n_faces()},
            {"fixed", fixed.size()},
            {"handle", handle.size()},
            {"constraints", constraints_name},
            {"seconds_setup", d.setup_seconds()},
            {"seconds_solve", solve_s},
            {"iterations", done},
            {"converged", converged},
            {"residual_initial", residual0 < 0 ? json(nullptr) : json(residual0)},
            {"residual", residual},
            {"residual_monotone", monotone},
            {"edge_length_change_rms_pct", dist.edge_length_change_rms_pct},
            {"edge_length_change_max_pct", dist.edge_length_change_max_pct},
            {"normal_change_deg_mean", dist.normal_change_deg_mean},
            {"dihedral_change_deg_mean", dist.dihedral_change_deg_mean},
            {"max_handle_error", handle_error},
            {"total_seconds", clock.seconds()}});
  if (o.constraints == ConstraintMode::Soft) j["soft_lambda"] = d.soft_lambda();
  std::ostringstream h;
  h << to_string(method) << ": |F| " << fixed.size() << ", |H| " << handle.size() << ", setup " << d.setup_seconds()
    << " s, solve " << solve_s << " s";
  if (!is_linear(method)) h << ", " << done << " iterations" << (converged ? "" : " (not converged)");
  h << "; edge-length change RMS " << dist.edge_length_change_rms_pct << " %, normal change "
    << dist.normal_change_deg_mean << " deg, handle error " << handle_error << " m; written to " << out << "\n";
  finish(as_json, j, h.str());
  return 0;
}

}  // namespace

MESHPROC_COMMAND("deform", "move a handle region, the surface follows (§2.3)", cmd_deform, 80);

}  // namespace fires::meshproc
