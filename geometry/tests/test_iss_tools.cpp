// The ISS tools through the session (§5): each rule violation of Fig. 5.1 with its diagnostic and
// the session byte-identical, delete, sharpness, mirror (symmetric to 1e-9), holes (Fig. 5.3 b
// and d), a handle (Fig. 5.5: genus 1; also on a skinned tube with small holes), a skinned tube
// (Fig. 5.6) and its dihedral limit, gluing two separate surfaces, the OBJ export. The invariants
// are checked after every operation.
#include <doctest/doctest.h>

#include <limits>
#include <random>
#include <set>

#include "fires/geometry/iss/mirror.hpp"
#include "fires/geometry/iss/session.hpp"
#include "fires/geometry/polyline_mesh_io.hpp"
#include "iss_test_util.hpp"

using namespace fires::geometry;
using namespace fires::geometry::iss;
using namespace iss_test;

namespace {

// Applies and checks validity; returns the outcome.
OpOutcome run(IssSession& s, const Operation& op) {
  const auto out = s.apply(op);
  require_valid(s.network());
  CHECK_MESSAGE(out.rule != rules::kInternal, out.text);
  return out;
}

void must_apply(IssSession& s, const Operation& op) {
  const auto out = run(s, op);
  REQUIRE_MESSAGE(out.applied, out.op << " rejected: " << out.text);
}

// A rejection leaves the session file byte-identical; returns the outcome.
OpOutcome must_reject(IssSession& s, const Operation& op, const std::string& rule) {
  const std::string before = s.to_json();
  const auto out = run(s, op);
  CHECK_FALSE(out.applied);
  CHECK_MESSAGE(out.rule == rule, out.text);
  CHECK(!out.text.empty());
  const bool unchanged = s.to_json() == before;
  CHECK(unchanged);
  return out;
}

InsertOp insert(Points p, bool sharp = false) { return InsertOp{CurveInput(std::move(p), sharp), std::nullopt}; }

// 0.2 m square boundary with a vertical chord at x = 0.1.
IssSession square_with_chord() {
  IssSession s;
  must_apply(s, insert(path({{0, 0, 0}, {0.2, 0, 0}, {0.2, 0.2, 0}, {0, 0.2, 0}, {0, 0, 0}})));
  must_apply(s, insert(segment({0.1, 0, 0}, {0.1, 0.2, 0})));
  return s;
}

Points arc_up(const Vector3d& a, const Vector3d& b, double height, int n = 200) {
  Points p;
  for (int i = 0; i <= n; ++i) {
    const double t = static_cast<double>(i) / n;
    p.push_back(a + t * (b - a) + Vector3d(0, 0, height * std::sin(M_PI * t)));
  }
  return p;
}

}  // namespace

TEST_CASE("each rule violation of Fig. 5.1 gives its diagnostic and leaves the session byte-identical") {
  IssSession s = square_with_chord();
  SUBCASE("rule 1: start and end on the same polyline (Fig. 5.1 a)") {
    // A half circle from the bottom edge back to it, inside the left face.
    const Points arc = circle({0.05, 0, 0}, 0.03, {-1, 0, 0}, {0, 1, 0}, 400);
    const Points half(arc.begin(), arc.begin() + 201);
    const auto out = must_reject(s, insert(half), rules::kRule1);
    CHECK(out.text.find("rule 1") != std::string::npos);
    CHECK(out.text.find("curve 1") != std::string::npos);
  }
  SUBCASE("rule 2: crossing a curve without meeting it (Fig. 5.1 b), the distance named") {
    // Left edge to right edge, 25 mm above the chord where it passes over it.
    Points p;
    for (int i = 0; i <= 200; ++i) {
      const double x = 0.2 * i / 200.0;
      p.push_back({x, 0.1, 0.025 * std::exp(-std::pow((x - 0.1) / 0.03, 2))});
    }
    const auto out = must_reject(s, insert(p), rules::kRule2);
    CHECK(out.text.find("rule 2") != std::string::npos);
    CHECK(out.text.find("curve 2") != std::string::npos);
    CHECK(out.text.find("mm apart") != std::string::npos);
    // The correct insertion (Fig. 5.1 c) meets the chord and is applied.
    must_apply(s, insert(segment({0, 0.1, 0}, {0.2, 0.1, 0})));
    CHECK(s.network().n_faces() == 4);
  }
  SUBCASE("an end off the network") {
    const auto out = must_reject(s, insert(segment({0.05, 0.02, 0}, {0.05, 0.2, 0})), rules::kOffNetwork);
    CHECK(out.text.find("starts 20.0 mm from the network") != std::string::npos);
  }
  SUBCASE("a closed curve crossing nothing inside a face") {
    must_reject(s, insert(closed_circle({0.05, 0.1, 0}, 0.02, {1, 0, 0}, {0, 1, 0})), rules::kClosedNoCrossing);
  }
  SUBCASE("a curve drawn along another one") {
    must_reject(s, insert(segment({0.1, 0, 0.003}, {0.1, 0.2, 0.003})), rules::kRunsAlong);
  }
  SUBCASE("too short, bad points, nothing selected, nothing to undo") {
    must_reject(s, insert(segment({0.1, 0, 0}, {0.1, 0.01, 0})), rules::kTooShort);
    must_reject(s, insert(Points{{0, 0, 0}}), rules::kBadCurve);
    must_reject(s, DeleteOp{{0.05, 0.1, 0.5}}, rules::kNothingSelected);
    IssSession empty;
    must_reject(empty, UndoOp{}, rules::kUndo);
    must_reject(empty, RedoOp{}, rules::kRedo);
    must_reject(empty, insert(segment({0, 0, 0}, {0.1, 0, 0})), rules::kFirstCurveOpen);
  }
}

TEST_CASE("delete merges faces and dissolves the split points; sharpness tags a curve") {
  IssSession s = square_with_chord();
  must_apply(s, insert(segment({0.15, 0, 0}, {0, 0.15, 0})));  // Fig. 5.7's curve
  CHECK(s.network().n_faces() == 4);
  must_apply(s, DeleteOp{{0.075, 0.075, 0}});  // the diagonal
  CHECK(counts(s.network()).v == 6);
  CHECK(counts(s.network()).e == 7);
  CHECK(counts(s.network()).f == 2);
  must_apply(s, SharpnessOp{{0.1, 0.05, 0.001}, 1.0});
  CHECK(s.network().curve(2).sharpness == 1.0f);
  const std::string obj = polyline_mesh_obj(s.network());
  CHECK(obj.find("g sharp_curves") != std::string::npos);
  CHECK(obj.find("g smooth_curves") != std::string::npos);
  must_reject(s, SharpnessOp{{0.1, 0.05, 0}, 1.5}, rules::kBadCurve);
  must_apply(s, DeleteOp{{0.1, 0.05, 0}});  // the chord: back to the square
  CHECK(counts(s.network()).v == 4);
  CHECK(counts(s.network()).e == 4);
  CHECK(counts(s.network()).f == 1);
  // Deleting the boundary removes the surface.
  must_apply(s, DeleteOp{{0.0, 0.05, 0}});
  CHECK(s.network().empty());
}

TEST_CASE("mirror: a half curve gives a closed curve symmetric to 1e-9 about the mirror plane") {
  // A bumpy half profile in a tilted plane with out-of-plane noise.
  const Vector3d a(0.3, 0.1, 0.7), u = Vector3d(1, 0.2, 0.1).normalized(), w = Vector3d(-0.1, 1, 0.3).normalized();
  const Vector3d n = u.cross(w).normalized();
  Points half;
  for (int i = 0; i <= 300; ++i) {
    const double t = M_PI * i / 300.0;
    const double r = 0.06 * (1 + 0.3 * std::sin(3 * t));
    half.push_back(a + r * (-std::cos(t)) * u + 0.08 * std::sin(t) * w + 0.0005 * std::sin(17 * t) * n);
  }
  IssSession s;
  const auto out = run(s, MirrorOp{CurveInput(half), std::nullopt});
  REQUIRE_MESSAGE(out.applied, out.text);
  const MirroredCurve mc = mirror_curve(half, s.tolerances());
  const auto& m = s.network();
  CHECK(m.n_faces() == 1);
  CHECK(m.stats().boundary_loops == 1);
  // Every polyline point has its mirror image among the network's points.
  Points all;
  for (const auto& p : m.polylines()) all.insert(all.end(), p.points.begin(), p.points.end());
  double worst = 0.0;
  for (const auto& p : all) {
    const Vector3d q = p - 2.0 * (p - mc.axis_point).dot(mc.mirror_normal) * mc.mirror_normal;
    double best = 1e9;
    for (const auto& r : all) best = std::min(best, (r - q).norm());
    worst = std::max(worst, best);
    CHECK(std::abs((p - mc.axis_point).dot(mc.plane_normal)) < 1e-12);  // on the least-squares plane
  }
  CHECK(worst < 1e-9);
  MESSAGE("mirror asymmetry " << worst << " m");
  // No axis: ends together.
  must_reject(s, MirrorOp{CurveInput(closed_circle({0, 0, 1}, 0.05, {1, 0, 0}, {0, 1, 0})), std::nullopt},
              rules::kMirror);
}

TEST_CASE("hole with zero intersections in a 5-sided face: 5 new polylines and faces (Fig. 5.3 b)") {
  IssSession s;
  Points pentagon_corners;
  std::vector<Vector3d> c;
  for (int k = 0; k <= 5; ++k) {
    const double t = 2 * M_PI * (k % 5) / 5.0 + 0.3;
    c.push_back(Vector3d(0.1 * std::cos(t), 0.1 * std::sin(t), 0.02 * std::cos(2 * t)));
  }
  must_apply(s, insert(path(c)));
  REQUIRE(counts(s.network()).e == 5);
  const auto before = s.network().stats();
  const auto out =
      run(s, HoleOp{CurveInput(closed_circle({0.01, -0.005, 0.0}, 0.025, {1, 0, 0}, {0, 1, 0})), std::nullopt});
  REQUIRE_MESSAGE(out.applied, out.text);
  const auto& m = s.network();
  const auto after = m.stats();
  CHECK(after.vertices == before.vertices + 5);
  CHECK(after.edges == before.edges + 10);
  CHECK(after.polylines == before.polylines + 10);
  CHECK(after.faces == 5);
  CHECK(after.boundary_loops == 2);
  CHECK(after.euler_characteristic == before.euler_characteristic - 1);
  CHECK(after.consistently_oriented);
  std::size_t generated = 0;
  for (const auto& [id, info] : m.curves()) generated += info.kind == CurveKind::kGenerated ? 1 : 0;
  CHECK(generated == 5);
  for (FaceIndex f = 0; f < m.n_faces(); ++f) CHECK(m.face(f).edges.size() == 4);
  // A hole that is not convex (a C-shaped band, its centroid in the gap) is refused.
  Points crescent;
  for (int i = 0; i <= 200; ++i) {
    const double t = (-150 + 300.0 * i / 200) * M_PI / 180;
    crescent.push_back({0.035 * std::cos(t), 0.035 * std::sin(t), 0.0});
  }
  for (int i = 0; i <= 200; ++i) {
    const double t = (150 - 300.0 * i / 200) * M_PI / 180;
    crescent.push_back({0.02 * std::cos(t), 0.02 * std::sin(t), 0.0});
  }
  crescent.push_back(crescent.front());
  IssSession s2;
  must_apply(s2, insert(path(c)));
  const auto bad = must_reject(s2, HoleOp{CurveInput(crescent), std::nullopt}, rules::kHole);
  CHECK(bad.text.find("convex") != std::string::npos);
}

TEST_CASE("hole crossing two curves removes the faces inside it (Fig. 5.3 d)") {
  IssSession s = square_with_chord();
  must_apply(s, insert(segment({0, 0.1, 0}, {0.2, 0.1, 0})));
  REQUIRE(counts(s.network()).f == 4);
  const auto out =
      run(s, HoleOp{CurveInput(closed_circle({0.1, 0.1, 0}, 0.04, {1, 0, 0}, {0, 1, 0}, 400, 0.4)), std::nullopt});
  REQUIRE_MESSAGE(out.applied, out.text);
  const auto st = s.network().stats();
  CHECK(st.vertices == 12);
  CHECK(st.edges == 16);
  CHECK(st.faces == 4);
  CHECK(st.boundary_loops == 2);
  CHECK(st.euler_characteristic == 0);
}

TEST_CASE("handle = two holes + glue: genus 1 with one border (Fig. 5.5)") {
  IssSession s;
  must_apply(s, insert(path({{0, 0, 0}, {0.3, 0, 0}, {0.3, 0.2, 0}, {0, 0.2, 0}, {0, 0, 0}})));
  must_apply(s, insert(segment({0.15, 0, 0}, {0.15, 0.2, 0})));
  must_apply(s, HoleOp{CurveInput(closed_circle({0.075, 0.1, 0}, 0.035, {1, 0, 0}, {0, 1, 0})), std::nullopt});
  must_apply(s, HoleOp{CurveInput(closed_circle({0.225, 0.1, 0}, 0.035, {1, 0, 0}, {0, 1, 0})), std::nullopt});
  auto st = s.network().stats();
  CHECK(st.boundary_loops == 3);
  CHECK(st.euler_characteristic == -1);
  GlueOp glue;
  glue.input.c1 = CurveInput(arc_up({0.075, 0.135, 0}, {0.225, 0.135, 0}, 0.08));
  glue.input.c2 = CurveInput(arc_up({0.075, 0.065, 0}, {0.225, 0.065, 0}, 0.08));
  // Twisted halves (the outer side of one hole with the inner side of the other) are refused,
  // the session untouched.
  glue.input.halves = {Vector3d(0.04, 0.1, 0), Vector3d(0.19, 0.1, 0)};
  const auto twisted = must_reject(s, glue, rules::kGlue);
  CHECK(twisted.text.find("twisted") != std::string::npos);
  // The two outer sides bound the upper half of the handle (the inner sides the lower one).
  glue.input.halves = {Vector3d(0.04, 0.1, 0), Vector3d(0.26, 0.1, 0)};
  must_apply(s, glue);
  st = s.network().stats();
  CHECK(st.euler_characteristic == -1);
  CHECK(st.boundary_loops == 1);
  CHECK(st.consistently_oriented);
  CHECK(st.components == 1);
  const long genus = (2 - st.euler_characteristic - static_cast<long>(st.boundary_loops)) / 2;
  CHECK(genus == 1);
  // The two new faces share their four corners and differ in their polylines.
  const auto& m = s.network();
  const auto f1 = m.face_vertices(static_cast<FaceIndex>(m.n_faces() - 2));
  const auto f2 = m.face_vertices(static_cast<FaceIndex>(m.n_faces() - 1));
  std::set<VertexIndex> corners1(f1.begin(), f1.end()), corners2(f2.begin(), f2.end());
  std::size_t shared = 0;
  for (auto v : corners1) shared += corners2.count(v);
  CHECK(shared == 4);
}

TEST_CASE("gluing two separate surfaces joins them into one (the second one turned over if needed)") {
  IssSession s;
  must_apply(s, insert(closed_circle({0, 0, 0}, 0.06, {1, 0, 0}, {0, 1, 0})));
  // A second disk, drawn the other way round, 0.15 m above.
  must_apply(s, insert(closed_circle({0, 0, 0.15}, 0.06, {0, 1, 0}, {1, 0, 0})));
  REQUIRE(s.network().stats().components == 2);
  GlueOp glue;
  glue.input.c1 = CurveInput(segment({0.06, 0, 0}, {0.06, 0, 0.15}));
  glue.input.c2 = CurveInput(segment({-0.06, 0, 0}, {-0.06, 0, 0.15}));
  glue.input.halves = {Vector3d(0, 0.06, 0), Vector3d(0, 0.06, 0.15)};
  must_apply(s, glue);
  const auto st = s.network().stats();
  CHECK(st.components == 1);
  CHECK(st.consistently_oriented);
  CHECK(st.boundary_loops == 0);  // a closed can: two disks and a tube
  CHECK(st.euler_characteristic == 2);
}

TEST_CASE("skinning 3 profiles + 2 spines gives a tube (2 borders, chi 0); profiles at 90 degrees or more refused") {
  auto profile = [](double z, double tilt) {
    const Vector3d a(1, 0, 0), b = Vector3d(0, std::cos(tilt), std::sin(tilt));
    return closed_circle({0, 0, z}, 0.05, a, b, 400, 0.9);
  };
  IssSession s;
  SkinOp op;
  op.input.profiles = {CurveInput(profile(0.0, 0.0)), CurveInput(profile(0.1, 0.15)), CurveInput(profile(0.2, 0.0))};
  op.input.spines = {CurveInput(segment({0.05, 0, -0.02}, {0.05, 0, 0.22})),
                     CurveInput(segment({-0.05, 0, 0.23}, {-0.05, 0, -0.01}))};  // drawn the other way
  must_apply(s, op);
  const auto st = s.network().stats();
  CHECK(st.faces == 4);
  CHECK(st.vertices == 6);
  CHECK(st.edges == 10);
  CHECK(st.boundary_loops == 2);
  CHECK(st.euler_characteristic == 0);
  CHECK(st.consistently_oriented);
  // An elbow: consecutive profiles whose planes turn by 100 degrees along the spines.
  IssSession s2;
  SkinOp bad;
  const double t = 100 * M_PI / 180;
  const Vector3d d(std::sin(t), 0, std::cos(t)), c1(0.1, 0, 0.08);
  const Points p0 = closed_circle({0, 0, 0}, 0.05, {1, 0, 0}, {0, 1, 0});
  const Points p1 = closed_circle(c1, 0.05, Vector3d(0, 1, 0).cross(d), {0, 1, 0});
  auto spine = [&](double y) {
    return path({{0, y, -0.02}, {0, y, 0.04}, Vector3d(0.1, y, 0.08) - 0.04 * d, Vector3d(0.1, y, 0.08) + 0.02 * d});
  };
  bad.input.profiles = {CurveInput(p0), CurveInput(p1)};
  bad.input.spines = {CurveInput(spine(0.05)), CurveInput(spine(-0.05))};
  const auto out = must_reject(s2, bad, rules::kSkin);
  CHECK(out.text.find("90 degrees") != std::string::npos);
}

TEST_CASE("a handle on a skinned tube: holes on its near half, small holes glued along the handle") {
  // A cylinder of radius 36 mm skinned from 3 profiles (z ≈ 8, 52, 100 mm) and 2 spines along
  // y = ∓r: every face is a half cylinder, and the +x and −x halves of a band project onto nearly
  // the same rectangle of their least-squares planes, so "inside in the projection" alone puts a
  // hole on the +x side in either face. The holes (radius 10 mm ≈ ε_int) have radials ending on them a few
  // millimetres from where the gluing curves start; the gluing curves must still meet the network
  // once at each end.
  const double r = 0.036, hole_r = 0.010, hc = 0.050, R = 0.021, tube = 0.007;
  auto on_cylinder = [&](double theta, double z) { return Vector3d(r * std::cos(theta), r * std::sin(theta), z); };
  // The first profile is tilted (1.5 mm higher on the +x side), so the −x face is the deeper one in
  // the projection: depth alone would cut the first hole in the wrong face.
  auto profile = [&](double z, double tilt = 0.0) {
    Points p;
    for (int i = 0; i < 400; ++i) {
      const double th = -M_PI / 2 + 2 * M_PI * i / 400;
      p.push_back(on_cylinder(th, z + tilt * std::cos(th)));
    }
    p.push_back(p.front());
    return p;
  };
  auto spine = [&](double theta) {
    Points p;
    for (int i = 0; i <= 100; ++i) p.push_back(on_cylinder(theta, 0.003 + 0.102 * i / 100));
    return p;
  };
  IssSession s;
  SkinOp skin;
  skin.input.profiles = {CurveInput(profile(0.008, 0.0015)), CurveInput(profile(0.052)), CurveInput(profile(0.100))};
  skin.input.spines = {CurveInput(spine(-M_PI / 2)), CurveInput(spine(M_PI / 2))};
  must_apply(s, skin);
  REQUIRE(s.network().stats().faces == 4);
  auto hole = [&](double z) {
    Points p;
    for (int i = 0; i < 200; ++i) {
      const double a = 2 * M_PI * i / 200;
      p.push_back(on_cylinder(-hole_r * std::cos(a) / r, z + hole_r * std::sin(a)));
    }
    p.push_back(p.front());
    return p;
  };
  for (const double z : {hc - R, hc + R}) {
    const auto out = run(s, HoleOp{CurveInput(hole(z)), std::nullopt});
    REQUIRE_MESSAGE(out.applied, out.text);
    // The hole is cut in the +x face it lies on: its four radials stay on the +x half.
    const auto& m = s.network();
    for (EdgeIndex e = 0; e < m.n_edges(); ++e)
      for (const auto& p : m.edge_polyline(e).points)
        if (std::abs(p.z() - z) < hole_r && std::abs(p.y()) < hole_r) CHECK(p.x() > 0);
  }
  CHECK(s.network().stats().boundary_loops == 4);
  // C1 along the handle's front (y = −7 mm), C2 along its back, from hole border to hole border;
  // the handle's centre circle is centred on the wall and meets it at the holes' centres.
  auto gluing = [&](double side, const Vector3d& off_start, const Vector3d& off_end) {
    std::vector<Vector3d> c{on_cylinder(side * hole_r / r, hc - R) + off_start};
    for (int d = -78; d <= 78; d += 6) {
      const double phi = d * M_PI / 180;
      c.push_back({r + R * std::cos(phi), side * tube, hc + R * std::sin(phi)});
    }
    c.push_back(on_cylinder(side * hole_r / r, hc + R) + off_end);
    return path(c);
  };
  const IssSession holes = s;
  auto glue_with = [&](IssSession& t, const Vector3d& o0, const Vector3d& o1, const Vector3d& o2, const Vector3d& o3,
                       double noise, unsigned seed) {
    GlueOp glue;
    glue.input.c1 = CurveInput(noisy(gluing(-1, o0, o1), noise, seed));
    glue.input.c2 = CurveInput(noisy(gluing(1, o2, o3), noise, seed + 1000));
    glue.input.halves = {on_cylinder(0, hc - R + hole_r), on_cylinder(0, hc + R - hole_r)};  // the inner half
    return run(t, glue);
  };
  const Vector3d z = Vector3d::Zero();
  const auto out = glue_with(s, z, z, z, z, 0.0, 1);
  REQUIRE_MESSAGE(out.applied, out.text);
  const auto st = s.network().stats();
  CHECK(st.boundary_loops == 2);
  CHECK(st.euler_characteristic == -2);
  CHECK(st.consistently_oriented);
  CHECK(st.components == 1);
  CHECK((2 - st.euler_characteristic - static_cast<long>(st.boundary_loops)) / 2 == 1);  // genus 1
  // As a hand draws them: each end 1–3 mm off its aim along the wall, 0.3 mm of noise.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  auto offset = [&] {  // in the wall's tangent plane near θ = 0: around it (y) and along it (z)
    const double a = 2 * M_PI * U(rng), d = 0.001 + 0.002 * U(rng);
    return Vector3d(0, d * std::cos(a), d * std::sin(a));
  };
  int applied = 0;
  for (unsigned seed = 1; seed <= 24; ++seed) {
    IssSession t = holes;
    const Vector3d o0 = offset(), o1 = offset(), o2 = offset(), o3 = offset();
    const auto o = glue_with(t, o0, o1, o2, o3, 0.0003, seed);
    CAPTURE(seed);
    CHECK_MESSAGE(o.applied, o.text);
    applied += o.applied;
  }
  CHECK(applied == 24);
  // C2 as the tracking chain delivers it (the bottle session's recorded C2): it lands d off the
  // hole border low on the hole's +y side (hole angle π + s0), slides `along` of arc up the border
  // past the border vertex where a radial starts, then leaves up the handle; 0.3 mm tremor. The
  // contact runs with the upper border piece and that radial begin millimetres after the first
  // point: a rule taking only the runs holding the end point as the end's meeting refused 37 of
  // these 108 curves ("meets it 3 times"), the bottle's error.
  auto tracked_c2 = [&](double d, double along, double s0, const Vector3d& dip) {
    std::vector<Vector3d> c;
    const double rho = hole_r + d, a0 = M_PI + s0, a1 = a0 - along / rho;
    for (int i = 0; i <= 8; ++i) {
      const double a = a0 + (a1 - a0) * i / 8;
      c.push_back(on_cylinder(-rho * std::cos(a) / r, hc - R + rho * std::sin(a)));
    }
    for (int deg = -78; deg <= 78; deg += 6) {
      const double phi = deg * M_PI / 180;
      c.push_back(deg == 0 && dip.allFinite() ? dip : Vector3d(r + R * std::cos(phi), tube, hc + R * std::sin(phi)));
    }
    c.push_back(on_cylinder(hole_r / r, hc + R) + Vector3d(0, 0.001, -0.002));
    return path(c);
  };
  const Vector3d no_dip = Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  auto glue_tracked = [&](const Points& c2, unsigned seed) {
    GlueOp glue;
    glue.input.c1 = CurveInput(noisy(gluing(-1, offset(), offset()), 0.0003, seed));
    glue.input.c2 = CurveInput(noisy(c2, 0.0003, seed + 1000));
    glue.input.halves = {on_cylinder(0, hc - R + hole_r), on_cylinder(0, hc + R - hole_r)};
    return glue;
  };
  int tracked = 0, tracked_genus1 = 0;
  for (const double d : {-0.002, 0.001, 0.002, 0.003})
    for (const double along : {0.004, 0.006, 0.008})
      for (const double s0 : {0.3, 0.4, 0.5})
        for (unsigned seed = 1; seed <= 3; ++seed) {
          IssSession t = holes;
          const auto o = run(t, glue_tracked(tracked_c2(d, along, s0, no_dip), seed));
          CAPTURE(d);
          CAPTURE(along);
          CAPTURE(s0);
          CAPTURE(seed);
          CHECK_MESSAGE(o.applied, o.text);
          tracked += o.applied;
          const auto ts = t.network().stats();
          tracked_genus1 += o.applied && ts.boundary_loops == 2 && ts.euler_characteristic == -2 &&
                            ts.consistently_oriented && ts.components == 1;
        }
  CHECK(tracked == 108);
  CHECK(tracked_genus1 == 108);
  // The same tracked C2 dipping onto the wall at mid-handle, where the middle profile (z = 52 mm)
  // runs: a real touch in between, 40 mm of arc from either end's meeting — still refused.
  for (unsigned seed = 1; seed <= 3; ++seed) {
    IssSession t = holes;
    const auto o =
        must_reject(t, glue_tracked(tracked_c2(0.002, 0.006, 0.5, on_cylinder(0.0, 0.0525)), seed), rules::kGlue);
    CAPTURE(seed);
    CHECK(o.text.find("gluing curve C2 must run from one border to the other") != std::string::npos);
    CHECK(o.text.find("meets it 3 times") != std::string::npos);
  }
}
