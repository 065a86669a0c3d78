// Catmull–Clark with creases, darts and corners through OpenSubdiv (§6.3), limit masks and the
// interpolating cage, and the sharpness mapping of sharpness.hpp (eq. 6.5's S(X_i)).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>

#include "fires/geometry/reconstruction/catmull_clark.hpp"
#include "fires/geometry/reconstruction/sharpness.hpp"

using namespace fires::geometry;

namespace {

// The cube [-1, 1]^3 as 8 vertices and 6 outward quads.
ControlMesh unit_cube() {
  ControlMesh m;
  for (int i = 0; i < 8; ++i) m.points.emplace_back(i & 1 ? 1 : -1, i & 2 ? 1 : -1, i & 4 ? 1 : -1);
  m.add_face({0, 2, 3, 1});  // z = -1
  m.add_face({4, 5, 7, 6});  // z = +1
  m.add_face({0, 1, 5, 4});  // y = -1
  m.add_face({2, 6, 7, 3});  // y = +1
  m.add_face({0, 4, 6, 2});  // x = -1
  m.add_face({1, 3, 7, 5});  // x = +1
  return m;
}

void make_all_edges_sharp(ControlMesh& m) {
  for (const auto& [a, b] : control_mesh_edges(m)) m.creases.push_back({a, b, kInfinitelySharp});
}

double linf(const Vec3& p) { return std::max({std::abs(p[0]), std::abs(p[1]), std::abs(p[2])}); }

// A 5 x 5 vertex grid in z = 0 with the middle row (y = 2) raised to z = 1: a ridge.
ControlMesh ridge_grid() {
  ControlMesh m;
  for (int j = 0; j < 5; ++j)
    for (int i = 0; i < 5; ++i) m.points.emplace_back(i, j, j == 2 ? 1.0 : 0.0);
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) m.add_face({j * 5 + i, j * 5 + i + 1, (j + 1) * 5 + i + 1, (j + 1) * 5 + i});
  return m;
}

Vec3 face_normal(const ControlMesh& m, int f) {
  const auto loop = m.face(f);
  Vec3 n(0, 0, 0);
  for (std::size_t k = 0; k < loop.size(); ++k) n += cross(m.points[loop[k]], m.points[loop[(k + 1) % loop.size()]]);
  return n.normalized();
}

}  // namespace

TEST_CASE("a cube whose 12 edges are sharp stays the cube under any number of Catmull-Clark steps") {
  ControlMesh cube = unit_cube();
  make_all_edges_sharp(cube);
  for (int levels = 1; levels <= 5; ++levels) {
    const Refinement r = refine_catmull_clark(cube, levels);
    CHECK(r.mesh.num_faces() == 6 * (1 << (2 * levels)));
    double worst = 0;
    for (const auto& p : r.mesh.points) worst = std::max(worst, std::abs(linf(p) - 1.0));
    CHECK(worst < 1e-9);
    // Corners stay put, crease vertices stay on the straight edges (two coordinates at ±1).
    for (int v = 0; v < 8; ++v) CHECK((r.mesh.points[r.vertex_image[v]] - cube.points[v]).norm() < 1e-12);
    for (const auto& c : r.mesh.creases) {
      CHECK(c.sharpness == kInfinitelySharp);
      for (int v : {c.a, c.b}) {
        const Vec3& p = r.mesh.points[v];
        int on = 0;
        for (int k = 0; k < 3; ++k) on += std::abs(std::abs(p[k]) - 1.0) < 1e-9;
        CHECK(on >= 2);
      }
    }
    // Every face stays in its cube side (planar to 1e-9).
    for (int f = 0; f < r.mesh.num_faces(); ++f) {
      const Vec3 n = face_normal(r.mesh, f);
      CHECK(linf(n) > 1 - 1e-9);
    }
  }
  // The cage of OpenSubdiv's own tools: a cube refined to level 3 gives 384 faces.
  CHECK(catmull_clark(unit_cube(), 3).num_faces() == 384);
}

TEST_CASE("a smooth cube shrinks, a tagged corner vertex stays put") {
  ControlMesh cube = unit_cube();
  const ControlMesh smooth = catmull_clark(cube, 3);
  for (const auto& p : smooth.points) CHECK(linf(p) < 1.0 - 1e-3);
  cube.corners.push_back({7, kInfinitelySharp});
  const Refinement r = refine_catmull_clark(cube, 4);
  CHECK((r.mesh.points[r.vertex_image[7]] - cube.points[7]).norm() < 1e-12);
  CHECK((r.mesh.points[r.vertex_image[0]] - cube.points[0]).norm() > 0.1);
  // The corner tag is carried to the refined mesh, so further steps keep it.
  const ControlMesh again = catmull_clark(r.mesh, 2);
  CHECK(std::any_of(again.points.begin(), again.points.end(),
                    [&](const Vec3& p) { return (p - cube.points[7]).norm() < 1e-12; }));
}

TEST_CASE("a dart fades along its curve") {
  // Ridge edges sharp from x = 0 to x = 2; the vertex (2, 2) ends the sharp curve: a dart.
  ControlMesh m = ridge_grid();
  for (int i = 0; i < 2; ++i) m.creases.push_back({10 + i, 11 + i, kInfinitelySharp});
  const auto feature = classify_vertices(m);
  CHECK(feature[12] == VertexFeature::Dart);
  CHECK(feature[11] == VertexFeature::Crease);
  CHECK(feature[10] == VertexFeature::Dart);  // the sharp curve's other end, on the boundary
  CHECK(feature[13] == VertexFeature::Smooth);
  const int levels = 4;
  const ControlMesh fine = catmull_clark(m, levels);
  // The crease angle across the ridge (angle between the normals of the faces either side of each
  // ridge edge) as a function of x: large where the curve is sharp, fading to the smooth value at
  // the dart, nearly flat-continuous beyond it.
  const double h = 1.0 / (1 << levels);
  std::vector<std::pair<double, double>> angle_at;  // (x of the edge midpoint, angle)
  std::map<std::pair<int, int>, std::vector<int>> faces_of_edge;
  for (int f = 0; f < fine.num_faces(); ++f) {
    const auto loop = fine.face(f);
    for (std::size_t k = 0; k < 4; ++k) faces_of_edge[std::minmax(loop[k], loop[(k + 1) % 4])].push_back(f);
  }
  for (const auto& [e, fs] : faces_of_edge) {
    const Vec3 &a = fine.points[e.first], &b = fine.points[e.second];
    if (fs.size() != 2 || std::abs(a[1] - 2) > 1e-9 || std::abs(b[1] - 2) > 1e-9) continue;
    const double cosine = std::clamp(dot(face_normal(fine, fs[0]), face_normal(fine, fs[1])), -1.0, 1.0);
    angle_at.push_back({0.5 * (a[0] + b[0]), std::acos(cosine) * 180 / M_PI});
  }
  std::sort(angle_at.begin(), angle_at.end());
  REQUIRE(angle_at.size() == 4u << levels);
  auto angle_near = [&](double x) {
    return std::min_element(angle_at.begin(), angle_at.end(),
                            [&](const auto& p, const auto& q) { return std::abs(p.first - x) < std::abs(q.first - x); })
        ->second;
  };
  MESSAGE("ridge crease angle (deg) at x = 0.5, 1.5, 1.97, 2.03, 3: ", angle_near(0.5), " ", angle_near(1.5), " ",
          angle_near(2 - h / 2), " ", angle_near(2 + h / 2), " ", angle_near(3));
  CHECK(angle_near(0.5) > 89);  // sharp part: the two flanks meet at 90°
  CHECK(angle_near(1.0) > 60);
  CHECK(angle_near(2 - h / 2) < angle_near(1.5));  // fading toward the dart
  CHECK(angle_near(2 + h / 2) < 0.5 * angle_near(1.5));
  CHECK(angle_near(3) < 10);  // smooth part: only the refinement's polygonal angle
}

TEST_CASE("curve sharpness maps to OpenSubdiv's 0-10 and to S(X_i)") {
  CHECK(opensubdiv_sharpness(0) == 0);
  CHECK(opensubdiv_sharpness(1) == kInfinitelySharp);
  CHECK(opensubdiv_sharpness(0.3) == doctest::Approx(3));
  CHECK_THROWS_AS(opensubdiv_sharpness(1.5), std::invalid_argument);
  CHECK_THROWS_AS(opensubdiv_sharpness(std::nan("")), std::invalid_argument);
  CHECK(curve_sharpness_from_opensubdiv(25) == 1);
  ControlMesh cube = unit_cube();
  // Sharp: the top face's four edges and the vertical edge 3-7; S = 3 at 7 (corner), 2 at the
  // other top corners (crease), 1 at 3 (dart), 0 elsewhere.
  for (const auto& [a, b] : std::vector<std::pair<int, int>>{{4, 5}, {5, 7}, {7, 6}, {6, 4}, {3, 7}})
    cube.creases.push_back({a, b, kInfinitelySharp});
  const auto S = vertex_sharpness(cube);
  const auto feature = classify_vertices(cube);
  CHECK(S[7] == 3);
  CHECK(feature[7] == VertexFeature::Corner);
  for (int v : {4, 5, 6}) CHECK((S[v] == 2 && feature[v] == VertexFeature::Crease));
  CHECK((S[3] == 1 && feature[3] == VertexFeature::Dart));
  for (int v : {0, 1, 2}) CHECK((S[v] == 0 && feature[v] == VertexFeature::Smooth));
  // Semi-sharp: S sums the curve sharpness, the class counts the tagged edges.
  cube.creases.push_back({0, 1, 5.0});
  CHECK(vertex_sharpness(cube)[0] == doctest::Approx(0.5));
  CHECK(classify_vertices(cube)[0] == VertexFeature::Dart);
}

TEST_CASE("limit masks and the interpolating cage") {
  ControlMesh cube = unit_cube();
  const ControlMesh level1 = catmull_clark(cube, 1);
  const SparseMatrix M = limit_matrix(level1);
  for (int i = 0; i < M.rows(); ++i) CHECK(Eigen::VectorXd(M.row(i)).sum() == doctest::Approx(1).epsilon(1e-12));
  // Refining and projecting to the limit is consistent with the limit positions of the cage.
  const auto limit = limit_positions(level1);
  const Refinement projected = refine_catmull_clark(level1, 2, {.project_to_limit = true});
  for (int v = 0; v < level1.num_vertices(); ++v)
    CHECK((projected.mesh.points[projected.vertex_image[v]] - limit[v]).norm() < 1e-12);
  // The interpolating cage's limit surface passes through the given points.
  const ControlMesh cage = interpolating_cage(level1);
  const auto through = limit_positions(cage);
  double worst = 0;
  for (int v = 0; v < level1.num_vertices(); ++v) worst = std::max(worst, (through[v] - level1.points[v]).norm());
  CHECK(worst < 1e-12);
  CHECK_THROWS_AS(limit_matrix(ControlMesh{}), MeshInputError);
}

TEST_CASE("bad cages are refused with one sentence") {
  ControlMesh m = unit_cube();
  m.add_face({0, 1, 2});  // 0-1 traversed twice the same way? (0,2,3,1) has 1->0; (0,1,5,4) 0->1; this adds 0->1 again
  CHECK_THROWS_AS(catmull_clark(m, 1), MeshInputError);
  ControlMesh bad_crease = unit_cube();
  bad_crease.creases.push_back({0, 7, kInfinitelySharp});
  CHECK_THROWS_WITH_AS(catmull_clark(bad_crease, 1), doctest::Contains("not an edge"), MeshInputError);
  CHECK_THROWS_AS(catmull_clark(unit_cube(), -1), std::invalid_argument);
}
