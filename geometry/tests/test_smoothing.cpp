// Every smoothing flow of §2.1 on a noisy sphere: the face-normal error drops and the volume
// stays within the method's expected drift; SDF/NL-SDF keep the volume of closed meshes to
// ≤ 1e-3 %. Also: every Laplacian where the thesis allows it, fixed boundaries, bad parameters,
// and NL-SDF's two similarity rules (guided, the default, and the thesis's eq. 2.30).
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
  bad_sigma.sigma = -1;  // 0 means the rule's default
  CHECK_THROWS_AS(nonlocal_surface_diffusion_flow(m, bad_sigma), std::invalid_argument);
  NlsdfOptions guided_update;  // update_weights re-computes the thesis's weights only
  guided_update.update_weights = true;
  CHECK_THROWS_AS(nonlocal_surface_diffusion_flow(m, guided_update), std::invalid_argument);
  NlsdfOptions bad_nlsdf_tau;
  bad_nlsdf_tau.tau = -0.1;
  CHECK_THROWS_AS(nonlocal_surface_diffusion_flow(m, bad_nlsdf_tau), std::invalid_argument);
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

TEST_CASE("NL-SDF's guided and thesis rules: both reachable, with the parameters nlsdf.hpp documents") {
  CHECK(to_string(parse_nlsdf_similarity("guided")) == std::string("guided"));
  CHECK(to_string(parse_nlsdf_similarity("thesis")) == std::string("thesis"));
  CHECK_THROWS_AS(parse_nlsdf_similarity("curvature"), std::invalid_argument);
  CHECK(default_sigma(NlsdfSimilarity::Guided) == doctest::Approx(2 * (1 - std::cos(12 * M_PI / 180))));
  CHECK(default_sigma(NlsdfSimilarity::Thesis) == 0.6);
  NlsdfOptions guided, thesis, sdf;
  thesis.similarity = NlsdfSimilarity::Thesis;
  sdf.nonlocal = false;
  CHECK(guided.similarity == NlsdfSimilarity::Guided);  // the default
  CHECK(default_laplacian(guided) == LaplacianWeights::Uniform);
  CHECK(default_laplacian(thesis) == LaplacianWeights::Cotangent);
  CHECK(default_laplacian(sdf) == LaplacianWeights::Cotangent);

  const Noisy n = noisy_sphere();
  TriMesh a = n.noisy, b = n.noisy;
  const SmoothingReport ra = nonlocal_surface_diffusion_flow(a, guided);
  const SmoothingReport rb = nonlocal_surface_diffusion_flow(b, thesis);
  // Guided: τ = 0.15, conjugate gradients in both steps (no factorisation).
  CHECK(ra.tau == 0.15);
  CHECK(ra.tau_auto);
  CHECK(ra.solver == SolverKind::JacobiCG);
  bool step2_cg = false;
  for (const auto& note : ra.notes) step2_cg |= note.find("step 2: Jacobi-preconditioned CG") != std::string::npos;
  CHECK(step2_cg);
  // Thesis: τ by eq. 1.45 on the cotangent Laplacian, sparse Cholesky.
  const Laplacian cot = laplacian(n.noisy, {LaplacianWeights::Cotangent, LaplacianNormalization::Identity});
  CHECK(rb.tau == doctest::Approx(geometric_time_step(n.noisy, cot)));
  CHECK(rb.solver == (cholmod_available() ? SolverKind::Cholmod : SolverKind::SimplicialLDLT));
  CHECK((vertex_positions(a) - vertex_positions(b)).cwiseAbs().maxCoeff() > 1e-4);  // two different rules
  for (const TriMesh* m : {&a, &b}) {
    CHECK(error_of(n, *m) < 0.35 * n.error0);
    CHECK(std::abs(drift(n, *m)) <= 1e-3);
  }
}

TEST_CASE("NL-SDF known answers on flat grids: guided = SDF on the uniform Laplacian, thesis = SDF") {
  // A planar grid with in-plane jitter stays planar: every vertex normal is (0, 0, 1), the
  // guide's included, and every normal component of H⃗ is 0, so both rules' W_ij ≡ 1: NL-SDF must
  // be SDF with the rule's Laplacian and τ. The boundary is free here (a fixed rim is treated
  // differently by the two rules, below); the guided rule's CG is checked against the Cholesky
  // solves of the SDF path.
  const TriMesh jittered = make_grid(24, 24, 1.0, 1.0, 0.2);
  const Coordinates x0 = vertex_positions(jittered);
  auto run = [](const TriMesh& mesh, NlsdfOptions o) {
    TriMesh m = mesh;
    o.step1_solver.tolerance = o.step2_solver.tolerance = 1e-10;
    nonlocal_surface_diffusion_flow(m, o);
    return vertex_positions(m);
  };
  NlsdfOptions guided, sdf_uniform, thesis, sdf;
  guided.fix_boundary = sdf_uniform.fix_boundary = thesis.fix_boundary = sdf.fix_boundary = false;
  sdf_uniform.nonlocal = sdf.nonlocal = false;
  sdf_uniform.weights = LaplacianWeights::Uniform;
  sdf_uniform.tau = thesis.tau = sdf.tau = 0.15;  // eq. 1.45 has no time scale on a flat cotangent mesh
  thesis.similarity = NlsdfSimilarity::Thesis;
  const Coordinates g = run(jittered, guided), su = run(jittered, sdf_uniform);
  CHECK(g.col(2).cwiseAbs().maxCoeff() < 1e-12);  // still planar
  CHECK((g - x0).cwiseAbs().maxCoeff() > 1e-3);   // the jitter and the free rim were smoothed
  CHECK((g - su).cwiseAbs().maxCoeff() < 1e-7);
  // The thesis's rule drops negative cotangent weights inside L_w (SDF keeps them): compared on a
  // regular grid, whose right triangles have none.
  TriMesh regular = make_grid(16, 16);
  const Coordinates r0 = vertex_positions(regular);
  const Coordinates t = run(regular, thesis), s = run(regular, sdf);
  CHECK(t.col(2).cwiseAbs().maxCoeff() < 1e-12);
  CHECK((t - r0).cwiseAbs().maxCoeff() > 1e-3);  // the free rim's one-sided δ moves it
  CHECK((t - s).cwiseAbs().maxCoeff() < 1e-9);
  // Fixed rim, regular grid: the uniform δ vanishes inside, and the guided rule lets no rim δ
  // diffuse inwards (nlsdf_guided.hpp), so nothing moves at all.
  nonlocal_surface_diffusion_flow(regular);
  CHECK((vertex_positions(regular) - r0).cwiseAbs().maxCoeff() < 1e-12);
}

TEST_CASE("NL-SDF guided weights keep a cube's edges sharper than the thesis's weights") {
  // What the rule is for (nlsdf.hpp): eq. 2.30's curvature weights cannot stop the diffusion at
  // sharp edges under noise, the guide's normals can.
  const TriMesh clean = make_cube_grid(12);
  TriMesh noisy = clean;
  add_noise(noisy, {0.4, 0.4, 11});
  const double e0 = face_normal_error(clean, noisy).mean_deg;
  TriMesh g = noisy, t = noisy;
  nonlocal_surface_diffusion_flow(g);
  NlsdfOptions thesis;
  thesis.similarity = NlsdfSimilarity::Thesis;
  nonlocal_surface_diffusion_flow(t, thesis);
  const double eg = face_normal_error(clean, g).mean_deg, et = face_normal_error(clean, t).mean_deg;
  MESSAGE("noisy cube " << e0 << " deg; guided " << eg << " deg, thesis " << et << " deg");
  CHECK(eg < 0.7 * et);
  CHECK(std::abs(volume_change_percent(noisy, g)) <= 1e-3);
  // The step-2 CG agrees with a factorised solve of the same normal equations.
  TriMesh direct = noisy;
  NlsdfOptions o;
  o.step2_solver.kind = cholmod_available() ? SolverKind::Cholmod : SolverKind::SimplicialLDLT;
  nonlocal_surface_diffusion_flow(direct, o);
  CHECK((vertex_positions(direct) - vertex_positions(g)).cwiseAbs().maxCoeff() < 1e-5);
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
