// The CGAL 5.5 side of tools/bench/remeshing (built only by the bench script, EXCLUDE_FROM_ALL):
//   fires-bench-remesh-cgal remesh IN.off OUT.off ITERATIONS FEATURE_ANGLE_DEG
//       Polygon_mesh_processing::isotropic_remeshing at the input's mean edge length, with the sharp
//       edges (detect_sharp_edges) constrained and their corners (≠ 2 sharp edges) fixed; prints the
//       remeshing time in seconds.
//   fires-bench-remesh-cgal hausdorff A.off B.off
//       approximate_Hausdorff_distance A → B and B → A at 4000 samples per unit of area; prints
//       "A_TO_B B_TO_A" in mesh units; every random generator the sampling uses is seeded with 1, so
//       the same two meshes always measure the same.
// Exit codes: 0 success, 2 bad usage or unreadable input (one sentence on stderr), 1 failure.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/detect_features.h>
#include <CGAL/Polygon_mesh_processing/distance.h>
#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/Random.h>
#include <CGAL/Surface_mesh.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <string>

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Mesh = CGAL::Surface_mesh<Kernel::Point_3>;
namespace PMP = CGAL::Polygon_mesh_processing;

bool read(const std::string& path, Mesh& mesh) {
  std::ifstream in(path);
  if (!in || !(in >> mesh) || mesh.number_of_faces() == 0 || !CGAL::is_triangle_mesh(mesh)) {
    std::cerr << "fires-bench-remesh-cgal: " << path << ": not a readable triangle mesh in OFF format.\n";
    return false;
  }
  return true;
}

int remesh(const std::string& in, const std::string& out, unsigned iterations, double angle) {
  Mesh mesh;
  if (!read(in, mesh)) return 2;
  const auto t0 = std::chrono::steady_clock::now();
  double sum = 0;
  for (const auto e : mesh.edges()) sum += PMP::edge_length(mesh.halfedge(e), mesh);
  const double target = sum / static_cast<double>(mesh.number_of_edges());
  auto sharp = mesh.add_property_map<Mesh::Edge_index, bool>("e:sharp", false).first;
  auto fixed = mesh.add_property_map<Mesh::Vertex_index, bool>("v:fixed", false).first;
  if (angle > 0) PMP::detect_sharp_edges(mesh, angle, sharp);
  for (const auto v : mesh.vertices()) {
    int count = 0;
    for (const auto h : CGAL::halfedges_around_target(mesh.halfedge(v), mesh))
      if (sharp[mesh.edge(h)] || mesh.is_border(mesh.edge(h))) ++count;
    fixed[v] = count != 0 && count != 2;
  }
  PMP::isotropic_remeshing(faces(mesh), target, mesh,
                           CGAL::parameters::number_of_iterations(iterations)
                               .edge_is_constrained_map(sharp)
                               .vertex_is_constrained_map(fixed)
                               .protect_constraints(false));
  mesh.collect_garbage();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::ofstream os(out);
  os.precision(17);
  if (!(os << mesh)) {
    std::cerr << "fires-bench-remesh-cgal: " << out << ": cannot be written.\n";
    return 1;
  }
  std::printf("%.6f\n", seconds);
  return 0;
}

int hausdorff(const std::string& a_path, const std::string& b_path) {
  Mesh a, b;
  if (!read(a_path, a) || !read(b_path, b)) return 2;
  // The same pair of meshes must always measure the same. CGAL 5.5's sampler draws its face samples
  // from a generator seeded by `random_seed`, but its edge samples (Random_points_on_edge_list_graph_3)
  // from CGAL::get_default_random(), which is seeded from the clock: reset both before each direction.
  const auto np = CGAL::parameters::number_of_points_per_area_unit(4000).random_seed(1);
  CGAL::get_default_random() = CGAL::Random(1);
  const double ab = PMP::approximate_Hausdorff_distance<CGAL::Sequential_tag>(a, b, np);
  CGAL::get_default_random() = CGAL::Random(1);
  const double ba = PMP::approximate_Hausdorff_distance<CGAL::Sequential_tag>(b, a, np);
  std::printf("%.9g %.9g\n", ab, ba);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "";
  if (mode == "remesh" && argc == 6) return remesh(argv[2], argv[3], std::atoi(argv[4]), std::atof(argv[5]));
  if (mode == "hausdorff" && argc == 4) return hausdorff(argv[2], argv[3]);
  std::cerr
      << "usage: fires-bench-remesh-cgal remesh IN.off OUT.off ITERATIONS FEATURE_ANGLE_DEG | hausdorff A.off B.off\n";
  return 2;
}
