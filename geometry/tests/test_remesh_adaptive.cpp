// Adaptive remeshing (§2.2.2, STEP 0 + AR) end to end: a sphere keeps a uniform density; on a
// torus the edge length follows max|κ| by the ratio the target rule predicts; fandisk's sharp
// edges and corners survive within 1e-6 of the diagonal; a grid built to make split and collapse
// cycle terminates and settles; no pass ever leaves a flipped or zero-area face; the size
// options; uniform, AR and LF; bad arguments; Cancel at a pass boundary; the final quality and
// valence passes; the chord check.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <tuple>
#include <vector>

#include "fires/geometry/mesh_measures.hpp"
#include "fires/geometry/mesh_validation.hpp"
#include "fires/geometry/noise.hpp"
#include "fires/geometry/primitives.hpp"
#include "fires/geometry/remesh/features.hpp"
#include "fires/geometry/remesh/remesh.hpp"
#include "fires/geometry/remesh/remesh_metrics.hpp"
#include "fires/geometry/remesh/sizing.hpp"
#include "fires/geometry/simplify/triangle_bvh.hpp"
#include "fires/test/support.hpp"

using namespace fires::geometry;

namespace {

struct EdgeStats {
  double mean = 0, cv = 0;  // coefficient of variation
};
EdgeStats edge_stats(const TriMesh& m) {
  double s = 0, s2 = 0;
  for (const auto e : m.edges()) {
    const double l = m.calc_edge_length(e);
    s += l, s2 += l * l;
  }
  const double n = static_cast<double>(m.n_edges());
  EdgeStats r;
  r.mean = s / n;
  r.cv = std::sqrt(std::max(0.0, s2 / n - r.mean * r.mean)) / r.mean;
  return r;
}

// Faces with no area, or turned against the surface's outward direction `out` at their centroid.
template <class Outward>
std::size_t bad_faces(const TriMesh& mesh, Outward out) {
  std::size_t bad = 0;
  for (const auto f : mesh.faces()) {
    Vec3 p[3];
    int k = 0;
    for (const auto v : mesh.fv_range(f)) p[k++] = mesh.point(v);
    const Vec3 n = OpenMesh::cross(p[1] - p[0], p[2] - p[0]);
    const double scale = std::max({(p[1] - p[0]).sqrnorm(), (p[2] - p[1]).sqrnorm(), (p[0] - p[2]).sqrnorm()});
    if (!(n.norm() > 1e-10 * scale) || !(OpenMesh::dot(n, out((p[0] + p[1] + p[2]) / 3.0)) > 0)) ++bad;
  }
  return bad;
}

double segment_distance(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 d = b - a;
  const double l2 = d.sqrnorm();
  const double u = l2 > 0 ? std::clamp(OpenMesh::dot(p - a, d) / l2, 0.0, 1.0) : 0.0;
  return (p - (a + u * d)).norm();
}

// Distance from p to the nearest segment of a set.
double to_segments(const Vec3& p, const std::vector<std::pair<Vec3, Vec3>>& s) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& [a, b] : s) best = std::min(best, segment_distance(p, a, b));
  return best;
}

std::vector<std::pair<Vec3, Vec3>> feature_segments(const TriMesh& m, const MeshFeatures& f) {
  std::vector<std::pair<Vec3, Vec3>> out;
  for (const auto e : m.edges())
    if (f.edge[e.idx()]) {
      const auto h = m.halfedge_handle(e, 0);
      out.push_back({m.point(m.from_vertex_handle(h)), m.point(m.to_vertex_handle(h))});
    }
  return out;
}

PolygonSoup to_soup(const TriMesh& m) {
  PolygonSoup s;
  for (const auto v : m.vertices()) s.points.push_back(m.point(v));
  for (const auto f : m.faces()) {
    std::vector<int> face;
    for (const auto v : m.fv_range(f)) face.push_back(v.idx());
    s.faces.push_back(face);
  }
  return s;
}

}  // namespace

TEST_CASE("a sphere remeshed adaptively keeps a uniform density at the length the error rule gives") {
  TriMesh mesh = make_icosphere(5, 1.0);  // 10242 vertices, edge ≈ 0.035
  RemeshOptions o;
  o.error = 2e-3;  // l(κ = 1) = sqrt(6ε − 3ε²) ≈ 0.11
  const RemeshReport rep = remesh(mesh, o);
  const double l = edge_length_for_error(1.0, o.error);
  const EdgeStats s = edge_stats(mesh);
  CHECK(s.mean == doctest::Approx(l).epsilon(0.15));
  CHECK(s.cv < 0.2);
  CHECK(static_cast<double>(mesh.n_vertices()) == doctest::Approx(rep.predicted_vertices).epsilon(0.25));
  // Uniform density: the mean edge length per octant varies by less than 5%.
  double sum[8] = {0}, n[8] = {0};
  for (const auto e : mesh.edges()) {
    const auto h = mesh.halfedge_handle(e, 0);
    const Vec3 c = 0.5 * (mesh.point(mesh.from_vertex_handle(h)) + mesh.point(mesh.to_vertex_handle(h)));
    const int k = (c[0] > 0) + 2 * (c[1] > 0) + 4 * (c[2] > 0);
    sum[k] += mesh.calc_edge_length(e), n[k] += 1;
  }
  double lo = 1e9, hi = 0;
  for (int k = 0; k < 8; ++k) lo = std::min(lo, sum[k] / n[k]), hi = std::max(hi, sum[k] / n[k]);
  CHECK(hi / lo < 1.05);
  const MeshQuality q = mesh_quality(mesh);
  CHECK(q.min_angle_deg > 25.0);
  CHECK(q.valence6_pct > 70.0);
  for (const auto v : mesh.vertices()) CHECK(mesh.point(v).norm() == doctest::Approx(1.0).epsilon(1e-3));
}

TEST_CASE("on a torus the edge length follows max|κ|: shorter on the inner equator, by the predicted ratio") {
  const double R = 1.0, r = 0.6;  // max|κ|: 1/(R − r) = 2.5 inside, 1/r = 1.67 outside
  TriMesh mesh = make_torus(R, r, 160, 96);
  RemeshOptions o;
  o.error = 1.5e-3;
  remesh(mesh, o);
  double inner = 0, outer = 0;
  int ni = 0, no = 0;
  for (const auto e : mesh.edges()) {
    const auto h = mesh.halfedge_handle(e, 0);
    const Vec3 c = 0.5 * (mesh.point(mesh.from_vertex_handle(h)) + mesh.point(mesh.to_vertex_handle(h)));
    const double rho = std::hypot(c[0], c[1]);
    if (rho < R - r + 0.03) inner += mesh.calc_edge_length(e), ++ni;
    if (rho > R + r - 0.03) outer += mesh.calc_edge_length(e), ++no;
  }
  REQUIRE(ni > 20);
  REQUIRE(no > 20);
  const double predicted = edge_length_for_error(1.0 / (R - r), o.error) / edge_length_for_error(1.0 / r, o.error);
  const double measured = (inner / ni) / (outer / no);
  MESSAGE("inner/outer edge length " << measured << ", predicted " << predicted);
  // The split/collapse band [4/5, 4/3] of the target leaves some slack: within 10%.
  CHECK(measured == doctest::Approx(predicted).epsilon(0.1));
  CHECK(measured < 0.93);
}

TEST_CASE("fandisk: sharp edges and corners survive; with pinning within 1e-6 of the diagonal") {
  const std::string shared = fires::test::shared_dir();
  if (shared.empty()) {
    MESSAGE("skipped: ../shared/meshes not found");
    return;
  }
  const TriMesh input = load_trimesh(shared + "/meshes/fandisk.off").mesh;
  const double diag = bounding_box_diagonal(input), tol = 1e-6 * diag;
  const MeshFeatures fin = detect_features(input);
  const auto in_segments = feature_segments(input, fin);
  // The dihedral angle at a kept crease moves by a degree or two when the faces around it
  // change, so the output's features are read with 4 degrees of slack on either side: its
  // edges sharper than 48 degrees must lie on the input's polylines, and the input's polylines
  // must be covered by its edges sharper than 40 degrees.
  struct Worst {
    double vertex = 0, edge = 0, cover = 0;
  };
  auto measure = [&](const TriMesh& mesh) {
    const MeshFeatures sharp = detect_features(mesh, {.angle_deg = 48}),
                       soft = detect_features(mesh, {.angle_deg = 40});
    const auto out_segments = feature_segments(mesh, sharp), cover = feature_segments(mesh, soft);
    REQUIRE(!out_segments.empty());
    Worst w;
    for (const auto& [a, b] : out_segments) {
      for (double t : {0.0, 1.0}) w.vertex = std::max(w.vertex, to_segments(a + t * (b - a), in_segments));
      for (double t : {0.25, 0.5, 0.75}) w.edge = std::max(w.edge, to_segments(a + t * (b - a), in_segments));
    }
    for (const auto& [a, b] : in_segments)
      for (double t : {0.0, 0.5, 1.0}) w.cover = std::max(w.cover, to_segments(a + t * (b - a), cover));
    // Every corner is still a vertex, at exactly its place.
    std::size_t corners = 0;
    for (const auto v : input.vertices()) {
      if (fin.role[v.idx()] != FeatureRole::Corner) continue;
      ++corners;
      double best = std::numeric_limits<double>::infinity();
      for (const auto u : mesh.vertices()) best = std::min(best, (mesh.point(u) - input.point(v)).norm());
      CHECK(best == 0.0);
    }
    CHECK(corners == 25);
    return w;
  };
  SUBCASE("default: feature vertices slide on the polylines, edges are chords within the error bound") {
    TriMesh mesh = input;
    const RemeshReport rep = remesh(mesh);
    CHECK(rep.sharp_edges == fin.sharp_edges);
    CHECK(mesh.n_vertices() < input.n_vertices() / 2);
    const Worst w = measure(mesh);
    CHECK(w.vertex <= tol);
    CHECK(w.edge <= 2.0 * rep.error);
    CHECK(w.cover <= 2.0 * rep.error);
    const MeshQuality q = mesh_quality(mesh);
    CHECK(q.narrow_sectors == 1);
    CHECK(q.min_angle_outside_sectors_deg > 15.0);
  }
  SUBCASE("pinned within 1e-6 of the diagonal: vertices and edges on the input's polylines") {
    TriMesh mesh = input;
    RemeshOptions o;
    o.pin_tolerance_fraction = 1e-6;
    const RemeshReport rep = remesh(mesh, o);
    CHECK(rep.pinned > 0);
    const Worst w = measure(mesh);
    CHECK(w.vertex <= tol);
    CHECK(w.edge <= tol);
    CHECK(w.cover <= tol);
  }
}

TEST_CASE("termination: a grid made to cycle split and collapse stops, and stops cycling") {
  // Edges of 1.4 and 0.7 times the target: every long edge is split into halves shorter than
  // 4/5 of the target, and collapsing a short edge would make one longer than 4/3 — without the
  // collapse guard, split and collapse would undo each other on every edge, every iteration.
  auto grid = [] { return make_grid(15, 29, 14 * 1.4, 28 * 0.7); };
  TriMesh mesh = grid();
  const std::size_t edges = mesh.n_edges();
  RemeshOptions o;
  o.method = RemeshMethod::Uniform;
  o.edge_length = 1.0;
  o.iterations = 30;
  const RemeshReport rep = remesh(mesh, o);
  CHECK(rep.iterations <= 30);
  REQUIRE(rep.history.size() >= 5);
  const auto& first = rep.history.front();
  CHECK(first.splits > edges / 4);  // the long edges
  // Afterwards only a few edges still change (near the fixed boundary, as the relaxation moves
  // vertices across the thresholds), never a cycle of the whole grid: the last five iterations
  // touch fewer than 3% of the edges each.
  for (std::size_t k = rep.history.size() - 5; k < rep.history.size(); ++k) {
    CAPTURE(k);
    CHECK(rep.history[k].splits + rep.history[k].collapses < 3 * edges / 100);
  }
  const EdgeStats s = edge_stats(mesh);
  CHECK(s.mean == doctest::Approx(1.0).epsilon(0.2));
  // A mesh that is already what the rules want converges: the test of §2.2.2 stops the loop.
  TriMesh sphere = make_icosphere(3, 1.0);
  RemeshOptions so;
  so.method = RemeshMethod::Uniform;
  so.edge_length = edge_lengths(sphere).mean;
  so.iterations = 30;
  so.tolerance = 1e-2;
  const RemeshReport rs = remesh(sphere, so);
  CHECK(rs.converged);
  CHECK(rs.stop == "converged");
  CHECK(rs.iterations < 30);
  // The cap alone ends a run that has not converged.
  TriMesh capped = grid();
  o.iterations = 2;
  o.tolerance = 0;
  const RemeshReport r2 = remesh(capped, o);
  CHECK(r2.iterations == 2);
  CHECK(r2.stop == "iteration cap");
}

TEST_CASE("no pass ever leaves a flipped or zero-area face") {
  // Noise of a fifth of an edge: every face of a sound remesh faces outwards.
  TriMesh bumpy = make_icosphere(4, 1.0);
  add_noise(bumpy, {0.2, 0.2, 2});
  auto radial = [](const Vec3& c) { return c; };
  auto tube = [](const Vec3& c) {  // torus (R = 1): away from the tube's centre line
    const double rho = std::hypot(c[0], c[1]);
    return c - Vec3(c[0] / rho, c[1] / rho, 0.0);
  };
  auto up = [](const Vec3&) { return Vec3(0, 0, 1); };
  struct Case {
    const char* name;
    TriMesh mesh;
    RemeshMethod method;
    std::function<Vec3(const Vec3&)> out;
  };
  std::vector<Case> cases;
  cases.push_back({"bumpy sphere, adaptive", bumpy, RemeshMethod::Adaptive, radial});
  cases.push_back({"bumpy sphere, uniform", bumpy, RemeshMethod::Uniform, radial});
  cases.push_back({"bumpy sphere, ar", bumpy, RemeshMethod::AR, radial});
  cases.push_back({"bumpy sphere, lf", bumpy, RemeshMethod::LF, radial});
  cases.push_back({"torus, adaptive", make_torus(1.0, 0.3, 60, 24), RemeshMethod::Adaptive, tube});
  cases.push_back({"jittered grid, adaptive", make_grid(25, 25, 1.0, 1.0, 0.3), RemeshMethod::Adaptive, up});
  for (auto& c : cases) {
    CAPTURE(std::string(c.name));
    REQUIRE(bad_faces(c.mesh, c.out) == 0);
    std::size_t passes = 0, bad = 0;
    RemeshOptions o;
    o.method = c.method;
    o.iterations = 6;
    o.observer = [&](const std::string&, const TriMesh& m) {
      ++passes;
      bad += bad_faces(m, c.out);
    };
    remesh(c.mesh, o);
    CHECK(passes > 0);
    CHECK(bad == 0);
    CHECK(bad_faces(c.mesh, c.out) == 0);
    CHECK(validate(to_soup(c.mesh)).ok());
  }
}

TEST_CASE("size options: --vertices and --edge-length steer the count; uniform uses the constant length") {
  const TriMesh input = make_torus(1.0, 0.4, 120, 48);
  {
    TriMesh mesh = input;
    RemeshOptions o;
    o.vertices = 3000;
    const RemeshReport rep = remesh(mesh, o);
    CHECK(rep.predicted_vertices == doctest::Approx(3000).epsilon(0.02));
    CHECK(static_cast<double>(mesh.n_vertices()) == doctest::Approx(3000).epsilon(0.3));
  }
  {
    TriMesh mesh = input;
    RemeshOptions o;
    o.method = RemeshMethod::Uniform;
    o.edge_length = 0.1;
    remesh(mesh, o);
    CHECK(edge_stats(mesh).mean == doctest::Approx(0.1).epsilon(0.15));
    CHECK(edge_stats(mesh).cv < 0.2);
  }
  {
    TriMesh mesh = input;
    RemeshOptions o;
    o.method = RemeshMethod::AR;
    const RemeshReport rep = remesh(mesh, o);
    CHECK(mesh.n_vertices() == input.n_vertices());
    CHECK(mesh.n_faces() == input.n_faces());
    CHECK(rep.iterations == 20);
  }
  TriMesh mesh = input;
  RemeshOptions two_sizes;
  two_sizes.edge_length = 0.1;
  two_sizes.vertices = 100;
  CHECK_THROWS_AS(remesh(mesh, two_sizes), std::invalid_argument);
  RemeshOptions negative;
  negative.iterations = -1;
  CHECK_THROWS_AS(remesh(mesh, negative), std::invalid_argument);
  TriMesh empty;
  CHECK_THROWS_AS(remesh(empty), std::invalid_argument);
  CHECK(parse_remesh_method("lf") == RemeshMethod::LF);
  CHECK_THROWS_AS(parse_remesh_method("isotropic"), std::invalid_argument);
}

TEST_CASE("cancel: remesh stops at the next pass boundary with a valid mesh, and says so") {
  TriMesh input = make_icosphere(4, 1.0);
  add_noise(input, {0.2, 0.2, 3});
  auto radial = [](const Vec3& c) { return c; };
  {
    // Asked before the first pass: the mesh stays the input, bit for bit.
    TriMesh mesh = input;
    RemeshOptions o;
    o.cancel = [] { return true; };
    const RemeshReport rep = remesh(mesh, o);
    CHECK(rep.cancelled);
    CHECK(rep.stop == "cancelled");
    CHECK(rep.iterations == 0);
    REQUIRE(mesh.n_vertices() == input.n_vertices());
    for (const auto v : mesh.vertices()) CHECK(mesh.point(v) == input.point(v));
  }
  for (const RemeshMethod method : {RemeshMethod::Adaptive, RemeshMethod::Uniform}) {
    CAPTURE(to_string(method));
    // Asked before the first pass, then after every pass: true at the 6th question, right after
    // iteration 2's split pass, so no later pass runs.
    TriMesh mesh = input;
    RemeshOptions o;
    o.method = method;
    o.iterations = 8;
    o.tolerance = 0;
    std::vector<std::string> passes;
    int asked = 0;
    o.observer = [&](const std::string& pass, const TriMesh&) { passes.push_back(pass); };
    o.cancel = [&] { return ++asked > 5; };
    const RemeshReport rep = remesh(mesh, o);
    CHECK(rep.cancelled);
    CHECK(rep.stop == "cancelled");
    CHECK_FALSE(rep.converged);
    CHECK(asked == 6);
    REQUIRE(passes.size() == 5);
    CHECK(passes.back() == "split");
    CHECK(rep.iterations == 1);
    CHECK(rep.quality_flips + rep.quality_collapses + rep.quality_moves == 0);  // the quality pass never ran
    CHECK(mesh.n_vertices() != input.n_vertices());                             // the split pass did run
    CHECK(validate(to_soup(mesh)).ok());
    CHECK(bad_faces(mesh, radial) == 0);
  }
  {
    // AR alone: cancelled after its 3rd of 20 iterations.
    TriMesh mesh = input;
    RemeshOptions o;
    o.method = RemeshMethod::AR;
    int asked = 0;
    o.cancel = [&] { return ++asked > 3; };
    const RemeshReport rep = remesh(mesh, o);
    CHECK(rep.cancelled);
    CHECK(rep.iterations == 3);
    CHECK(mesh.n_vertices() == input.n_vertices());
    CHECK(validate(to_soup(mesh)).ok());
    CHECK(bad_faces(mesh, radial) == 0);
  }
}

TEST_CASE("the final passes: angles of 25 degrees or more and valence 6, also next to boundaries") {
  // A bumpy torus (closed, curvature varies) and a jittered grid (a boundary all round, where
  // flips cannot remove bad triangles: the collapses and the sliding moves along the boundary do).
  TriMesh torus = make_torus(1.0, 0.35, 90, 36);
  add_noise(torus, {0.15, 0.15, 11});
  struct Case {
    const char* name;
    TriMesh mesh;
    double valence6_pct;  // the grid has ~230 interior vertices: one vertex is 0.4 %
  };
  for (const Case& c :
       {Case{"bumpy torus", torus, 75.0}, Case{"jittered grid", make_grid(40, 40, 1.0, 1.0, 0.3), 73.0}}) {
    CAPTURE(std::string(c.name));
    auto run = [&](bool final_passes) {
      TriMesh mesh = c.mesh;
      RemeshOptions o;
      o.quality_pass = o.valence_pass = final_passes;
      const RemeshReport rep = remesh(mesh, o);
      CHECK(validate(to_soup(mesh)).ok());
      const MeshQuality q = mesh_quality(mesh);
      MESSAGE(std::string(c.name) << (final_passes ? " with" : " without") << " the final passes: " << mesh.n_vertices()
                                  << " vertices, min angle " << q.min_angle_outside_sectors_deg << " deg outside "
                                  << q.narrow_sectors << " sectors, " << q.below_30_pct << " % below 30 deg, valence 6 "
                                  << q.valence6_pct << " %, " << rep.valence_flips << " valence flips");
      return q;
    };
    const MeshQuality without = run(false), with = run(true);
    CHECK(with.min_angle_outside_sectors_deg >= 25.0);
    CHECK(with.min_angle_outside_sectors_deg > without.min_angle_outside_sectors_deg);
    CHECK(with.below_30_pct < without.below_30_pct);
    CHECK(with.valence6_pct >= c.valence6_pct);
  }
}

TEST_CASE("the chord check: where the curvature's prediction falls short, the measured chord error lowers the sizing") {
  // Horse's hooves end in tight rims whose curvature the 1-ring average of κ underestimates
  // several times: there the chords of the curvature-driven mesh miss the input by 3 ε. The
  // chord check measures every chord's midpoint and refines where it misses by more than 1.2 ε.
  const std::string shared = fires::test::shared_dir();
  if (shared.empty()) {
    MESSAGE("skipped: ../shared/meshes not found");
    return;
  }
  const TriMesh input = load_trimesh(shared + "/meshes/horse.ply").mesh;
  const TriangleBVH surface(input);
  auto run = [&](bool chord_check) {
    TriMesh mesh = input;
    RemeshOptions o;
    o.chord_check = chord_check;
    const RemeshReport rep = remesh(mesh, o);
    CHECK(validate(to_soup(mesh)).ok());
    double worst = 0;
    std::size_t over = 0;
    for (const auto e : mesh.edges()) {
      const auto h = mesh.halfedge_handle(e, 0);
      const Vec3 mid = 0.5 * (mesh.point(mesh.from_vertex_handle(h)) + mesh.point(mesh.to_vertex_handle(h)));
      const double d = std::sqrt(surface.closest(mid).distance_sq) / rep.error;
      worst = std::max(worst, d);
      over += d > 1.2;
    }
    MESSAGE((chord_check ? std::string("with") : std::string("without"))
            << " the chord check: " << mesh.n_vertices() << " vertices, worst chord midpoint " << worst << " eps, "
            << over << " edges beyond 1.2 eps");
    return std::tuple{worst, over, mesh.n_vertices()};
  };
  const auto [worst_off, over_off, n_off] = run(false);
  const auto [worst_on, over_on, n_on] = run(true);
  CHECK(worst_off > 2.5);  // the prediction's shortfall this test is about
  CHECK(worst_on < 0.85 * worst_off);
  CHECK(over_on < over_off);
  CHECK(n_on > n_off);
  CHECK(n_on < 1.2 * n_off);  // local refinement, not a finer mesh everywhere
}
