#include "fires/geometry/reconstruction/validation.hpp"

#include <chrono>

#include "fires/geometry/mesh_measures.hpp"
#include "fires/geometry/metrics.hpp"
#include "fires/geometry/reconstruction/catmull_clark.hpp"

namespace fires::geometry {

namespace {

// One-sided vertex-to-surface distances both ways between `surface` and the fine mesh.
ValidationRow measure(const ControlMesh& fine_mesh, const ControlMesh& surface_mesh, const std::string& label) {
  const TriMesh fine = to_trimesh(fine_mesh), surface = to_trimesh(surface_mesh);
  const double diagonal = bounding_box_diagonal(fine);
  const DistanceStats a = vertex_to_surface_distance(surface, fine), b = vertex_to_surface_distance(fine, surface);
  ValidationRow row;
  row.label = label;
  row.surface_faces = surface_mesh.num_faces();
  row.surface_to_fine_mean = a.mean / diagonal;
  row.surface_to_fine_max = a.max / diagonal;
  row.fine_to_surface_mean = b.mean / diagonal;
  row.fine_to_surface_max = b.max / diagonal;
  return row;
}

}  // namespace

ValidationRow validate_reconstruction(const SyntheticNetwork& input, const ReconstructionOptions& options,
                                      const std::string& label) {
  const Reconstruction r = reconstruct(input.network, options);
  ValidationRow row = measure(input.fine, r.surface, label);
  row.method = to_string(options.method);
  row.subdivision = to_string(options.subdivision);
  row.seconds = r.stats.seconds;
  return row;
}

ValidationRow limit_surface_row(const SyntheticNetwork& input) {
  const auto start = std::chrono::steady_clock::now();
  CatmullClarkOptions o;
  o.project_to_limit = true;
  const ControlMesh limit = refine_catmull_clark(input.coarse, input.levels + 2, o).mesh;
  ValidationRow row = measure(input.fine, limit, "CC limit of the cage (floor)");
  row.method = "reference";
  row.subdivision = "cc limit";
  row.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return row;
}

std::vector<ValidationRow> validation_table(const SyntheticNetwork& input, int steps,
                                            const ReconstructionOptions& base) {
  std::vector<ValidationRow> rows;
  const std::pair<const char*, const char*> v1[] = {
      {"V1 CC", "cc"}, {"V1 NULISS", "nuliss"}, {"V1 NULISSmod", "nulissmod"}};
  for (const auto& [label, sub] : v1) {
    ReconstructionOptions o = base;
    o.method = ReconstructionMethod::V1;
    o.subdivision = parse_subdivision(sub, steps);
    rows.push_back(validate_reconstruction(input, o, label));
  }
  ReconstructionOptions o = base;
  o.method = ReconstructionMethod::V2;
  o.subdivision.steps = steps;
  rows.push_back(validate_reconstruction(input, o, "V2"));
  return rows;
}

ControlMesh unit_cube_cage() {
  ControlMesh m;
  for (int i = 0; i < 8; ++i) m.points.emplace_back(i & 1 ? 1 : -1, i & 2 ? 1 : -1, i & 4 ? 1 : -1);
  m.add_face({0, 2, 3, 1});
  m.add_face({4, 5, 7, 6});
  m.add_face({0, 1, 5, 4});
  m.add_face({2, 6, 7, 3});
  m.add_face({0, 4, 6, 2});
  m.add_face({1, 3, 7, 5});
  return m;
}

}  // namespace fires::geometry
