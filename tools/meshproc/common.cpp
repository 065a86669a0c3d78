// meshproc's shared pieces (common.hpp).
#include "common.hpp"

#include <filesystem>

#include "fires/args/parse_or_throw.hpp"

namespace fs = std::filesystem;
using namespace fires::geometry;

namespace fires::meshproc {

std::vector<Command>& commands() {
  static std::vector<Command> all;
  return all;
}

void parse(CLI::App& app, int argc, char** argv) {
  args::parse_or_throw<HelpShown, UsageError>(app, argc, argv, " (try " + app.get_name() + " --help)");
}

void require_output_path(const std::string& out, bool ply_only) {
  if (ply_only) {
    std::string ext = fs::path(out).extension().string();
    for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (ext != ".ply") throw UsageError(out + ": curvature maps are written as .ply.");
  } else if (!is_supported_mesh_extension(out)) {
    throw UsageError(out + ": unsupported output format (use .obj, .off, .ply or .stl).");
  }
  const fs::path folder = fs::path(out).has_parent_path() ? fs::path(out).parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(folder, ec))
    throw UsageError(out + ": the output folder '" + folder.string() + "' does not exist.");
}

json report_json(const ValidationReport& r) {
  return {{"vertices", r.vertices},
          {"faces", r.faces},
          {"triangles", r.triangles},
          {"polygons", r.polygons},
          {"edges", r.edges},
          {"nonfinite_vertices", r.nonfinite_vertices},
          {"invalid_faces", r.invalid_faces},
          {"degenerate_faces", r.degenerate_faces},
          {"duplicate_faces", r.duplicate_faces},
          {"zero_area_faces", r.zero_area_faces},
          {"unused_vertices", r.unused_vertices},
          {"non_manifold_edges", r.non_manifold_edges},
          {"inconsistent_edges", r.inconsistent_edges},
          {"non_manifold_vertices", r.non_manifold_vertices},
          {"boundary_edges", r.boundary_edges},
          {"boundary_loops", r.boundary_loops},
          {"components", r.components},
          {"euler_characteristic", r.euler_characteristic},
          {"genus", r.genus},
          {"closed", r.closed()},
          {"problems", r.problems()},
          {"warnings", r.warnings()}};
}

LoadedTriMesh load(const std::string& path, bool repair, json* out) {
  LoadedTriMesh m = load_trimesh(path, {.repair = repair});
  if (m.dropped_unused_vertices)
    std::cerr << "meshproc: " << path << ": dropped " << m.dropped_unused_vertices
              << " unused vertices (no face refers to them; the output has that many fewer vertices)\n";
  for (const auto& c : m.repair.changes) std::cerr << "meshproc: " << path << ": repaired: " << c << "\n";
  if (m.triangulated_polygons)
    std::cerr << "meshproc: " << path << ": triangulated " << m.triangulated_polygons << " polygons\n";
  if (out) {
    (*out)["repair"] = m.repair.changes;
    (*out)["triangulated_polygons"] = m.triangulated_polygons;
    (*out)["dropped_unused_vertices"] = m.dropped_unused_vertices;
  }
  return m;
}

void finish(bool as_json, const json& j, const std::string& human) {
  if (as_json)
    std::cout << j.dump() << std::endl;
  else
    std::cout << human;
}

}  // namespace fires::meshproc
