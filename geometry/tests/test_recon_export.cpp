// Files of the reconstruction: the surface (OBJ/OFF/PLY, quads kept, curvature as PLY quality), the
// control mesh with OpenSubdiv crease tags, the network OBJ input form.
#include <doctest/doctest.h>

#include <cstdio>
#include <cstring>
#include <filesystem>

#include "fires/geometry/mesh_io.hpp"
#include "fires/geometry/reconstruction/catmull_clark.hpp"
#include "fires/geometry/reconstruction/example_networks.hpp"
#include "fires/geometry/reconstruction/export.hpp"
#include "fires/geometry/reconstruction/validation.hpp"
#include "fires/test/support.hpp"

using namespace fires::geometry;
namespace fs = std::filesystem;

TEST_CASE("surface files keep quads; PLY carries the quality; a failed write leaves no file") {
  fires::test::TempDir dir;
  const ControlMesh s = catmull_clark(unit_cube_cage(), 2);
  std::vector<double> quality(s.points.size());
  for (std::size_t i = 0; i < quality.size(); ++i) quality[i] = 0.5 * i;
  for (const char* ext : {".obj", ".off", ".ply"}) {
    CAPTURE(std::string(ext));
    const std::string path = dir / (std::string("s") + ext);
    write_surface(s, path, quality);
    const PolygonSoup soup = read_polygon_soup(path);
    REQUIRE(soup.points.size() == s.points.size());
    REQUIRE(soup.faces.size() == static_cast<std::size_t>(s.num_faces()));
    for (int f = 0; f < s.num_faces(); ++f)
      CHECK(soup.faces[f] == std::vector<int>(s.face(f).begin(), s.face(f).end()));
    // (OpenMesh's reader keeps float precision; the files hold 17 digits or doubles.)
    for (std::size_t i = 0; i < s.points.size(); ++i) CHECK((soup.points[i] - s.points[i]).norm() < 1e-6);
  }
  const std::string obj = fires::test::read_file(dir / "s.obj");
  char expected[96];
  std::snprintf(expected, sizeof expected, "v %.17g %.17g %.17g\n", s.points[5][0], s.points[5][1], s.points[5][2]);
  CHECK(obj.find(expected) != std::string::npos);
  const std::string ply = fires::test::read_file(dir / "s.ply");
  CHECK(ply.find("property float quality") != std::string::npos);
  // The last vertex's quality sits just before the face list: x, y, z doubles then the float.
  const std::size_t header = ply.find("end_header\n") + 11;
  float q = 0;
  std::memcpy(&q, ply.data() + header + (s.points.size() - 1) * 28 + 24, 4);
  CHECK(q == doctest::Approx(quality.back()));
  CHECK_THROWS_AS(write_surface(s, dir / "s.stl"), MeshInputError);
  CHECK_THROWS_AS(write_surface(s, dir / "missing/s.obj"), MeshInputError);
  CHECK_THROWS_AS(write_surface(s, dir / "q.ply", {1.0}), std::invalid_argument);
  CHECK(!fs::exists(dir / "s.stl"));
  CHECK(!fs::exists(dir / "q.ply"));
}

TEST_CASE("the control mesh OBJ round-trips its crease and corner tags") {
  fires::test::TempDir dir;
  ControlMesh cage = unit_cube_cage();
  cage.creases = {{4, 5, kInfinitelySharp}, {5, 7, 2.5}};
  cage.corners = {{0, kInfinitelySharp}};
  write_control_mesh_obj(cage, dir / "cage.obj");
  const std::string text = fires::test::read_file(dir / "cage.obj");
  CHECK(text.find("t crease 2/1/0 4 5 10\n") != std::string::npos);
  CHECK(text.find("t crease 2/1/0 5 7 2.5\n") != std::string::npos);
  CHECK(text.find("t corner 1/1/0 0 10\n") != std::string::npos);
  const ControlMesh back = read_control_mesh_obj(dir / "cage.obj");
  CHECK(back.face_vertices == cage.face_vertices);
  CHECK(back.points == cage.points);
  REQUIRE(back.creases.size() == 2u);
  CHECK(back.creases[1].sharpness == 2.5);
  REQUIRE(back.corners.size() == 1u);
  fires::test::write_file(dir / "bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nt crease 2/1/0 0 x 1\n");
  CHECK_THROWS_WITH_AS(read_control_mesh_obj(dir / "bad.obj"), doctest::Contains("line 5"), MeshInputError);
}

TEST_CASE("the network OBJ input form round-trips the network (faces, polylines, sharpness)") {
  fires::test::TempDir dir;
  const PolylineMesh net = box_network(2.0, box_top_face_edges(), 7);
  fires::test::write_file(dir / "net.obj", network_obj(net));
  const PolylineMesh back = read_network_obj(dir / "net.obj");
  CHECK(back.validate().ok);
  CHECK(back.n_vertices() == net.n_vertices());
  CHECK(back.n_edges() == net.n_edges());
  CHECK(back.n_faces() == net.n_faces());
  int sharp = 0;
  for (const auto& e : back.edges()) {
    sharp += back.curve(e.curve).sharpness == 1.0f;
    CHECK(back.polyline(e.polyline).points.size() == 7u);
  }
  CHECK(sharp == 4);
  // A face side without an 'l' line gets a straight polyline; a stray polyline is refused.
  fires::test::write_file(dir / "faces_only.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n");
  const PolylineMesh quad = read_network_obj(dir / "faces_only.obj");
  CHECK(quad.n_edges() == 4u);
  fires::test::write_file(dir / "stray.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 5 5 5\nf 1 2 3 4\nl 1 5\n");
  CHECK_THROWS_AS(read_network_obj(dir / "stray.obj"), MeshInputError);
  CHECK_THROWS_WITH_AS(read_network_obj(dir / "absent.obj"), doctest::Contains("absent.obj"), MeshInputError);
}
