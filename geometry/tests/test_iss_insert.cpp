// Curve insertion (§5.1.1, §5.2.1): boundary creation, face splits, Fig. 5.7, the rule
// violations of Fig. 5.1 with their diagnostics (network untouched), snapping, noise tolerance.
#include <doctest/doctest.h>

#include "fires/geometry/iss/insert.hpp"
#include "iss_test_util.hpp"

using namespace fires::geometry;
using namespace fires::geometry::iss;
using namespace iss_test;

namespace {

const IssTolerances tol;

// A 0.2 m square boundary in z = 0 (four corners -> four polylines, one face).
PolylineMesh square() {
  auto r = insert_curve({}, {path({{0, 0, 0}, {0.2, 0, 0}, {0.2, 0.2, 0}, {0, 0.2, 0}, {0, 0, 0}})}, tol);
  return r.mesh;
}

std::string rejection(const PolylineMesh& m, const CurveInput& c, std::string* rule = nullptr) {
  try {
    insert_curve(m, c, tol);
  } catch (const IssRejection& e) {
    if (rule) *rule = e.rule();
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("the first closed curve becomes the boundary: corners, or three even splits for a circle") {
  const auto sq = square();
  require_valid(sq);
  CHECK(sq.n_vertices() == 4);
  CHECK(sq.n_edges() == 4);
  CHECK(sq.n_faces() == 1);
  for (const auto& v : sq.vertices()) CHECK(v.corner);
  const auto circ = insert_curve({}, {closed_circle({0, 0, 0}, 0.1, {1, 0, 0}, {0, 1, 0})}, tol);
  require_valid(circ.mesh);
  CHECK(circ.boundary);
  CHECK(circ.mesh.n_vertices() == 3);
  CHECK(circ.mesh.n_edges() == 3);
  CHECK(circ.mesh.n_faces() == 1);
  for (const auto& v : circ.mesh.vertices()) {
    CHECK_FALSE(v.corner);
    CHECK(std::abs(v.position.norm() - 0.1) < 1e-5);  // on a chord of the 400-point input
  }
  // The polylines lie on the circle (refit error far below the noise).
  for (const auto& p : circ.mesh.polylines())
    for (const auto& q : p.points) CHECK(std::abs(q.norm() - 0.1) < 2e-4);
  // An open first curve is refused.
  std::string rule;
  CHECK(rejection({}, {segment({0, 0, 0}, {0.1, 0, 0})}, &rule).find("first curve must be closed") !=
        std::string::npos);
  CHECK(rule == rules::kFirstCurveOpen);
}

TEST_CASE("a chord splits the square; Fig. 5.7: one curve crossing e0, e6, e3 -> two face splits") {
  auto m = square();
  const auto chord = insert_curve(m, {segment({0.1, 0, 0}, {0.1, 0.2, 0})}, tol);
  require_valid(chord.mesh);
  CHECK(chord.face_splits == 1);
  CHECK(chord.mesh.n_vertices() == 6);
  CHECK(chord.mesh.n_edges() == 7);
  CHECK(chord.mesh.n_faces() == 2);
  m = chord.mesh;
  // From the bottom edge (e0) in the right face across the chord (e6) to the left edge (e3).
  const auto r = insert_curve(m, {segment({0.15, 0, 0}, {0, 0.15, 0})}, tol);
  require_valid(r.mesh);
  CHECK(r.crossings == 3);
  CHECK(r.face_splits == 2);
  CHECK(r.mesh.n_vertices() == 9);
  CHECK(r.mesh.n_edges() == 12);
  CHECK(r.mesh.n_faces() == 4);
  CHECK(r.mesh.n_polylines() == 12);
  CHECK(r.mesh.curve_edges(r.curve).size() == 2);
  CHECK(r.mesh.stats().euler_characteristic == 1);
  CHECK(r.mesh.stats().consistently_oriented);
}

namespace {

PolylineMesh insert_all(std::vector<CurveInput> curves) {
  PolylineMesh m;
  for (std::size_t i = 0; i < curves.size(); ++i) {
    CAPTURE(i);
    InsertResult r;
    try {
      r = insert_curve(m, curves[i], tol);
    } catch (const IssRejection& e) {
      FAIL("curve " << i << " rejected: " << e.what());
    }
    require_valid(r.mesh);
    m = r.mesh;
  }
  return m;
}

void check_closed(const PolylineMesh& m, std::size_t v, std::size_t e, std::size_t f) {
  CHECK(m.n_vertices() == v);
  CHECK(m.n_edges() == e);
  CHECK(m.n_faces() == f);
  const auto s = m.stats();
  CHECK(s.euler_characteristic == 2);
  CHECK(s.boundary_loops == 0);
  CHECK(s.consistently_oriented);
  CHECK(s.components == 1);
}

}  // namespace

TEST_CASE("three orthogonal circles give the closed 8-face sphere network (two drawing orders)") {
  const double R = 0.1;
  const Vector3d o(0.05, -0.02, 0.6), X(1, 0, 0), Y(0, 1, 0), Z(0, 0, 1);
  SUBCASE("xy, xz, yz") {
    const auto m = insert_all({{closed_circle(o, R, X, Y, 400, 0.3)},
                               {closed_circle(o, R, X, Z, 400, 1.1)},
                               {closed_circle(o, R, Y, Z, 400, 2.0)}});
    check_closed(m, 6, 12, 8);
  }
  SUBCASE("yz reversed, xy, xz reversed") {
    const auto m = insert_all({{closed_circle(o, R, Z, Y, 360, 0.7)},
                               {closed_circle(o, R, X, Y, 420, 4.0)},
                               {closed_circle(o, R, Z, X, 380, 5.5)}});
    check_closed(m, 6, 12, 8);
  }
}

TEST_CASE("a box drawn as its bottom loop and strokes over it gives V=8, E=12, F=6 (two orders)") {
  const double a = 0.2, b = 0.16, h = 0.12;
  const Vector3d v0(0, 0, 0), v1(a, 0, 0), v2(a, b, 0), v3(0, b, 0);
  const Vector3d t0(0, 0, h), t1(a, 0, h), t2(a, b, h), t3(0, b, h);
  const CurveInput bottom{path({v0, v1, v2, v3, v0})};
  SUBCASE("front, back, then the two remaining top edges") {
    const auto m =
        insert_all({bottom, {path({v0, t0, t1, v1})}, {path({v2, t2, t3, v3})}, {segment(t1, t2)}, {segment(t3, t0)}});
    check_closed(m, 8, 12, 6);
  }
  SUBCASE("front, then right, back and left going round") {
    const auto m =
        insert_all({bottom, {path({v0, t0, t1, v1})}, {path({t1, t2, v2})}, {path({t2, t3, v3})}, {segment(t3, t0)}});
    check_closed(m, 8, 12, 6);
  }
}
