// recon-table — the synthetic validation of thesis §7.2 as a table: for each coarse cage (the unit
// cube; ../shared/meshes/decimated-knight.off), k Catmull–Clark levels make the fine mesh and its
// polylines, and V1 CC, V1 NULISS, V1 NULISSmod and V2 reconstruct from (cage topology +
// polylines). Distances are one-sided vertex-to-surface both ways, in % of the fine mesh's
// bounding-box diagonal; for the cube the first row measures the cage's own Catmull–Clark limit
// surface the same way (the floor of the measure, README.md). Progress on stderr; --json prints the
// rows as one JSON object last.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <iostream>

#include "fires/args/parse.hpp"
#include "fires/geometry/mesh_io.hpp"
#include "fires/geometry/reconstruction/validation.hpp"

using namespace fires::geometry;

int main(int argc, char** argv) {
  CLI::App app{"The §7.2 validation table of the reconstruction (V1 CC, V1 NULISS, V1 NULISSmod, V2).", "recon-table"};
  int levels = 3, steps = 2, basic = -1;
  std::string knight;
  bool json = false;
  const char* shared = std::getenv("FIRES_SHARED_DIR");
  knight = std::string(shared ? shared : "../shared") + "/meshes/decimated-knight.off";
  app.add_option("--levels", levels, "Catmull-Clark levels of the fine mesh (k)")->check(CLI::Range(1, 5));
  app.add_option("--steps", steps, "subdivision steps after the Refined Mesh")->check(CLI::Range(0, 4));
  app.add_option("--basic-steps", basic, "V1 basic refinement steps S (-1: automatic)")->check(CLI::Range(-1, 4));
  app.add_option("--knight", knight, "the second cage (skipped with a note when missing)");
  app.add_flag("--json", json, "print the rows as one JSON object on the last line");
  if (const int code = fires::args::parse(app, argc, argv); code >= 0) return code;
  try {
    std::vector<std::pair<std::string, ControlMesh>> cases = {{"unit cube", unit_cube_cage()}};
    if (std::filesystem::exists(knight))
      cases.push_back({"decimated-knight", from_polygon_soup(read_polygon_soup(knight))});
    else
      std::cerr << "recon-table: " << knight << " not found, the knight row is skipped\n";
    ReconstructionOptions base;
    base.basic_refinement_steps = basic;
    nlohmann::json out = nlohmann::json::array();
    std::printf("| case | method | subdivision | faces | surface→fine mean | max | fine→surface mean | max | s |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|\n");
    for (const auto& [name, cage] : cases) {
      std::cerr << "recon-table: " << name << " (" << cage.num_faces() << " faces), " << levels << " levels\n";
      const SyntheticNetwork input = synthetic_network(cage, levels);
      std::vector<ValidationRow> rows;
      // The floor of the measure (the cage's own limit surface) where it is cheap: all-quad cages up
      // to 100 faces (the knight's has triangles and would need 10^6 faces).
      bool quads = cage.num_faces() <= 100;
      for (int f = 0; f < cage.num_faces(); ++f) quads &= cage.face_size(f) == 4;
      if (quads) rows.push_back(limit_surface_row(input));
      for (auto& r : validation_table(input, steps, base)) rows.push_back(std::move(r));
      for (const auto& r : rows) {
        std::printf("| %s | %s | %s | %d | %.4f %% | %.4f %% | %.4f %% | %.4f %% | %.2f |\n", name.c_str(),
                    r.label.c_str(), r.subdivision.c_str(), r.surface_faces, 100 * r.surface_to_fine_mean,
                    100 * r.surface_to_fine_max, 100 * r.fine_to_surface_mean, 100 * r.fine_to_surface_max, r.seconds);
        std::fflush(stdout);
        out.push_back({{"case", name},
                       {"method", r.label},
                       {"subdivision", r.subdivision},
                       {"faces", r.surface_faces},
                       {"surface_to_fine_mean", r.surface_to_fine_mean},
                       {"surface_to_fine_max", r.surface_to_fine_max},
                       {"fine_to_surface_mean", r.fine_to_surface_mean},
                       {"fine_to_surface_max", r.fine_to_surface_max},
                       {"seconds", r.seconds}});
      }
    }
    if (json) std::cout << nlohmann::json{{"rows", out}}.dump() << std::endl;
  } catch (const MeshInputError& e) {
    std::cerr << "recon-table: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "recon-table: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
