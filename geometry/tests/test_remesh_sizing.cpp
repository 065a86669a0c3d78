// Feature detection and the curvature-driven target length of STEP 0 (§2.2.2): the error rule
// l(κ, ε) = sqrt(6ε/κ − 3ε²), its value on a sphere and a torus, the gradation limit, the
// vertex-count prediction; cube and fandisk features (edges, corners, narrow sectors), and scan
// noise that must not count as a feature; the creases rule and the gradation pass alone.
#include <doctest/doctest.h>

#include <cmath>

#include "fires/geometry/mesh_measures.hpp"
#include "fires/geometry/mesh_validation.hpp"
#include "fires/geometry/noise.hpp"
#include "fires/geometry/primitives.hpp"
#include "fires/geometry/remesh/features.hpp"
#include "fires/geometry/remesh/sizing.hpp"
#include "fires/test/support.hpp"

using namespace fires::geometry;

namespace {
constexpr double kPi = 3.14159265358979323846;
}

TEST_CASE("the error rule: an equilateral triangle of side l(κ, ε) on a sphere of radius 1/κ deviates by ε") {
  const double r = 2.0, eps = 0.01;
  const double l = edge_length_for_error(1.0 / r, eps);
  // Circumradius of the triangle l/√3; its centre lies r − sqrt(r² − l²/3) below the sphere.
  CHECK(r - std::sqrt(r * r - l * l / 3.0) == doctest::Approx(eps).epsilon(1e-12));
  CHECK(std::isinf(edge_length_for_error(0.0, eps)));
  CHECK(edge_length_for_error(1e9, eps) == 0.0);
}

TEST_CASE("sizing on a sphere is uniform and predicts the vertex count of an isotropic mesh") {
  const TriMesh sphere = make_icosphere(4, 1.0);  // 2562 vertices
  const MeshFeatures f = detect_features(sphere);
  CHECK(f.feature_edges() == 0);
  const Eigen::VectorXd kappa = sizing_curvature(sphere, f);
  CHECK(kappa.minCoeff() == doctest::Approx(1.0).epsilon(0.03));
  CHECK(kappa.maxCoeff() == doctest::Approx(1.0).epsilon(0.03));
  SizingOptions o;
  o.error = 1e-3;
  o.min_length = 1e-4;
  o.max_length = 1.0;
  const Eigen::VectorXd l = curvature_sizing(sphere, f, kappa, o);
  const double expected = edge_length_for_error(1.0, o.error);
  CHECK(l.minCoeff() == doctest::Approx(expected).epsilon(0.02));
  CHECK(l.maxCoeff() == doctest::Approx(expected).epsilon(0.02));
  // 4π / (√3/4 l²) / 2 vertices on the unit sphere (within the 2% of the polyhedral area).
  const double count = 2.0 * 4.0 * kPi / (std::sqrt(3.0) * expected * expected);
  CHECK(predicted_vertex_count(sphere, l) == doctest::Approx(count).epsilon(0.03));
  // The clamps.
  o.max_length = 0.5 * expected;
  CHECK(curvature_sizing(sphere, f, kappa, o).maxCoeff() == doctest::Approx(o.max_length));
  o.max_length = 1.0;
  o.min_length = 2.0 * expected;
  CHECK(curvature_sizing(sphere, f, kappa, o).minCoeff() == doctest::Approx(o.min_length));
}

TEST_CASE("sizing on a torus follows max|κ|: the inner equator gets the shorter target, by the rule's ratio") {
  const double R = 1.0, r = 0.6;  // inner max|κ| = 1/(R − r) = 2.5 > 1/r = 1.67 on the outer equator
  const TriMesh torus = make_torus(R, r, 160, 96);
  const MeshFeatures f = detect_features(torus);
  const Eigen::VectorXd kappa = sizing_curvature(torus, f);
  SizingOptions o;
  o.error = 1e-3;
  o.min_length = 1e-4;
  o.max_length = 1.0;
  o.gradation = 10.0;  // no gradation limit in the way of the comparison
  const Eigen::VectorXd l = curvature_sizing(torus, f, kappa, o);
  double inner = 0, outer = 0;
  int ni = 0, no = 0;
  for (const auto v : torus.vertices()) {
    const Vec3 p = torus.point(v);
    const double rho = std::hypot(p[0], p[1]);
    if (rho < R - r + 1e-3) inner += l[v.idx()], ++ni;
    if (rho > R + r - 1e-3) outer += l[v.idx()], ++no;
  }
  REQUIRE(ni > 0);
  REQUIRE(no > 0);
  const double predicted = edge_length_for_error(1.0 / (R - r), o.error) / edge_length_for_error(1.0 / r, o.error);
  CHECK(predicted == doctest::Approx(0.8165).epsilon(0.01));
  CHECK((inner / ni) / (outer / no) == doctest::Approx(predicted).epsilon(0.05));
}

TEST_CASE("the gradation bounds how fast the target grows with distance") {
  TriMesh grid = make_grid(41, 41, 4.0, 4.0);
  const MeshFeatures f = detect_features(grid);  // the boundary is a feature; its corners too
  CHECK(f.boundary_edges == 160);
  CHECK(f.corners == 4);
  Eigen::VectorXd kappa = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(grid.n_vertices()));
  kappa[20 * 41 + 20] = 1e4;  // one sharp spike in the middle
  SizingOptions o;
  o.error = 1e-3;
  o.min_length = 0.01;
  o.max_length = 1.0;
  o.gradation = 0.25;
  const Eigen::VectorXd l = curvature_sizing(grid, f, kappa, o);
  CHECK(l[20 * 41 + 20] == doctest::Approx(0.01));
  for (const auto e : grid.edges()) {
    const auto h = grid.halfedge_handle(e, 0);
    const int a = grid.from_vertex_handle(h).idx(), b = grid.to_vertex_handle(h).idx();
    CHECK(std::abs(l[a] - l[b]) <= o.gradation * grid.calc_edge_length(e) + 1e-12);
  }
  CHECK_THROWS_AS(curvature_sizing(grid, f, kappa, {.error = 0, .min_length = 1, .max_length = 2}),
                  std::invalid_argument);
  CHECK_THROWS_AS(curvature_sizing(grid, f, kappa, {.error = 1, .min_length = 2, .max_length = 1}),
                  std::invalid_argument);
}

TEST_CASE("cube features: 12 sharp edges as polylines between 8 corners; the corners' sectors are 90 degrees") {
  const TriMesh cube = make_cube_grid(4);
  const MeshFeatures f = detect_features(cube);
  CHECK(f.sharp_edges == 12 * 4);
  CHECK(f.corners == 8);
  CHECK(f.polylines.size() == 12);
  CHECK(narrow_feature_sectors(cube, f, 89.0 * kPi / 180.0).empty());
  CHECK(narrow_feature_sectors(cube, f, 91.0 * kPi / 180.0).size() == 8 * 3);
  // With the feature angle above 90 degrees there is nothing left.
  CHECK(detect_features(cube, {.angle_deg = 95}).feature_edges() == 0);
  CHECK_THROWS_AS(detect_features(cube, {.angle_deg = 0}), std::invalid_argument);
}

TEST_CASE("scan noise is not a feature: isolated sharp edges are dropped") {
  TriMesh sphere = make_icosphere(4, 1.0);
  add_noise(sphere, {1.0, 0.5, 3});  // strong noise: some edges pass 44 degrees here and there
  const std::vector<double> dihedral = dihedral_angles(sphere);
  std::size_t above = 0;
  for (double d : dihedral) above += d > 44.0 * kPi / 180.0;
  CHECK(above > 0);
  const MeshFeatures f = detect_features(sphere);
  CHECK(f.sharp_edges < above);
}

TEST_CASE("fandisk: one connected set of sharp edges, 25 corners and the 19.4 degree sector") {
  const std::string shared = fires::test::shared_dir();
  if (shared.empty()) {
    MESSAGE("skipped: ../shared/meshes not found");
    return;
  }
  const TriMesh fandisk = load_trimesh(shared + "/meshes/fandisk.off").mesh;
  const MeshFeatures f = detect_features(fandisk);
  CHECK(f.sharp_edges == 707);
  CHECK(f.corners == 25);
  const auto sectors = narrow_feature_sectors(fandisk, f, 25.0 * kPi / 180.0);
  REQUIRE(sectors.size() == 1);
  CHECK(sectors[0].angle * 180.0 / kPi == doctest::Approx(19.38).epsilon(0.005));
  // By default nothing but the corners is fixed; a zero tolerance pins every vertex where a
  // polyline bends at all, a coarse one only the strong bends.
  CHECK(f.pinned == 0);
  std::size_t on_curves = 0;
  for (const auto r : f.role) on_curves += r != FeatureRole::Free;
  const MeshFeatures all = detect_features(fandisk, {.tolerance = 0.0});
  CHECK(all.pinned + all.corners <= on_curves);
  CHECK(all.pinned + all.corners > on_curves / 2);
  const MeshFeatures coarse = detect_features(fandisk, {.tolerance = 0.01 * bounding_box_diagonal(fandisk)});
  CHECK(coarse.pinned < all.pinned / 3);
}

namespace {
// A grid over [0, w] × [0, w] folded along x = w/2 by `fold` radians (a tent: both halves rise
// towards the fold line), so that the fold's dihedral angle is `fold` and nothing else bends.
TriMesh make_folded_grid(int n, double w, double fold) {
  TriMesh grid = make_grid(n, n, w, w);
  for (const auto v : grid.vertices()) {
    Vec3 p = grid.point(v);
    p[2] = (0.5 * w - std::abs(p[0] - 0.5 * w)) * std::tan(0.5 * fold);
    grid.set_point(v, p);
  }
  return grid;
}
}  // namespace

TEST_CASE("creases: a fold of the coarse input bounds the target by 4 eps / sin(theta); a fine input does not") {
  const double fold = 30.0 * kPi / 180.0, eps = 1e-3;
  // 11 × 11 vertices on a 1 × 1 square: faces 0.1 wide, so both faces of a fold edge reach
  // 0.07 >> 2 eps / sin(theta) = 0.004 from it.
  const TriMesh coarse = make_folded_grid(11, 1.0, fold);
  const MeshFeatures f = detect_features(coarse);  // 30 degrees: not a feature
  CHECK(f.sharp_edges == 0);
  const Eigen::VectorXd kappa = sizing_curvature(coarse, f);
  SizingOptions o;
  o.error = eps;
  o.min_length = eps;
  o.max_length = 1.0;
  o.gradation = 100.0;  // no gradation: the bound itself is checked
  const Eigen::VectorXd without = curvature_sizing(coarse, f, kappa, o);
  o.creases = true;
  const Eigen::VectorXd with = curvature_sizing(coarse, f, kappa, o);
  const double bound = 4.0 * eps / std::sin(fold);  // 0.008
  int on_fold = 0;
  for (const auto v : coarse.vertices()) {
    const double x = coarse.point(v)[0];
    if (std::abs(x - 0.5) < 1e-9 && !coarse.is_boundary(v)) {
      ++on_fold;
      // Where the input is flat on both sides, a chord of this length across the fold keeps
      // within eps of it; the vertex curvature, spread over the 1-ring, asks for much more.
      CHECK(with[v.idx()] == doctest::Approx(bound));
      CHECK(without[v.idx()] > 2.0 * bound);
    } else if (std::abs(x - 0.5) > 0.15) {
      CHECK(with[v.idx()] == doctest::Approx(without[v.idx()]));
    }
  }
  CHECK(on_fold == 9);
  // The same fold sampled finely (faces 0.01 wide) at eps = 5e-3: both faces reach less than
  // 2 eps / sin(theta) = 0.02 from the fold, so no single fold edge can cost eps, and the rule
  // leaves the curvature's target alone, although it would have asked for less (0.04).
  const TriMesh fine = make_folded_grid(101, 1.0, fold);
  const MeshFeatures ff = detect_features(fine);
  const Eigen::VectorXd kf = sizing_curvature(fine, ff);
  o.error = 5e-3;
  o.creases = false;
  const Eigen::VectorXd fine_without = curvature_sizing(fine, ff, kf, o);
  o.creases = true;
  const Eigen::VectorXd fine_with = curvature_sizing(fine, ff, kf, o);
  CHECK((fine_with - fine_without).cwiseAbs().maxCoeff() == 0.0);
  CHECK(fine_without[50 * 101 + 50] > 4.0 * o.error / std::sin(fold));
}

TEST_CASE("grade_sizing alone: lengths only fall, and neighbours differ by at most gamma times their distance") {
  const TriMesh grid = make_grid(21, 21, 2.0, 2.0);
  Eigen::VectorXd l = Eigen::VectorXd::Constant(static_cast<Eigen::Index>(grid.n_vertices()), 1.0);
  l[10 * 21 + 10] = 0.01;
  const Eigen::VectorXd before = l;
  grade_sizing(grid, l, 0.5);
  CHECK(l[10 * 21 + 10] == 0.01);
  CHECK((l.array() <= before.array()).all());
  for (const auto e : grid.edges()) {
    const auto h = grid.halfedge_handle(e, 0);
    const int a = grid.from_vertex_handle(h).idx(), b = grid.to_vertex_handle(h).idx();
    CHECK(std::abs(l[a] - l[b]) <= 0.5 * grid.calc_edge_length(e) + 1e-12);
  }
  // The neighbour of the small value: 0.01 + 0.5 × 0.1.
  CHECK(l[10 * 21 + 11] == doctest::Approx(0.06));
  Eigen::VectorXd wrong(3);
  CHECK_THROWS_AS(grade_sizing(grid, wrong, 0.5), std::invalid_argument);
}
