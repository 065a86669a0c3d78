// The polyline mesh of §3.3 and the Coons patch / Q′ of §6.1: access relations, each invariant
// named by validate(), parallel edges, edge split and vertex dissolution, boundary loops and χ;
// the patch reproduces its boundary and bilinear surfaces, Q′ picks the sharpest corners, the
// hybrid Newton search agrees with a dense grid search.
#include <doctest/doctest.h>

#include <cmath>
#include <random>

#include "fires/geometry/coons_patch.hpp"
#include "fires/geometry/polyline_mesh.hpp"

using namespace fires::geometry;
using Eigen::Vector3d;

namespace {

std::vector<Vector3d> segment_points(const Vector3d& a, const Vector3d& b, int n) {
  std::vector<Vector3d> p;
  for (int i = 0; i <= n; ++i) p.push_back(a + (b - a) * (static_cast<double>(i) / n));
  return p;
}

// A planar polygon face: vertices at `corners`, one straight polyline (n segments) per side.
PolylineMesh polygon_face(const std::vector<Vector3d>& corners, int n = 4) {
  PolylineMesh m;
  const CurveId c = m.new_curve();
  for (const auto& p : corners) m.add_vertex(p);
  std::vector<FaceEdge> loop;
  for (std::size_t i = 0; i < corners.size(); ++i) {
    const auto j = (i + 1) % corners.size();
    const auto e = m.add_edge(static_cast<VertexIndex>(i), static_cast<VertexIndex>(j),
                              make_polyline(segment_points(corners[i], corners[j], n)), c);
    loop.push_back({e, false});
  }
  m.add_face(loop);
  return m;
}

PolylineMesh unit_square() { return polygon_face({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}); }

}  // namespace

TEST_CASE("access relations of Fig. 3.5 on a square face") {
  const PolylineMesh m = unit_square();
  REQUIRE(m.validate().ok);
  CHECK(m.n_vertices() == 4);
  CHECK(m.n_edges() == 4);
  CHECK(m.n_faces() == 1);
  CHECK(m.n_polylines() == 4);
  // F ⇒ E (ordered), E →2 V, E →≤2 F, E →1 P, V → E.
  CHECK(m.face(0).edges.size() == 4);
  for (EdgeIndex e = 0; e < 4; ++e) {
    CHECK(m.edge(e).faces[0] == 0);
    CHECK(m.edge(e).faces[1] == kNoIndex);
    CHECK(m.edge(e).polyline == e);
    CHECK(m.edge_polyline(e).points.front() == m.vertex(m.edge(e).vertices[0]).position);
  }
  CHECK(m.vertex(0).edges == std::vector<EdgeIndex>{0, 3});
  const auto s = m.stats();
  CHECK(s.euler_characteristic == 1);
  CHECK(s.boundary_loops == 1);
  CHECK(s.boundary_edges == 4);
  CHECK(s.components == 1);
  CHECK(s.consistently_oriented);
  // The boundary loop runs against the face.
  const auto loops = m.boundary_loops();
  REQUIRE(loops.size() == 1);
  CHECK(loops[0].size() == 4);
  for (const auto& fe : loops[0]) CHECK(fe.reversed);
}

TEST_CASE("parallel edges: two faces with the same vertices and different polylines") {
  // Two vertices joined by three edges with different polylines; two faces between them
  // (what border gluing creates, §5.2.3).
  PolylineMesh m;
  const CurveId c = m.new_curve();
  const auto a = m.add_vertex({0, 0, 0}), b = m.add_vertex({1, 0, 0});
  std::vector<EdgeIndex> e;
  for (double y : {-0.5, 0.0, 0.5})
    e.push_back(m.add_edge(a, b, make_polyline({{0, 0, 0}, {0.5, y, 0.1}, {1, 0, 0}}), c));
  m.add_face({{e[0], false}, {e[1], true}});
  m.add_face({{e[1], false}, {e[2], true}});
  const auto v = m.validate();
  CHECK_MESSAGE(v.ok, v.message);
  CHECK(m.face_vertices(0) == m.face_vertices(1));
  CHECK(m.edge(e[1]).faces == std::array<FaceIndex, 2>{0, 1});
  // A third face on the middle edge would break invariant 1.
  CHECK_THROWS_AS(m.add_face({{e[1], false}, {e[0], true}}), std::invalid_argument);
  // Self-loops are refused.
  CHECK_THROWS_AS(m.add_edge(a, a, make_polyline({{0, 0, 0}, {0, 1, 0}, {0, 0, 0}}), c), std::invalid_argument);
}

TEST_CASE("validate() names each violated invariant") {
  const PolylineMesh good = unit_square();
  auto parts = [&](auto edit) {
    std::vector<PolylineMeshVertex> vs = good.vertices();
    std::vector<PolylineMeshEdge> es = good.edges();
    std::vector<Polyline> ps = good.polylines();
    std::vector<PolylineMeshFace> fs = good.faces();
    auto curves = good.curves();
    edit(vs, es, ps, fs, curves);
    return PolylineMesh::from_parts(vs, es, ps, fs, curves, good.next_curve_id()).validate();
  };
  SUBCASE("invariant 1: an edge from a vertex to itself") {
    const auto v = parts([](auto&, auto& es, auto&, auto&, auto&) { es[0].vertices[1] = es[0].vertices[0]; });
    CHECK(!v.ok);
    CHECK(v.invariant == 1);
    CHECK(v.message.find("invariant 1") != std::string::npos);
  }
  SUBCASE("invariant 1: an edge in three faces") {
    const auto v = parts([](auto&, auto&, auto&, auto& fs, auto&) {
      fs.push_back(fs[0]);
      fs.push_back(fs[0]);
    });
    CHECK(v.invariant == 1);
  }
  SUBCASE("invariant 2: polyline not ending at the edge's vertex") {
    const auto v = parts([](auto&, auto&, auto& ps, auto&, auto&) { ps[2].points.back() += Vector3d(0, 0, 0.01); });
    CHECK(v.invariant == 2);
    CHECK(v.message.find("edge 2") != std::string::npos);
  }
  SUBCASE("invariant 2: an edge without polyline") {
    const auto v = parts([](auto&, auto& es, auto&, auto&, auto&) { es[1].polyline = 99; });
    CHECK(v.invariant == 2);
  }
  SUBCASE("invariant 3: a vertex on one edge") {
    const auto v = parts([](auto& vs, auto& es, auto& ps, auto&, auto&) {
      vs.push_back(PolylineMeshVertex{{2, 2, 0}, {}, false});
      es.push_back(PolylineMeshEdge{{2, 4}, {kNoIndex, kNoIndex}, 4, es[0].curve});
      ps.push_back(make_polyline({{1, 1, 0}, {2, 2, 0}}));
    });
    CHECK(v.invariant == 3);
    CHECK(v.message.find("vertex 4") != std::string::npos);
  }
  SUBCASE("invariant 4: an open face") {
    const auto v = parts([](auto&, auto&, auto&, auto& fs, auto&) { fs[0].edges.pop_back(); });
    CHECK(v.invariant == 4);
    CHECK(v.message.find("not closed") != std::string::npos);
  }
  SUBCASE("the curve table") {
    const auto v = parts([](auto&, auto& es, auto&, auto&, auto&) { es[0].curve = 42; });
    CHECK(v.invariant == 7);
  }
}

TEST_CASE("edge split keeps the curve id and the faces; dissolving restores the mesh") {
  PolylineMesh m = unit_square();
  const PolylineMesh before = m;
  const Vector3d p(0.6, 0, 0);
  const auto [v, e2] = m.split_edge(0, {2, 0.4}, p);  // segment 2 of edge 0 runs x 0.5..0.75
  REQUIRE(m.validate().ok);
  CHECK(m.n_edges() == 5);
  CHECK(m.edge(e2).curve == m.edge(0).curve);
  CHECK(m.vertex(v).position == p);
  CHECK(m.face(0).edges.size() == 5);
  CHECK(m.edge(e2).faces[0] == 0);
  // The geometry did not move: the polylines' points are the old ones plus p.
  CHECK(m.edge_polyline(0).points.size() + m.edge_polyline(e2).points.size() ==
        before.edge_polyline(0).points.size() + 2);
  CHECK(m.can_dissolve_vertex(v, 3));
  m.dissolve_vertex(v);
  REQUIRE(m.validate().ok);
  CHECK(m.n_edges() == 4);
  CHECK(m.n_vertices() == 4);
  CHECK(m.face(0).edges.size() == 4);
  CHECK(m.edge_polyline(0).points.size() == before.edge_polyline(0).points.size() + 1);
  // Splitting on an end vertex is refused.
  CHECK_THROWS_AS(m.split_edge(0, {0, 0.0}, m.vertex(0).position), std::invalid_argument);
  // A triangle cannot lose a vertex: it would become a two-sided face.
  PolylineMesh t = polygon_face({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
  CHECK_FALSE(t.can_dissolve_vertex(0, 3));
  CHECK(t.can_dissolve_vertex(0, 2));
}

TEST_CASE("removal renumbers like erase and keeps back-references") {
  PolylineMesh m = unit_square();
  m.remove_face(0);
  CHECK(m.n_faces() == 0);
  for (const auto& e : m.edges()) CHECK(e.face_count() == 0);
  m.remove_edges({1, 3});
  CHECK(m.n_edges() == 2);
  CHECK(m.n_polylines() == 2);
  CHECK(m.vertex(0).edges == std::vector<EdgeIndex>{0});
  CHECK(m.vertex(2).edges == std::vector<EdgeIndex>{1});
  CHECK(m.validate().invariant == 3);  // vertices now have one edge each
  CHECK_THROWS_AS(m.remove_vertices({0}), std::invalid_argument);
  CHECK(m.prune_curves() == 0);
  m.remove_edges({0, 1});
  CHECK(m.remove_isolated_vertices() == 4);
  CHECK(m.prune_curves() == 1);
  CHECK(m.empty());
  CHECK(m.validate().ok);
}

TEST_CASE("stats: a tube has chi 0 and two boundary loops; curve ids stay across splits") {
  // Two circles joined by two straight lines: two four-sided faces.
  PolylineMesh m;
  const CurveId ring0 = m.new_curve(), ring1 = m.new_curve(), lines = m.new_curve({1.0f, CurveKind::kDrawn});
  auto arc = [](double z, double a0, double a1) {
    std::vector<Vector3d> p;
    for (int i = 0; i <= 16; ++i) {
      const double a = a0 + (a1 - a0) * i / 16.0;
      p.push_back({std::cos(a), std::sin(a), z});
    }
    return p;
  };
  const auto a0 = m.add_vertex({1, 0, 0}), b0 = m.add_vertex({-1, 0, 0});
  const auto a1 = m.add_vertex({1, 0, 1}), b1 = m.add_vertex({-1, 0, 1});
  const auto r0a = m.add_edge(a0, b0, make_polyline(arc(0, 0, M_PI)), ring0);
  const auto r0b = m.add_edge(b0, a0, make_polyline(arc(0, M_PI, 2 * M_PI)), ring0);
  const auto r1a = m.add_edge(a1, b1, make_polyline(arc(1, 0, M_PI)), ring1);
  const auto r1b = m.add_edge(b1, a1, make_polyline(arc(1, M_PI, 2 * M_PI)), ring1);
  const auto la = m.add_edge(a0, a1, make_polyline(segment_points({1, 0, 0}, {1, 0, 1}, 5)), lines);
  const auto lb = m.add_edge(b0, b1, make_polyline(segment_points({-1, 0, 0}, {-1, 0, 1}, 5)), lines);
  m.add_face({{r0a, false}, {lb, false}, {r1a, true}, {la, true}});
  m.add_face({{r0b, false}, {la, false}, {r1b, true}, {lb, true}});
  REQUIRE(m.validate().ok);
  auto s = m.stats();
  CHECK(s.euler_characteristic == 0);
  CHECK(s.boundary_loops == 2);
  CHECK(s.consistently_oriented);
  CHECK(m.curve(lines).sharpness == 1.0f);
  m.split_edge(la, {2, 0.5}, Vector3d(1, 0, 0.5));
  CHECK(m.curve_edges(lines).size() == 3);
  CHECK(m.validate().ok);
  s = m.stats();
  CHECK(s.euler_characteristic == 0);
  // Flipping one face breaks the consistent orientation.
  m.flip_faces({0});
  CHECK_FALSE(m.stats().consistently_oriented);
}

TEST_CASE("Polyline::evaluate uses the t_j parametrisation with the division of §6.1.2") {
  Polyline p{{{0, 0, 0}, {1, 0, 0}, {1, 3, 0}}, {0.0, 0.25, 1.0}};
  CHECK((p.evaluate(0.125) - Vector3d(0.5, 0, 0)).norm() < 1e-15);
  CHECK((p.evaluate(0.625) - Vector3d(1, 1.5, 0)).norm() < 1e-15);
  CHECK((p.evaluate(1.5) - Vector3d(1, 3, 0)).norm() < 1e-15);
}

TEST_CASE("Coons patch: boundary curves and bilinear surfaces are reproduced exactly") {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-1, 1);
  auto wiggly = [&](Vector3d a, Vector3d b) {
    std::vector<Vector3d> p{a};
    for (int i = 1; i < 7; ++i) p.push_back(a + (b - a) * (i / 7.0) + 0.2 * Vector3d(U(rng), U(rng), U(rng)));
    p.push_back(b);
    return make_polyline(p);
  };
  const Vector3d c00(0, 0, 0), c10(1, 0, 0.2), c11(1, 1, 0), c01(0, 1, -0.3);
  const CoonsPatch patch(wiggly(c00, c10), wiggly(c10, c11), wiggly(c01, c11), wiggly(c00, c01));
  for (double s = 0; s <= 1.0; s += 0.01) {
    CHECK((patch.evaluate(s, 0) - patch.side(0).evaluate(s)).norm() < 1e-14);
    CHECK((patch.evaluate(1, s) - patch.side(1).evaluate(s)).norm() < 1e-14);
    CHECK((patch.evaluate(s, 1) - patch.side(2).evaluate(s)).norm() < 1e-14);
    CHECK((patch.evaluate(0, s) - patch.side(3).evaluate(s)).norm() < 1e-14);
  }
  // Straight sides: the bilinear patch of the corners.
  auto straight = [](Vector3d a, Vector3d b) { return make_polyline(segment_points(a, b, 3)); };
  const CoonsPatch bilinear(straight(c00, c10), straight(c10, c11), straight(c01, c11), straight(c00, c01));
  for (double u = 0; u <= 1.0; u += 0.1)
    for (double v = 0; v <= 1.0; v += 0.1) {
      const Vector3d expect = (1 - u) * (1 - v) * c00 + u * (1 - v) * c10 + (1 - u) * v * c01 + u * v * c11;
      CHECK((bilinear.evaluate(u, v) - expect).norm() < 1e-14);
    }
  // Derivatives against central differences away from polyline kinks.
  const double h = 1e-6, u = 0.43, v = 0.61;
  const Vector3d fu = (bilinear.evaluate(u + h, v) - bilinear.evaluate(u - h, v)) / (2 * h);
  const Vector3d fv = (bilinear.evaluate(u, v + h) - bilinear.evaluate(u, v - h)) / (2 * h);
  CHECK((bilinear.du(u, v) - fu).norm() < 1e-8);
  CHECK((bilinear.dv(u, v) - fv).norm() < 1e-8);
}

TEST_CASE("hybrid Newton closest parameters agree with a dense grid search") {
  // A curved patch: a quarter-cylinder-like face.
  auto arc = [](double x) {
    std::vector<Vector3d> p;
    for (int i = 0; i <= 20; ++i) {
      const double a = M_PI / 2 * i / 20.0;
      p.push_back({x, std::cos(a), std::sin(a)});
    }
    return make_polyline(p);
  };
  const CoonsPatch patch(make_polyline(segment_points({0, 1, 0}, {1, 1, 0}, 4)), arc(1),
                         make_polyline(segment_points({0, 0, 1}, {1, 0, 1}, 4)), arc(0));
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const int grid = 400;
  for (int trial = 0; trial < 12; ++trial) {
    // Points near the patch, on both sides (a hole's centroid lies near its face). Far inside
    // the curvature a piecewise-linear side has one local minimum per segment, and Newton finds
    // the one nearest to the grid's start.
    const double u0 = U(rng), v0 = U(rng);
    const Vector3d n = patch.du(u0, v0).cross(patch.dv(u0, v0)).normalized();
    const Vector3d p = patch.evaluate(u0, v0) + (U(rng) * 0.3 - 0.15) * n;
    const Eigen::Vector2d uv = patch.closest_parameters(p);
    const double d_newton = (patch.evaluate(uv.x(), uv.y()) - p).norm();
    double d_grid = 1e9;
    for (int i = 0; i <= grid; ++i)
      for (int j = 0; j <= grid; ++j)
        d_grid = std::min(d_grid, (patch.evaluate(i / double(grid), j / double(grid)) - p).norm());
    CAPTURE(trial);
    CHECK(d_newton <= d_grid + 1e-9);
  }
  // A point on the patch is found exactly; one beyond the border projects onto the border.
  const Vector3d on = patch.evaluate(0.3, 0.7);
  const Eigen::Vector2d uv = patch.closest_parameters(on);
  CHECK((uv - Eigen::Vector2d(0.3, 0.7)).norm() < 1e-9);
  const Eigen::Vector2d out = patch.closest_parameters(Vector3d(2.0, 0.5, 0.5));
  CHECK(out.x() == 1.0);
}

TEST_CASE("Q' of a 7-gon: the four sharpest corners, sides of joined polylines, vertex parameters") {
  // A square with three extra vertices on its sides (nearly straight there: angle ~ 180°).
  const std::vector<Vector3d> corners = {{0, 0, 0}, {0.5, -0.02, 0}, {1, 0, 0},      {1.02, 0.5, 0},
                                         {1, 1, 0}, {0, 1, 0},       {-0.02, 0.5, 0}};
  const PolylineMesh m = polygon_face(corners, 3);
  const QuadFace q = quad_face(m, 0);
  CHECK(q.corners == std::array<std::size_t, 4>{0, 2, 4, 5});
  CHECK((q.vertex_params[0] - Eigen::Vector2d(0, 0)).norm() < 1e-15);
  CHECK((q.vertex_params[2] - Eigen::Vector2d(1, 0)).norm() < 1e-15);
  CHECK((q.vertex_params[4] - Eigen::Vector2d(1, 1)).norm() < 1e-15);
  CHECK((q.vertex_params[5] - Eigen::Vector2d(0, 1)).norm() < 1e-15);
  CHECK(std::abs(q.vertex_params[1].x() - 0.5) < 1e-3);
  CHECK(q.vertex_params[1].y() == 0.0);
  CHECK(q.vertex_params[3].x() == 1.0);
  CHECK(std::abs(q.vertex_params[6].y() - 0.5) < 1e-3);
  // Every face vertex is reproduced by the patch at its parameters; the planar face stays planar.
  for (std::size_t i = 0; i < corners.size(); ++i)
    CHECK((q.patch.evaluate(q.vertex_params[i].x(), q.vertex_params[i].y()) - corners[i]).norm() < 1e-12);
  for (const auto& p : q.patch.sample_segment({0.5, 0}, {0.5, 1}, 20)) CHECK(std::abs(p.z()) < 1e-12);
  // A triangle: a degenerate side at its widest vertex.
  const PolylineMesh t = polygon_face({{0, 0, 0}, {1, 0, 0}, {0.5, 0.2, 0}});
  const QuadFace qt = quad_face(t, 0);
  CHECK(qt.corners[2] == 2);
  CHECK(qt.corners[3] == 2);
  CHECK((qt.patch.evaluate(0.3, 1.0) - Vector3d(0.5, 0.2, 0)).norm() < 1e-12);
}
