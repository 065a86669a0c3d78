// Mesh regularization on fixed connectivity (§2.2.1): LF and AR move vertices only in the tangent
// plane, reduce the area variance of an irregular mesh, respect the step rule 2.48, keep fixed
// and sliding vertices where they belong, never flip a face; the diffusivity of eq. 2.41 as
// printed is nearly constant, the rational reading is not; AR changes the curvature less than
// LF on a curved surface; the Table 2.3 measures are zero for an unchanged mesh.
#include <doctest/doctest.h>

#include <cmath>

#include "fires/geometry/coordinates.hpp"
#include "fires/geometry/mesh_measures.hpp"
#include "fires/geometry/noise.hpp"
#include "fires/geometry/primitives.hpp"
#include "fires/geometry/remesh/regularization.hpp"
#include "fires/geometry/remesh/remesh_metrics.hpp"
#include "fires/geometry/vertex_area.hpp"

using namespace fires::geometry;

namespace {

double area_variance(const TriMesh& m) {
  const Eigen::VectorXd a = vertex_areas(m);
  return (a.array() - a.mean()).square().sum();
}

bool no_flipped_face(const TriMesh& before, const TriMesh& after) {
  for (const auto f : after.faces()) {
    Vec3 p[3], q[3];
    int k = 0;
    for (const auto v : after.fv_range(f)) {
      p[k] = before.point(v);
      q[k] = after.point(v);
      ++k;
    }
    const Vec3 n0 = OpenMesh::cross(p[1] - p[0], p[2] - p[0]), n1 = OpenMesh::cross(q[1] - q[0], q[2] - q[0]);
    if (!(OpenMesh::dot(n0, n1) > 0)) return false;
  }
  return true;
}

}  // namespace

TEST_CASE("LF and AR on a jittered plane: tangential moves, boundary fixed, lower area variance, no flips") {
  const TriMesh input = make_grid(30, 30, 1.0, 1.0, 0.4);
  for (const auto method : {RegularizationMethod::LF, RegularizationMethod::AR}) {
    CAPTURE(to_string(method));
    TriMesh mesh = input;
    RegularizationOptions o;
    o.method = method;
    o.iterations = 10;
    const RegularizationReport rep = regularize(mesh, o);
    CHECK(rep.iterations == 10);
    REQUIRE(rep.area_variance.size() == 11);
    CHECK(rep.area_variance.back() < 0.8 * rep.area_variance.front());
    CHECK(area_variance(mesh) == doctest::Approx(rep.area_variance.back()));
    double moved = 0;
    for (const auto v : mesh.vertices()) {
      CHECK(std::abs(mesh.point(v)[2]) < 1e-12);  // stays in the plane z = 0
      if (mesh.is_boundary(v)) CHECK((mesh.point(v) - input.point(v)).norm() == 0.0);
      moved = std::max(moved, (mesh.point(v) - input.point(v)).norm());
    }
    CHECK(moved > 0);
    CHECK(no_flipped_face(input, mesh));
  }
}

TEST_CASE("eq. 2.48: the largest move of the first step is a tenth of the mean edge length") {
  const TriMesh input = make_grid(20, 20, 1.0, 1.0, 0.4);
  TriMesh mesh = input;
  RegularizationOptions o;
  o.method = RegularizationMethod::LF;
  o.iterations = 1;
  o.steps = 1;
  regularize(mesh, o);
  double moved = 0;
  for (const auto v : mesh.vertices()) moved = std::max(moved, (mesh.point(v) - input.point(v)).norm());
  CHECK(moved == doctest::Approx(0.1 * edge_lengths(input).mean).epsilon(1e-9));
}

TEST_CASE("constraints: pinned vertices stay, sliding vertices keep to the line through their neighbours") {
  TriMesh input = make_grid(12, 12, 1.0, 1.0, 0.3);
  TriMesh mesh = input;
  RegularizationConstraints c;
  c.role.assign(mesh.n_vertices(), FeatureRole::Free);
  c.feature_edge.assign(mesh.n_edges(), 0);
  for (const auto e : mesh.edges())
    if (mesh.is_boundary(e)) c.feature_edge[e.idx()] = 1;
  for (const auto v : mesh.vertices())
    if (mesh.is_boundary(v)) c.role[v.idx()] = FeatureRole::Slide;
  for (int corner : {0, 11, 132, 143}) c.role[corner] = FeatureRole::Corner;
  int projected = 0;
  c.project = [&](TriMesh&) { ++projected; };
  RegularizationOptions o;
  o.method = RegularizationMethod::AR;
  o.iterations = 5;
  o.steps = 4;
  regularize(mesh, o, c);
  CHECK(projected == 5 * 4);
  for (const auto v : mesh.vertices()) {
    const Vec3 p = mesh.point(v), p0 = input.point(v);
    if (c.role[v.idx()] == FeatureRole::Corner) CHECK((p - p0).norm() == 0.0);
    if (c.role[v.idx()] == FeatureRole::Slide) {
      // The grid's sides are x = 0, x = 1, y = 0, y = 1 (boundary vertices are not jittered).
      const bool on_x = std::abs(p0[0]) < 1e-12 || std::abs(p0[0] - 1) < 1e-12;
      CHECK((on_x ? p[0] - p0[0] : p[1] - p0[1]) == doctest::Approx(0.0).epsilon(1e-12));
    }
  }
  CHECK(no_flipped_face(input, mesh));
}

TEST_CASE("eq. 2.41: as printed g is nearly constant, the rational reading holds curved vertices back") {
  // Moves on a bumpy sphere with each diffusivity, against the same run with g ≡ 1 (α tiny in
  // the printed form: g → 1/(1 + 1)^0 = 1).
  TriMesh input = make_icosphere(4, 1.0);
  add_noise(input, {0.3, 0.3, 5});
  auto total_move = [&](Diffusivity d, double alpha) {
    TriMesh mesh = input;
    RegularizationOptions o;
    o.iterations = 3;
    o.diffusivity = d;
    o.alpha = alpha;
    regularize(mesh, o);
    double s = 0;
    for (const auto v : mesh.vertices()) s += (mesh.point(v) - input.point(v)).norm();
    return s;
  };
  const double free_move = total_move(Diffusivity::Printed, 1e-9);
  CHECK(total_move(Diffusivity::Printed, 0.05) == doctest::Approx(free_move).epsilon(0.1));
  CHECK(total_move(Diffusivity::Rational, 0.05) < 0.8 * free_move);
}

TEST_CASE("AR keeps the curvature of a bumpy sphere better than LF (Table 2.3's ΔH), and the measures") {
  TriMesh input = make_icosphere(4, 1.0);
  add_noise(input, {0.2, 0.5, 9});
  RegularizationMetrics by[2];
  for (const auto method : {RegularizationMethod::LF, RegularizationMethod::AR}) {
    TriMesh mesh = input;
    RegularizationOptions o;
    o.method = method;
    o.iterations = 5;
    regularize(mesh, o);
    by[method == RegularizationMethod::AR] = regularization_metrics(input, mesh);
  }
  CHECK(by[1].delta_h_pct < by[0].delta_h_pct);
  CHECK(by[1].mean_distance < by[0].mean_distance);
  CHECK(by[0].paired_by_index);
  const RegularizationMetrics same = regularization_metrics(input, input);
  CHECK(same.delta_h_pct == 0.0);
  CHECK(same.delta_var_e_pct == 0.0);
  CHECK(same.delta_var_a_pct == 0.0);
  CHECK(same.mean_distance == 0.0);
}

TEST_CASE("bad options throw") {
  TriMesh mesh = make_icosphere(2);
  auto with = [](auto change) {
    RegularizationOptions o;
    change(o);
    return o;
  };
  CHECK_THROWS_AS(regularize(mesh, with([](auto& o) { o.iterations = 0; })), std::invalid_argument);
  CHECK_THROWS_AS(regularize(mesh, with([](auto& o) { o.steps = 0; })), std::invalid_argument);
  CHECK_THROWS_AS(regularize(mesh, with([](auto& o) { o.alpha = -1; })), std::invalid_argument);
  CHECK_THROWS_AS(regularize(mesh, with([](auto& o) { o.lambda1 = 1.5; })), std::invalid_argument);
  CHECK_THROWS_AS(regularize(mesh, with([](auto& o) { o.curvature_quantile = 0; })), std::invalid_argument);
  RegularizationConstraints c;
  c.role.assign(3, FeatureRole::Free);
  CHECK_THROWS_AS(regularize(mesh, {}, c), std::invalid_argument);
}
