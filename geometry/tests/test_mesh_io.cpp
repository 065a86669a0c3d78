// Mesh IO and validation: round trips through every format, atomic writes, every blocking
// defect detected on small hand-made soups and on the shared real meshes, repair results.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "fires/geometry/mesh_io.hpp"
#include "fires/geometry/mesh_validation.hpp"
#include "fires/geometry/primitives.hpp"
#include "fires/test/support.hpp"

namespace fs = std::filesystem;
using namespace fires::geometry;
using fires::test::TempDir;

namespace {

PolygonSoup two_triangles() {  // a square split along its diagonal
  return {{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, {{0, 1, 2}, {0, 2, 3}}};
}

std::size_t files_in(const std::string& dir) {
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(dir)) (void)e, ++n;
  return n;
}

std::string mesh_path(const std::string& name) { return fires::test::shared_dir() + "/meshes/" + name; }

}  // namespace

TEST_CASE("every format round-trips the icosphere, ascii and binary") {
  TempDir dir;
  const TriMesh sphere = make_icosphere(2, 1.5);
  struct Case {
    std::string name;
    bool binary;
  };
  for (const Case& c : {Case{"s.obj", false}, Case{"s.off", false}, Case{"s.ply", false}, Case{"sb.ply", true},
                        Case{"s.stl", false}, Case{"sb.stl", true}}) {
    CAPTURE(c.name);
    const std::string path = dir / c.name;
    write_mesh(sphere, path, {.binary = c.binary});
    const LoadedTriMesh back = load_trimesh(path);
    CHECK(back.mesh.n_vertices() == sphere.n_vertices());
    CHECK(back.mesh.n_faces() == sphere.n_faces());
    CHECK(back.result.ok());
    CHECK(back.result.genus == 0);
    CHECK(back.result.closed());
    if (c.name.find(".stl") == std::string::npos) {  // STL does not keep vertex order
      double worst = 0;
      for (const auto vh : sphere.vertices()) worst = std::max(worst, (sphere.point(vh) - back.mesh.point(vh)).norm());
      CHECK(worst < 1e-6);  // float-precision formats
    }
  }
  CHECK(files_in(dir.path()) == 6);  // no temp files left behind
}

TEST_CASE("writes are atomic: a failed write leaves no file and keeps an existing one") {
  TempDir dir;
  const TriMesh sphere = make_icosphere(1);
  CHECK_THROWS_AS(write_mesh(sphere, dir / "missing-folder/out.off"), MeshInputError);
  CHECK_THROWS_AS(write_mesh(sphere, dir / "out.xyz"), MeshInputError);
  CHECK(files_in(dir.path()) == 0);

  // STL cannot hold polygons: the writer refuses before touching the existing file.
  fires::test::write_file(dir / "keep.stl", "existing content");
  PolyMesh quad;
  std::vector<PolyMesh::VertexHandle> v;
  for (Vec3 p : {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0)}) v.push_back(quad.add_vertex(p));
  quad.add_face(v);
  CHECK_THROWS_AS(write_mesh(quad, dir / "keep.stl"), MeshInputError);
  CHECK(fires::test::read_file(dir / "keep.stl") == "existing content");
  CHECK(files_in(dir.path()) == 1);
}

TEST_CASE("unreadable files are refused with a sentence naming the file") {
  TempDir dir;
  fires::test::write_file(dir / "empty.obj", "");
  fires::test::write_file(dir / "junk.off", "this is not an OFF file\n");
  for (const std::string& p : {dir / "empty.obj", dir / "nothere.ply", dir / "junk.off", dir / "mesh.xyz"}) {
    CAPTURE(p);
    try {
      (void)read_polygon_soup(p);
      FAIL("no error");
    } catch (const MeshInputError& e) {
      const std::string what = e.what();
      CHECK(what.find(p) == 0);
      CHECK(what.back() == '.');
      CHECK(what.find('\n') == std::string::npos);
    }
  }
  CHECK_THROWS_WITH_AS(read_polygon_soup(dir / "empty.obj"), doctest::Contains("empty"), MeshInputError);
}

TEST_CASE("a truncated binary PLY is detected") {
  TempDir dir;
  write_mesh(make_icosphere(3), dir / "full.ply", {.binary = true});
  const std::string bytes = fires::test::read_file(dir / "full.ply");
  for (std::size_t cut : {bytes.size() - 7, bytes.size() / 2, bytes.size() - 4000}) {
    CAPTURE(cut);
    fires::test::write_file(dir / "cut.ply", bytes.substr(0, cut));
    CHECK_THROWS_WITH_AS(read_polygon_soup(dir / "cut.ply"), doctest::Contains("truncated"), MeshInputError);
  }
}

TEST_CASE("NaN and infinite coordinates are refused, and repaired by dropping them") {
  TempDir dir;
  fires::test::write_file(dir / "nan.obj",
                          "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv nan 0.5 0.5\nf 1 2 3\nf 1 3 4\nf 3 5 4\n");
  const PolygonSoup soup = read_polygon_soup(dir / "nan.obj");
  REQUIRE(soup.points.size() == 5);
  const ValidationReport r = validate(soup);
  CHECK(r.nonfinite_vertices == 1);
  CHECK_FALSE(r.ok());
  CHECK_THROWS_WITH_AS(load_trimesh(dir / "nan.obj"), doctest::Contains("NaN"), MeshInputError);
  const LoadedTriMesh fixed = load_trimesh(dir / "nan.obj", {.repair = true});
  CHECK(fixed.mesh.n_vertices() == 4);
  CHECK(fixed.mesh.n_faces() == 2);
  CHECK(fixed.repair.removed_nonfinite_vertices == 1);
  CHECK(fixed.repair.removed_faces_at_nonfinite == 1);

  // The same defect in OFF, ASCII PLY and binary PLY.
  fires::test::write_file(dir / "nan.off",
                          "OFF\n5 3 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n-nan 0.5 0.5\n3 0 1 2\n3 0 2 3\n3 2 4 3\n");
  fires::test::write_file(
      dir / "nan.ply",
      "ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 3\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0\n1 0 0\n1 1 0\n0 1 0\n0.5 inf 0.5\n3 0 1 2\n3 0 2 3\n3 2 4 3\n");
  TriMesh with_nan = make_icosphere(1);
  with_nan.set_point(TriMesh::VertexHandle(7), Vec3(0, std::nan(""), 0));
  write_mesh(with_nan, dir / "nanb.ply", {.binary = true});
  for (const char* name : {"nan.off", "nan.ply", "nanb.ply"}) {
    CAPTURE(name);
    const ValidationReport rn = validate(read_polygon_soup(dir / name));
    CHECK(rn.nonfinite_vertices == 1);
    CHECK(rn.invalid_faces == 0);  // no index shifted
    CHECK_THROWS_WITH_AS(load_trimesh(dir / name), doctest::Contains("NaN"), MeshInputError);
    CHECK(load_trimesh(dir / name, {.repair = true}).result.ok());
  }

  PolygonSoup inf = two_triangles();
  inf.points[2][1] = std::numeric_limits<double>::infinity();
  CHECK(validate(inf).nonfinite_vertices == 1);
}

TEST_CASE("every blocking defect is counted on small soups") {
  SUBCASE("clean square") {
    const ValidationReport r = validate(two_triangles());
    CHECK(r.ok());
    CHECK(r.boundary_edges == 4);
    CHECK(r.boundary_loops == 1);
    CHECK(r.components == 1);
    CHECK(r.euler_characteristic == 1);
    CHECK(r.genus == 0);
  }
  SUBCASE("unused vertex") {
    PolygonSoup s = two_triangles();
    s.points.push_back({5, 5, 5});
    CHECK(validate(s).unused_vertices == 1);
    const RepairReport rep = repair(s);
    CHECK(rep.removed_unused_vertices == 1);
    CHECK(validate(s).ok());
  }
  SUBCASE("out-of-range index, short face, repeated vertex, duplicate") {
    PolygonSoup s = two_triangles();
    s.faces.push_back({0, 1, 9});
    s.faces.push_back({0, 1});
    s.faces.push_back({0, 0, 1});
    s.faces.push_back({2, 0, 1});  // same vertex set as face 0
    const ValidationReport r = validate(s);
    CHECK(r.invalid_faces == 2);
    CHECK(r.degenerate_faces == 1);
    CHECK(r.duplicate_faces == 1);
    const RepairReport rep = repair(s);
    CHECK(rep.removed_invalid_faces == 2);
    CHECK(rep.removed_degenerate_faces == 1);
    CHECK(rep.removed_duplicate_faces == 1);
    CHECK(validate(s).ok());
    CHECK(s.faces.size() == 2);
  }
  SUBCASE("non-manifold edge: three triangles on one edge") {
    PolygonSoup s{{{0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}, {0.5, -1, 0}, {0.5, 0, 1}}, {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}}};
    const ValidationReport r = validate(s);
    CHECK(r.non_manifold_edges == 1);
    CHECK_FALSE(r.ok());
    const RepairReport rep = repair(s);
    CHECK(rep.changed());
    const ValidationReport after = validate(s);
    CHECK(after.ok());
    CHECK(after.non_manifold_edges == 0);
    CHECK_NOTHROW(build_trimesh(s));
  }
  SUBCASE("bowtie vertex: two triangles touching at one vertex") {
    PolygonSoup s{{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-1, 0, 0}, {-1, -1, 0}}, {{0, 1, 2}, {0, 3, 4}}};
    CHECK(validate(s).non_manifold_vertices == 1);
    const RepairReport rep = repair(s);
    CHECK(rep.split_vertices == 1);
    CHECK(s.points.size() == 6);
    CHECK(validate(s).ok());
  }
  SUBCASE("one flipped face") {
    PolygonSoup s = two_triangles();
    s.faces[1] = {0, 3, 2};
    CHECK(validate(s).inconsistent_edges == 1);
    const RepairReport rep = repair(s);
    CHECK(rep.reoriented_faces == 1);
    CHECK(validate(s).ok());
    CHECK(s.faces[0] == std::vector<int>{0, 1, 2});  // the majority orientation is kept
  }
  SUBCASE("zero-area face is a warning, removed by repair") {
    PolygonSoup s = two_triangles();
    s.points.push_back({1, 2, 0});
    s.faces.push_back({2, 1, 4});  // collinear with the square's right side, shares edge 1-2
    const ValidationReport r = validate(s);
    CHECK(r.zero_area_faces == 1);
    CHECK(r.ok());
    CHECK(r.warnings().size() == 2);  // zero area, boundary
    repair(s);
    CHECK(validate(s).zero_area_faces == 0);
  }
  SUBCASE("no faces at all") {
    PolygonSoup s{{{0, 0, 0}, {1, 0, 0}}, {}};
    CHECK_FALSE(validate(s).ok());
    CHECK_THROWS_AS(build_trimesh(s), MeshInputError);
  }
}

TEST_CASE("topology of analytic meshes") {
  TempDir dir;
  write_mesh(make_torus(2, 0.5, 24, 12), dir / "torus.off");
  const LoadedTriMesh torus = load_trimesh(dir / "torus.off");
  CHECK(torus.result.genus == 1);
  CHECK(torus.result.euler_characteristic == 0);
  write_mesh(make_grid(6, 5), dir / "grid.obj");
  const LoadedTriMesh grid = load_trimesh(dir / "grid.obj");
  CHECK(grid.result.boundary_loops == 1);
  CHECK(grid.result.boundary_edges == 2 * (5 + 4));
}

TEST_CASE("shared real meshes: the messy ones are refused or repaired, the genus ones counted") {
  if (fires::test::shared_dir().empty()) {
    MESSAGE("skipped: ../shared/meshes not found");
    return;
  }
  {
    const std::string p = mesh_path("cube_40k-nonmanifold.obj");
    CHECK_THROWS_WITH_AS(load_trimesh(p), doctest::Contains("38400 non-manifold edges"), MeshInputError);
    const LoadedTriMesh fixed = load_trimesh(p, {.repair = true});
    CHECK(fixed.input.non_manifold_edges == 38400);
    CHECK(fixed.result.ok());
    CHECK(fixed.repair.split_vertices > 0);
  }
  {
    // A scan's unused vertices change nothing about the surface: dropped by default, counted.
    const std::string p = mesh_path("bunny.obj");
    const LoadedTriMesh plain = load_trimesh(p);
    CHECK(plain.input.unused_vertices == 1113);
    CHECK(plain.dropped_unused_vertices == 1113);
    CHECK(plain.mesh.n_vertices() == 35947 - 1113);
    CHECK(plain.result.boundary_edges == 223);
    CHECK(plain.result.genus == 0);
    CHECK_FALSE(plain.repair.changed());
    CHECK_THROWS_WITH_AS(load_trimesh(p, {.drop_unused_vertices = false}), doctest::Contains("1113 unused vertices"),
                         MeshInputError);
    const LoadedTriMesh fixed = load_trimesh(p, {.repair = true, .drop_unused_vertices = false});
    CHECK(fixed.repair.removed_unused_vertices == 1113);
    CHECK(fixed.mesh.n_vertices() == 35947 - 1113);
  }
  {
    const LoadedTriMesh cow = load_trimesh(mesh_path("cow.obj"), {.repair = true});
    CHECK(cow.input.non_manifold_vertices == 1);
    CHECK(cow.result.euler_characteristic == 2);
  }
  for (auto [name, genus] :
       {std::pair{"rocker-arm.obj", 1}, std::pair{"3holes.off", 3}, std::pair{"fertility.off", 4}}) {
    CAPTURE(name);
    CHECK(load_trimesh(mesh_path(name)).result.genus == genus);
  }
  const LoadedTriMesh horse = load_trimesh(mesh_path("horse.ply"));  // binary PLY with normals
  CHECK(horse.mesh.n_vertices() == 48485);
  CHECK(horse.mesh.n_faces() == 96966);
}
