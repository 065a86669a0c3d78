// simplify-check — measures a simplified mesh against its original: the one-sided Hausdorff
// measures of thesis eqs. 2.101–2.104 (and the reverse direction), manifoldness, faces flipped
// against the original surface, and the smallest corner angles. Used by the simplify-table
// experiment and the simplify tests.
//   simplify-check --original A --simplified B [--json]
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "fires/geometry/simplify/hausdorff.hpp"

using namespace fires::geometry;

namespace {

struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Loaded {
  TriMesh mesh;
  std::size_t nonmanifold_faces = 0;
  std::size_t polygons = 0;
};

Loaded load(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError("'" + path + "' does not exist");
  Loaded l;
  PolyMesh poly;
  poly.request_face_status();
  if (!OpenMesh::IO::read_mesh(poly, path)) throw InputError("'" + path + "' could not be read as a mesh");
  std::vector<TriMesh::VertexHandle> map(poly.n_vertices());
  for (auto v : poly.vertices()) map[v.idx()] = l.mesh.add_vertex(poly.point(v));
  for (auto f : poly.faces()) {
    if (poly.status(f).fixed_nonmanifold()) ++l.nonmanifold_faces;
    std::vector<TriMesh::VertexHandle> vs;
    for (auto v : poly.fv_range(f)) vs.push_back(map[v.idx()]);
    if (vs.size() != 3) ++l.polygons;
    for (std::size_t k = 1; k + 1 < vs.size(); ++k)
      if (!l.mesh.add_face(vs[0], vs[k], vs[k + 1]).is_valid()) ++l.nonmanifold_faces;
  }
  l.mesh.update_normals();
  return l;
}

double min_angle(const TriMesh& m, TriMesh::FaceHandle f) {
  Vec3 p[3];
  int k = 0;
  for (auto v : m.fv_range(f)) {
    p[k] = m.point(v);
    if (++k == 3) break;
  }
  double best = M_PI;
  for (int i = 0; i < 3; ++i) {
    const Vec3 u = p[(i + 1) % 3] - p[i], w = p[(i + 2) % 3] - p[i];
    const double a = std::atan2((u % w).norm(), OpenMesh::dot(u, w));
    best = std::min(best, a);
  }
  return best;
}

nlohmann::json stats(const DistanceStats& d) { return {{"max", d.max}, {"mean", d.mean}, {"rms", d.rms}}; }

}  // namespace

int main(int argc, char** argv) {
  std::string original, simplified;
  bool json = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::puts("usage: simplify-check --original A --simplified B [--json]\n"
                "Prints the one-sided Hausdorff measures (original vertices -> simplified surface,\n"
                "eqs. 2.101-2.104, and the reverse), manifoldness, faces whose normal opposes the\n"
                "original surface at their centroid, and the smallest corner angles (radians).");
      return 0;
    }
    if (a == "--json") json = true;
    else if (a == "--original" && i + 1 < argc) original = argv[++i];
    else if (a == "--simplified" && i + 1 < argc) simplified = argv[++i];
    else {
      std::fprintf(stderr, "simplify-check: unknown or incomplete option '%s' (try --help)\n", a.c_str());
      return 2;
    }
  }
  if (original.empty() || simplified.empty()) {
    std::fprintf(stderr, "simplify-check: --original and --simplified are required (try --help)\n");
    return 2;
  }
  try {
    const Loaded a = load(original), b = load(simplified);
    if (b.mesh.n_faces() == 0) throw InputError("'" + simplified + "' has no faces");
    const SymmetricDistance d = hausdorff_symmetric(a.mesh, b.mesh);
    // Orientation against the original: the normal of the original face closest to each
    // simplified face's centroid.
    const TriangleTree tree(a.mesh);
    std::size_t flipped = 0, below_1deg = 0, boundary_edges = 0;
    double min_b = M_PI;
    for (auto f : b.mesh.faces()) {
      const Vec3 c = b.mesh.calc_face_centroid(f);
      const auto hit = tree.closest(c);
      const Vec3 n_orig = a.mesh.calc_face_normal(tree.face_handle(hit.triangle));
      if (OpenMesh::dot(n_orig, b.mesh.calc_face_normal(f)) < 0) ++flipped;
      const double ma = min_angle(b.mesh, f);
      min_b = std::min(min_b, ma);
      if (ma < M_PI / 180.0) ++below_1deg;
    }
    double min_a = M_PI;
    for (auto f : a.mesh.faces()) min_a = std::min(min_a, min_angle(a.mesh, f));
    for (auto e : b.mesh.edges())
      if (b.mesh.is_boundary(e)) ++boundary_edges;
    std::size_t complex_vertices = 0;
    for (auto v : b.mesh.vertices())
      if (!b.mesh.is_manifold(v)) ++complex_vertices;
    const bool manifold = b.nonmanifold_faces == 0 && complex_vertices == 0;
    nlohmann::json j = {{"original", original},
                        {"simplified", simplified},
                        {"faces", b.mesh.n_faces()},
                        {"edges", b.mesh.n_edges()},
                        {"vertices", b.mesh.n_vertices()},
                        {"hausdorff", stats(d.forward)},
                        {"hausdorff_backward", stats(d.backward)},
                        {"hausdorff_symmetric_max", d.max},
                        {"manifold", manifold},
                        {"nonmanifold_faces", b.nonmanifold_faces},
                        {"boundary_edges", boundary_edges},
                        {"flipped_faces", flipped},
                        {"min_angle", min_b},
                        {"min_angle_original", min_a},
                        {"faces_below_1deg", below_1deg}};
    std::printf("hausdorff max=%.9g mean=%.9g rms=%.9g\n", d.forward.max, d.forward.mean, d.forward.rms);
    std::printf("manifold=%s flipped=%zu min_angle=%.4f deg (original %.4f deg) below_1deg=%zu\n",
                manifold ? "yes" : "no", flipped, min_b * 180 / M_PI, min_a * 180 / M_PI, below_1deg);
    if (json) std::printf("%s\n", j.dump().c_str());
    return 0;
  } catch (const InputError& e) {
    std::fprintf(stderr, "simplify-check: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "simplify-check: internal error: %s\n", e.what());
    return 1;
  }
}
