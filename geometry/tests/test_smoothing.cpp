// Every smoothing flow of §2.1 on a noisy sphere: the face-normal error drops and the volume
// stays within the method's expected drift; SDF/NL-SDF keep the volume of closed meshes to
// ≤ 1e-3 %. Also: every Laplacian where the thesis allows it, fixed boundaries, bad parameters.
#include <doctest/doctest.h>

#include <cmath>

#include "fires/geometry/coordinates.hpp"
#include "fires/geometry/dirichlet.hpp"
#include "fires/geometry/mesh_measures.hpp"
#include "fires/geometry/mesh_validation.hpp"
#include "fires/geometry/metrics.hpp"
#include "fires/geometry/noise.hpp"
#include "fires/geometry/primitives.hpp"
#include "fires/geometry/smoothing/amcf.hpp"
#include "fires/geometry/smoothing/blf.hpp"
#include "fires/geometry/smoothing/mcf.hpp"
#include "fires/geometry/smoothing/nlsdf.hpp"
#include "fires/geometry/smoothing/tvf.hpp"
#include "fires/test/support.hpp"

using namespace fires::geometry;

namespace {

constexpr LaplacianWeights kAllWeights[] = {LaplacianWeights::Cotangent, LaplacianWeights::Uniform,
                                            LaplacianWeights::ScaledUmbrella, LaplacianWeights::MeanValue};

struct Noisy {
  TriMesh clean, noisy;
  double error0;  // normal error of the noisy mesh
};

Noisy noisy_sphere(double c = 0.4) {
  Noisy n;
  n.clean = make_icosphere(4, 1.0);  // 2562 vertices
  n.noisy = n.clean;
  add_noise(n.noisy, {c, c, 7});
  n.error0 = face_normal_error(n.clean, n.noisy).mean_deg;
  return n;
}

double error_of(const Noisy& n, const TriMesh& m) { return face_normal_error(n.clean, m).mean_deg; }

// Volume change relative to the (noisy) input, in percent.
double drift(const Noisy& n, const TriMesh& m) { return volume_change_percent(n.noisy, m); }

}  // namespace

TEST_CASE("each flow reduces the normal error of a noisy sphere, within its volume drift") {
  const Noisy n = noisy_sphere();
  REQUIRE(n.error0 > 10.0);
  MESSAGE("noisy sphere: mean face-normal error " << n.error0 << " deg");

  SUBCASE("MCF implicit (eq. 2.4): strong smoothing, shrinks") {
    TriMesh m = n.noisy;
    const SmoothingReport r = mean_curvature_flow(m);
    CHECK(r.tau_auto);
    CHECK(error_of(n, m) < 0.25 * n.error0);
    CHECK(drift(n, m) < 0);    // MCF shrinks ...
    CHECK(drift(n, m) > -30);  // ... by a bounded amount in 10 steps
  }
  SUBCASE("MCF explicit (eq. 2.3), tau by eq. 1.44 and the stability limit") {
    TriMesh m = n.noisy;
    McfOptions o;
    o.explicit_scheme = true;
    o.iterations = 30;
    const SmoothingReport r = mean_curvature_flow(m, o);
    CHECK(r.tau <= explicit_time_step_bound(n.noisy) * (1 + 1e-12));
    CHECK(error_of(n, m) < 0.5 * n.error0);
    CHECK(drift(n, m) < 0);
    CHECK(drift(n, m) > -10);
    CHECK(vertex_positions(m).allFinite());
  }
  SUBCASE("BLF (eq. 2.8)") {
    TriMesh m = n.noisy;
    bilaplacian_flow(m);
    CHECK(error_of(n, m) < 0.35 * n.error0);
    CHECK(std::abs(drift(n, m)) < 5);  // fourth order: far less shrinkage than MCF
  }
  SUBCASE("AMCF (eqs. 2.9–2.14) and its isotropic variant") {
    for (bool aniso : {true, false}) {
      CAPTURE(aniso);
      TriMesh m = n.noisy;
      AmcfOptions o;
      o.anisotropic = aniso;
      anisotropic_mean_curvature_flow(m, o);
      CHECK(error_of(n, m) < 0.35 * n.error0);
      CHECK(drift(n, m) < 0);
      CHECK(drift(n, m) > -30);
    }
  }
  SUBCASE("TVF by the projection iteration") {
    TriMesh m = n.noisy;
    total_variation_flow(m);
    CHECK(error_of(n, m) < 0.5 * n.error0);
    CHECK(drift(n, m) < 0);
    CHECK(drift(n, m) > -10);
  }
  SUBCASE("SDF and NL-SDF: volume kept to 1e-3 %") {
    for (bool nonlocal : {false, true}) {
      CAPTURE(nonlocal);
      TriMesh m = n.noisy;
      NlsdfOptions o;
      o.nonlocal = nonlocal;
      const SmoothingReport r = nonlocal_surface_diffusion_flow(m, o);
      CHECK(r.method == (nonlocal ? "nlsdf" : "sdf"));
      CHECK(error_of(n, m) < 0.35 * n.error0);
      CHECK(std::abs(drift(n, m)) <= 1e-3);
    }
  }
  SUBCASE("SDF without the volume constraint drifts, but only a little") {
    TriMesh m = n.noisy;
    NlsdfOptions o;
    o.nonlocal = false;
    o.preserve_volume = false;
    nonlocal_surface_diffusion_flow(m, o);
    MESSAGE("SDF without the constraint: volume drift " << drift(n, m) << " %");
    CHECK(std::abs(drift(n, m)) < 3);
    CHECK(error_of(n, m) < 0.35 * n.error0);
  }
}

TEST_CASE("NL-SDF/SDF keep the volume of a real closed mesh to 1e-3 %") {
  if (fires::test::shared_dir().empty()) {
    MESSAGE("skipped: ../shared/meshes not found");
    return;
  }
  const TriMesh clean = load_trimesh(fires::test::shared_dir() + "/meshes/fandisk.off").mesh;
  TriMesh noisy = clean;
  add_noise(noisy, {-0.6, -0.6, 1});
  for (bool nonlocal : {false, true}) {
    TriMesh m = noisy;
    NlsdfOptions o;
    o.nonlocal = nonlocal;
    o.tau = 0.139;  // Table 2.2
    nonlocal_surface_diffusion_flow(m, o);
    CHECK(std::abs(volume_change_percent(noisy, m)) <= 1e-3);
    CHECK(face_normal_error(clean, m).mean_deg < 0.5 * face_normal_error(clean, noisy).mean_deg);
  }
}

TEST_CASE("every Laplacian works in the flows that allow it") {
  const Noisy n = noisy_sphere();
  for (auto w : kAllWeights) {
    const std::string weight_name = to_string(w);
    CAPTURE(weight_name);
    {
      TriMesh m = n.noisy;
      McfOptions o;
      o.weights = w;
      const SmoothingReport r = mean_curvature_flow(m, o);
      CHECK(error_of(n, m) < 0.35 * n.error0);
      if (w == LaplacianWeights::MeanValue) CHECK(!r.notes.empty());  // solved as a nonsymmetric system
    }
    {
      TriMesh m = n.noisy;
      McfOptions o;
      o.weights = w;
      o.explicit_scheme = true;
      o.iterations = 30;
      mean_curvature_flow(m, o);
      CHECK(error_of(n, m) < 0.7 * n.error0);
    }
    {
      TriMesh m = n.noisy;
      BlfOptions o;
      o.weights = w;
      bilaplacian_flow(m, o);
      CHECK(error_of(n, m) < 0.4 * n.error0);
    }
    {
      TriMesh m = n.noisy;
      NlsdfOptions o;
      o.weights = w;
      nonlocal_surface_diffusion_flow(m, o);
      CHECK(error_of(n, m) < 0.4 * n.error0);
      CHECK(std::abs(drift(n, m)) <= 1e-3);
    }
  }
  for (auto norm : {LaplacianNormalization::Unit, LaplacianNormalization::Identity}) {
    TriMesh m = n.noisy;
    McfOptions o;
    o.normalization = norm;
    o.update_laplacian = true;
    mean_curvature_flow(m, o);
    CHECK(error_of(n, m) < 0.35 * n.error0);
  }
}

TEST_CASE("scalar NL-SDF removes normal-only noise") {
  Noisy n;
  n.clean = make_icosphere(4, 1.0);
  n.noisy = n.clean;
  add_noise(n.noisy, {0.5, 0.0, 3});  // along the normals only: the case the scalar variant is for
  n.error0 = face_normal_error(n.clean, n.noisy).mean_deg;
  TriMesh m = n.noisy;
  NlsdfOptions o;
  o.scalar = true;
  nonlocal_surface_diffusion_flow(m, o);
  CHECK(error_of(n, m) < 0.35 * n.error0);
  CHECK(std::abs(drift(n, m)) <= 1e-3);
}

TEST_CASE("boundary vertices are fixed on an open mesh") {
  TriMesh grid = make_grid(20, 20, 1.0, 1.0, 0.2);
  for (const auto vh : grid.vertices()) {  // a bump
    Vec3 p = grid.point(vh);
    p[2] = 0.2 * std::exp(-10 * ((p[0] - 0.5) * (p[0] - 0.5) + (p[1] - 0.5) * (p[1] - 0.5)));
    grid.set_point(vh, p);
  }
  TriMesh noisy = grid;
  add_noise(noisy, {0.3, 0.3, 5});
  const Coordinates before = vertex_positions(noisy);
  const auto boundary = fires::geometry::boundary_vertices(noisy);
  REQUIRE(boundary.size() == 76);
  auto check_fixed = [&](const TriMesh& m) {
    const Coordinates after = vertex_positions(m);
    double moved = 0, interior = 0;
    for (int i : boundary) moved = std::max(moved, (after.row(i) - before.row(i)).norm());
    for (Eigen::Index i = 0; i < after.rows(); ++i)
      interior = std::max(interior, (after.row(i) - before.row(i)).norm());
    CHECK(moved == 0.0);
    CHECK(interior > 0);
  };
  {
    TriMesh m = noisy;
    mean_curvature_flow(m);
    check_fixed(m);
  }
  {
    TriMesh m = noisy;
    bilaplacian_flow(m);
    check_fixed(m);
  }
  {
    TriMesh m = noisy;
    nonlocal_surface_diffusion_flow(m);
    check_fixed(m);
  }
  {
    TriMesh m = noisy;
    NlsdfOptions o;
    o.lambda = 0;  // the boundary alone makes step 2 solvable
    nonlocal_surface_diffusion_flow(m, o);
    check_fixed(m);
  }
  {
    TriMesh m = noisy;
    anisotropic_mean_curvature_flow(m);
    check_fixed(m);
  }
  {
    TriMesh m = noisy;
    TvfOptions o;
    o.iterations = 50;
    total_variation_flow(m, o);
    check_fixed(m);
  }
  {
    TriMesh m = noisy;
    McfOptions o;
    o.fix_boundary = false;
    mean_curvature_flow(m, o);
    const Coordinates after = vertex_positions(m);
    double moved = 0;
    for (int i : boundary) moved = std::max(moved, (after.row(i) - before.row(i)).norm());
    CHECK(moved > 0);
  }
}

TEST_CASE("lambda = 0 on a closed mesh fixes one vertex (§2.1.5)") {
  const Noisy n = noisy_sphere();
  TriMesh m = n.noisy;
  NlsdfOptions o;
  o.lambda = 0;
  const SmoothingReport r = nonlocal_surface_diffusion_flow(m, o);
  CHECK(r.notes.size() >= 1);
  CHECK(vertex_positions(m).allFinite());
  CHECK((vertex_positions(m).row(0) - vertex_positions(n.noisy).row(0)).norm() == 0.0);
}

TEST_CASE("bad parameters are refused and leave the mesh untouched") {
  const Noisy n = noisy_sphere();
  TriMesh m = n.noisy;
  McfOptions bad_iterations;
  bad_iterations.iterations = 0;
  CHECK_THROWS_AS(mean_curvature_flow(m, bad_iterations), std::invalid_argument);
  McfOptions unstable;
  unstable.explicit_scheme = true;
  unstable.tau = 1.0;  // far above 2/ρ(L)
  CHECK_THROWS_WITH_AS(mean_curvature_flow(m, unstable), doctest::Contains("stability"), std::invalid_argument);
  NlsdfOptions bad_sigma;
  bad_sigma.sigma = 0;
  CHECK_THROWS_AS(nonlocal_surface_diffusion_flow(m, bad_sigma), std::invalid_argument);
  NlsdfOptions bad_lambda;
  bad_lambda.lambda = -1;
  CHECK_THROWS_AS(nonlocal_surface_diffusion_flow(m, bad_lambda), std::invalid_argument);
  BlfOptions bad_tau;
  bad_tau.tau = -0.1;
  CHECK_THROWS_AS(bilaplacian_flow(m, bad_tau), std::invalid_argument);
  TvfOptions bad_outer;
  bad_outer.outer_iterations = 0;
  CHECK_THROWS_AS(total_variation_flow(m, bad_outer), std::invalid_argument);
  AmcfOptions bad_threshold;
  bad_threshold.threshold = -1;
  CHECK_THROWS_AS(anisotropic_mean_curvature_flow(m, bad_threshold), std::invalid_argument);
  CHECK((vertex_positions(m) - vertex_positions(n.noisy)).cwiseAbs().maxCoeff() == 0.0);
  // A solver that cannot converge: the flow throws SolverError and restores the mesh.
  McfOptions starved;
  starved.solver = {SolverKind::JacobiCG, 1e-12, 1};
  CHECK_THROWS_AS(mean_curvature_flow(m, starved), SolverError);
  CHECK((vertex_positions(m) - vertex_positions(n.noisy)).cwiseAbs().maxCoeff() == 0.0);
}

TEST_CASE("time-step rules (eqs. 1.44, 1.45)") {
  const Noisy n = noisy_sphere();
  const double e_min = edge_lengths(n.noisy).min;
  CHECK(explicit_time_step_bound(n.noisy) == doctest::Approx(0.5 * e_min * e_min));
  const Laplacian L = laplacian(n.noisy, {LaplacianWeights::Cotangent, LaplacianNormalization::Identity});
  const Eigen::MatrixXd delta = L.apply(vertex_positions(n.noisy));
  const double tau = geometric_time_step(n.noisy, L);
  CHECK(tau == doctest::Approx(edge_lengths(n.noisy).mean / delta.rowwise().norm().maxCoeff()));
  CHECK_THROWS_AS(geometric_time_step(make_grid(4, 4), laplacian(make_grid(4, 4)), boundary_vertices(make_grid(4, 4))),
                  std::invalid_argument);  // flat: no time scale
}
