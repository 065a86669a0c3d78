// meshproc quality: the triangle-quality measures of a (remeshed) mesh, and with --reference the
// distances and the Table 2.3 measures against the mesh it was made from (§2.2.3).
#include "common.hpp"

#include <sstream>
#include <string>

#include "fires/geometry/mesh_measures.hpp"
#include "fires/geometry/remesh/remesh_metrics.hpp"

namespace fires::meshproc {
namespace {
using namespace fires::geometry;

int cmd_quality(int argc, char** argv) {
  CLI::App app{
      "Triangle quality of MESH: vertices, faces, smallest and largest angle, % of angles below 30 degrees, % of "
      "interior vertices of valence 6, and the smallest angle outside narrow feature sectors (sectors between sharp "
      "edges narrower than 25 degrees, where every triangulation has a small angle). With --reference REF: the "
      "one-sided distances both ways (vertices, edge midpoints and face centroids to the other surface) and the "
      "measures of Table 2.3 (Var(A), Delta H, Delta Var(E), Delta Var(A), Delta Var(H), mean distance)."};
  app.name("meshproc quality");
  std::string mesh_path, reference;
  double feature_angle = 44.0;
  bool repair = false, as_json = false;
  app.add_option("MESH", mesh_path, "mesh to judge")->required();
  app.add_option("--reference", reference, "the mesh MESH was made from");
  app.add_option("--feature-angle", feature_angle, "dihedral angle of a sharp edge, degrees (default 44)");
  app.add_flag("--repair", repair, "repair the inputs instead of refusing them");
  app.add_flag("--json", as_json, "print one JSON object as the last line");
  parse(app, argc, argv);
  if (!(feature_angle > 0 && feature_angle < 180)) throw UsageError("--feature-angle must lie between 0 and 180.");
  const LoadedTriMesh m = load(mesh_path, repair);
  const MeshQuality q = mesh_quality(m.mesh, feature_angle);
  json j = {{"file", mesh_path},
            {"vertices", q.vertices},
            {"faces", q.faces},
            {"min_angle_deg", q.min_angle_deg},
            {"max_angle_deg", q.max_angle_deg},
            {"angles_below_30_pct", q.below_30_pct},
            {"valence6_pct", q.valence6_pct},
            {"min_angle_outside_narrow_sectors_deg", q.min_angle_outside_sectors_deg},
            {"narrow_sectors", q.narrow_sectors},
            {"smallest_sector_deg", q.smallest_sector_deg}};
  std::ostringstream h;
  h << q.vertices << " vertices, " << q.faces << " faces; angles " << q.min_angle_deg << " to " << q.max_angle_deg
    << " deg, " << q.below_30_pct << " % below 30 deg; valence 6: " << q.valence6_pct << " % of interior vertices; "
    << q.narrow_sectors << " narrow feature sectors, smallest angle outside them " << q.min_angle_outside_sectors_deg
    << " deg\n";
  if (!reference.empty()) {
    const LoadedTriMesh r = load(reference, repair);
    const double diag = bounding_box_diagonal(r.mesh);
    const SampledDistance in_out = sampled_distance(r.mesh, m.mesh), out_in = sampled_distance(m.mesh, r.mesh);
    const RegularizationMetrics t = regularization_metrics(r.mesh, m.mesh);
    j.update({{"reference", reference},
              {"bbox_diagonal", diag},
              {"hausdorff_in_out", in_out.max},
              {"hausdorff_out_in", out_in.max},
              {"hausdorff_in_out_diagonal", diag > 0 ? in_out.max / diag : 0.0},
              {"hausdorff_out_in_diagonal", diag > 0 ? out_in.max / diag : 0.0},
              {"area_variance", t.area_variance},
              {"area_variance_input", t.area_variance_original},
              {"delta_h_pct", t.delta_h_pct},
              {"delta_var_e_pct", t.delta_var_e_pct},
              {"delta_var_a_pct", t.delta_var_a_pct},
              {"delta_var_h_pct", t.delta_var_h_pct},
              {"mean_distance", t.mean_distance},
              {"mean_distance_diagonal", t.mean_distance_diagonal},
              {"mean_distance_edge", t.mean_distance_edge}});
    h << "distance reference -> mesh: max " << in_out.max << ", mesh -> reference: max " << out_in.max
      << " (bounding-box diagonal " << diag << ")\n";
  }
  finish(as_json, j, h.str());
  return 0;
}

}  // namespace

MESHPROC_COMMAND("quality", "triangle quality and remeshing measures (against --reference)", cmd_quality, 47);

}  // namespace fires::meshproc
