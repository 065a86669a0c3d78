// meshproc repair: repair a mesh and write it.
#include "common.hpp"

#include "fires/geometry/mesh_measures.hpp"

#include <cmath>
#include <string>

namespace fires::meshproc {
namespace {
using namespace fires::geometry;

int cmd_repair(int argc, char** argv) {
  CLI::App app{
      "Repair a mesh (drop unused vertices, remove degenerate faces, split non-manifold vertices) and write it."};
  app.name("meshproc repair");
  std::string in, out;
  bool as_json = false, binary = false;
  app.add_option("IN", in, "input mesh")->required();
  app.add_option("OUT", out, "output mesh")->required();
  app.add_flag("--binary", binary, "binary PLY/STL output");
  app.add_flag("--json", as_json, "print one JSON object as the last line");
  parse(app, argc, argv);
  require_output_path(out);
  json j = {{"file", in}, {"output", out}};
  LoadedTriMesh m = load(in, true, &j);
  write_mesh(m.mesh, out, {.binary = binary});
  j["validation_before"] = report_json(m.input);
  j["validation_after"] = report_json(m.result);
  const bool changed = m.repair.changed() || m.dropped_unused_vertices > 0;
  std::string human =
      !changed ? in + ": nothing to repair; written to " + out + "\n" : in + ": repaired and written to " + out + "\n";
  finish(as_json, j, human);
  return 0;
}

}  // namespace

MESHPROC_COMMAND("repair", "repair a mesh and write it", cmd_repair, 20);

}  // namespace fires::meshproc
