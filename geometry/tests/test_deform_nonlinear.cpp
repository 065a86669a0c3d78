// The nonlinear deformations (§2.3.2–2.3.5): a cylinder bent 90° by rotating its end handle keeps
// its cross-section radius within 2 % and its edge-length change RMS within 3 % under
// total-curvature Gauss–Newton and Laplacian editing with rotated Laplacian coordinates, while the
// linear methods shear it; Gauss–Newton's residual decreases monotonically on the three figure
// cases, where the thesis's J = 0 fixed-point step does not on a harder twist; the drag API
// converges from frame to frame, warm-started, within its iteration budget.
#include <doctest/doctest.h>

#include <cmath>

#include "deform_test_support.hpp"
#include "fires/geometry/deformation/deformation_measures.hpp"
#include "fires/geometry/deformation/deformer.hpp"
#include "fires/geometry/deformation/figure_cases.hpp"
#include "fires/geometry/mesh_measures.hpp"

using namespace fires::geometry;
using fires::geometry::test::worst_ring_radius_error;
using fires::geometry::test::worst_ring_shear_deg;

namespace {

bool non_increasing(const std::vector<double>& h) {
  for (std::size_t k = 1; k < h.size(); ++k)
    if (h[k] > h[k - 1]) return false;
  return true;
}

std::string name(DeformMethod m) { return to_string(m); }

}  // namespace

TEST_CASE("cylinder bent 90 degrees: rotation-aware methods keep the cross-sections, linear ones shear") {
  const DeformationCase c = cylinder_case();
  const double radius = 0.05;
  for (const DeformMethod m :
       {DeformMethod::Stretch, DeformMethod::Bend, DeformMethod::Combined, DeformMethod::Laplacian,
        DeformMethod::TotalGaussNewton, DeformMethod::TotalAlternating}) {
    CAPTURE(name(m));
    Deformer d(c.mesh, c.fixed, c.handle, {.method = m});
    const Coordinates& Y = d.solve(c.transform, 100);
    const DeformationDistortion dist = deformation_distortion(c.mesh, d.rest_positions(), Y);
    const double radius_error = worst_ring_radius_error(d.rest_positions(), Y, radius);
    const double shear = worst_ring_shear_deg(d.rest_positions(), Y, radius);
    MESSAGE(name(m) << ": worst cross-section radius change " << 100 * radius_error << " %, shear " << shear
                    << " deg, edge-length change RMS " << dist.edge_length_change_rms_pct << " %, dihedral change "
                    << dist.dihedral_change_deg_mean << " deg, iterations " << d.last_frame().iterations);
    CHECK(max_handle_error(d.rest_positions(), Y, c.handle, c.transform) < 1e-12);
    if (is_linear(m)) {
      // the rotated handle shears the tube: its cross-sections collapse near the handle
      CHECK(radius_error > 0.10);
      CHECK(shear > 20);
      CHECK(dist.edge_length_change_rms_pct > 10);
    } else {
      CHECK(d.last_frame().converged);
      CHECK(radius_error < 0.02);
      CHECK(shear < 5);
      CHECK(dist.edge_length_change_rms_pct < 3.0);
    }
  }
}

TEST_CASE("Gauss-Newton decreases its residual monotonically on the figure cases") {
  for (const DeformationCase& c : {bumpy_plane_case(0.5), cylinder_case(0.5), cube_case(0.5)}) {
    for (const DeformMethod m : {DeformMethod::TotalGaussNewton, DeformMethod::Laplacian}) {
      CAPTURE(c.name);
      CAPTURE(name(m));
      Deformer d(c.mesh, c.fixed, c.handle, {.method = m, .step = NonlinearStep::GaussNewton});
      d.solve(c.transform, 60);
      const DeformFrame& f = d.last_frame();
      MESSAGE(c.name << " " << name(m) << ": residual " << f.residual_history.front() << " -> " << f.residual << " in "
                     << f.iterations << " iterations (" << f.inner_iterations << " GMRES, " << f.line_search_halvings
                     << " halvings)");
      CHECK(f.converged);
      CHECK(non_increasing(f.residual_history));
      CHECK(f.residual < 1e-6 * f.residual_history.front());
      CHECK(d.residual_norm(d.positions()) == doctest::Approx(f.residual).epsilon(1e-9));
    }
  }
}

TEST_CASE("a 135-degree twist: the thesis's J = 0 step is not a descent, the line-searched Gauss-Newton is") {
  DeformationCase c = cube_case(0.5);
  c.transform = Eigen::Translation3d(0, 0, 0.3) * Eigen::AngleAxisd(0.75 * M_PI, Eigen::Vector3d::UnitZ());
  Deformer fp(c.mesh, c.fixed, c.handle, {.method = DeformMethod::TotalGaussNewton, .step = NonlinearStep::FixedPoint});
  Deformer gn(c.mesh, c.fixed, c.handle, {.method = DeformMethod::TotalGaussNewton});
  fp.solve(c.transform, 40);
  gn.solve(c.transform, 40);
  const auto& hf = fp.last_frame().residual_history;
  int increases = 0;
  for (std::size_t k = 1; k < hf.size(); ++k) increases += hf[k] > hf[k - 1];
  MESSAGE("fixed point: " << increases << " of " << fp.last_frame().iterations << " iterations raised the residual, "
                          << hf.front() << " -> " << fp.last_frame().residual << "; Gauss-Newton: "
                          << gn.last_frame().residual << " in " << gn.last_frame().iterations << " iterations");
  CHECK(increases > 0);
  CHECK_FALSE(fp.last_frame().converged);
  CHECK(gn.last_frame().converged);
  CHECK(non_increasing(gn.last_frame().residual_history));
}

TEST_CASE("the alternating method (local shape matching, then the linear solve) converges on the cylinder") {
  const DeformationCase c = cylinder_case(0.5);
  Deformer alt(c.mesh, c.fixed, c.handle, {.method = DeformMethod::TotalAlternating});
  Deformer gn(c.mesh, c.fixed, c.handle, {.method = DeformMethod::TotalGaussNewton});
  const Coordinates Ya = alt.solve(c.transform, 100);
  const Coordinates Yg = gn.solve(c.transform, 100);
  CHECK(alt.last_frame().converged);
  // the two readings of the local transformation land close to each other
  const double gap = (Ya - Yg).rowwise().norm().maxCoeff();
  MESSAGE("alternating: " << alt.last_frame().iterations << " iterations; largest distance to Gauss-Newton " << gap
                          << " m (tube radius 0.05 m)");
  CHECK(gap < 0.01);
}

TEST_CASE("Anderson acceleration: the alternating method reaches the same fixed point in fewer iterations") {
  int plain_total = 0, accelerated_total = 0;
  for (const DeformationCase& c : {bumpy_plane_case(0.5), cylinder_case(0.5), cube_case(0.5)}) {
    Deformer plain(c.mesh, c.fixed, c.handle, {.method = DeformMethod::TotalAlternating, .anderson_depth = 0});
    Deformer accelerated(c.mesh, c.fixed, c.handle, {.method = DeformMethod::TotalAlternating, .anderson_depth = 5});
    const Coordinates Yp = plain.solve(c.transform, 400);
    const Coordinates Ya = accelerated.solve(c.transform, 400);
    REQUIRE(plain.last_frame().converged);
    REQUIRE(accelerated.last_frame().converged);
    const double gap = (Yp - Ya).rowwise().norm().maxCoeff() / bounding_box_diagonal(c.mesh);
    MESSAGE(c.name << ": " << plain.last_frame().iterations << " plain iterations, "
                   << accelerated.last_frame().iterations << " Anderson-accelerated; largest distance " << gap
                   << " x diagonal");
    plain_total += plain.last_frame().iterations;
    accelerated_total += accelerated.last_frame().iterations;
    CHECK(gap < 1e-4);
  }
  CHECK(accelerated_total < plain_total);
  const DeformationCase c = cylinder_case(0.5);
  CHECK_THROWS_AS(Deformer(c.mesh, c.fixed, c.handle, {.method = DeformMethod::TotalAlternating, .anderson_depth = -1}),
                  std::invalid_argument);
}

TEST_CASE("drag: warm-started frames with a fixed budget converge after the handle stops") {
  const DeformationCase c = cylinder_case(0.5);
  for (const DeformMethod m : {DeformMethod::Laplacian, DeformMethod::TotalGaussNewton}) {
    CAPTURE(name(m));
    Deformer d(c.mesh, c.fixed, c.handle, {.method = m, .iterations_per_frame = 2});
    // the handle's motion split into 10 frames (interpolated rotation about the same pivot)
    const Eigen::AngleAxisd full(c.transform.rotation());
    const Eigen::Vector3d fixed_point =
        (Eigen::Matrix3d::Identity() - c.transform.rotation()).fullPivLu().solve(c.transform.translation());
    for (int f = 1; f <= 10; ++f) {
      const Eigen::Affine3d T = Eigen::Translation3d(fixed_point) *
                                Eigen::AngleAxisd(full.angle() * f / 10, full.axis()) *
                                Eigen::Translation3d(-fixed_point);
      d.drag(T);
      CHECK(d.last_frame().iterations <= 2);
      CHECK(max_handle_error(d.rest_positions(), d.positions(), c.handle, T) < 1e-9);
    }
    int settle = 0;
    while (!d.last_frame().converged && settle < 30) {
      d.drag(c.transform);
      ++settle;
    }
    MESSAGE(name(m) << ": converged " << settle << " frames after the handle stopped");
    CHECK(d.last_frame().converged);
    CHECK(settle <= 10);
    Deformer once(c.mesh, c.fixed, c.handle, {.method = m});
    const Coordinates& Y1 = once.solve(c.transform, 100);
    CHECK((d.positions() - Y1).rowwise().norm().maxCoeff() < 1e-4);
  }
}
