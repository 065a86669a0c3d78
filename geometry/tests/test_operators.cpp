// Discrete operators on analytic cases (§1.2–1.3): curvature of a sphere, Gauss–Bonnet, linear
// precision of the cotangent Laplacian, ranks (eq. 1.24), gradient/divergence, volume (eq. 1.30),
// Dirichlet constraints, and no NaN on degenerate triangles.
#include <doctest/doctest.h>

#include <Eigen/Dense>
#include <Eigen/SparseLU>
#include <cmath>

#include "fires/geometry/coordinates.hpp"
#include "fires/geometry/curvature.hpp"
#include "fires/geometry/differential_operators.hpp"
#include "fires/geometry/dirichlet.hpp"
#include "fires/geometry/laplacian.hpp"
#include "fires/geometry/mesh_measures.hpp"
#include "fires/geometry/mesh_validation.hpp"
#include "fires/geometry/primitives.hpp"
#include "fires/geometry/vertex_area.hpp"
#include "fires/test/support.hpp"

using namespace fires::geometry;

namespace {

constexpr LaplacianWeights kAllWeights[] = {LaplacianWeights::Cotangent, LaplacianWeights::Uniform,
                                            LaplacianWeights::ScaledUmbrella, LaplacianWeights::MeanValue};

// Appends a copy of `part` (shifted) to `mesh`: builds multi-component meshes.
void append(TriMesh& mesh, const TriMesh& part, const Vec3& shift) {
  const int base = static_cast<int>(mesh.n_vertices());
  for (const auto vh : part.vertices()) mesh.add_vertex(part.point(vh) + shift);
  for (const auto fh : part.faces()) {
    std::vector<TriMesh::VertexHandle> v;
    for (const auto vh : part.fv_range(fh)) v.push_back(TriMesh::VertexHandle(base + vh.idx()));
    mesh.add_face(v);
  }
}

// A planar grid with a collapsed (zero-area) triangle, a sliver, and a vertex moved onto its
// neighbour (zero-length edge): the operators must stay finite.
TriMesh degenerate_patch() {
  TriMesh m = make_grid(7, 7, 1.0, 1.0, 0.2);
  auto v = [&](int i, int j) { return TriMesh::VertexHandle(j * 7 + i); };
  // Zero-area: vertex (2,2) onto the midpoint of (1,2)-(3,2).
  m.set_point(v(2, 2), 0.5 * (m.point(v(1, 2)) + m.point(v(3, 2))));
  // Sliver: vertex (4,4) almost onto the segment (3,4)-(5,4).
  m.set_point(v(4, 4), 0.5 * (m.point(v(3, 4)) + m.point(v(5, 4))) + Vec3(0, 1e-9, 0));
  // Zero-length edge: vertex (1,5) onto its neighbour (2,5).
  m.set_point(v(1, 5), m.point(v(2, 5)));
  // Bend it out of plane a little so curvature is not identically zero.
  for (const auto vh : m.vertices()) {
    Vec3 p = m.point(vh);
    p[2] = 0.1 * p[0] * p[0];
    m.set_point(vh, p);
  }
  m.update_normals();
  return m;
}

}  // namespace

TEST_CASE("sphere: mean curvature 2/R within 1 % by eq. 1.28, Gaussian curvature 1/R²") {
  const double R = 2.0;
  const TriMesh sphere = make_icosphere(5, R);  // 10242 vertices
  const Eigen::VectorXd H = mean_curvature(sphere);
  const Eigen::VectorXd rel = (H.array() - 2.0 / R).abs() / (2.0 / R);
  MESSAGE("eq. 1.28 on icosphere-5: max rel. error " << rel.maxCoeff() << ", mean " << rel.mean());
  CHECK(rel.maxCoeff() < 0.01);
  CHECK(H.minCoeff() > 0);  // H⃗ points along the outward normal

  const Eigen::VectorXd H29 = mean_curvature(sphere, MeanCurvatureMethod::DivGrad);
  const Eigen::VectorXd rel29 = (H29.array() - 2.0 / R).abs() / (2.0 / R);
  MESSAGE("eq. 1.29 (div grad) on icosphere-5: max rel. error " << rel29.maxCoeff() << ", mean " << rel29.mean());
  CHECK(rel29.mean() < 0.01);
  CHECK(rel29.maxCoeff() < 0.08);  // the 2-ring stencil is least accurate at the 12 valence-5 vertices

  const Eigen::VectorXd K = gaussian_curvature(sphere);
  const Eigen::VectorXd relK = (K.array() - 1.0 / (R * R)).abs() * R * R;
  MESSAGE("Gaussian curvature: max rel. error " << relK.maxCoeff());
  CHECK(relK.maxCoeff() < 0.02);

  const PrincipalCurvatures pc = principal_curvatures(sphere);
  CHECK((pc.k1.array() - 1.0 / R).abs().maxCoeff() < 0.02 / R);
  CHECK((pc.k2.array() - 1.0 / R).abs().maxCoeff() < 0.02 / R);
  const FaceCurvature fc = face_curvatures(sphere);
  CHECK((fc.k1.array() - 1.0 / R).abs().maxCoeff() < 0.02 / R);
  CHECK((fc.k2.array() - 1.0 / R).abs().maxCoeff() < 0.02 / R);
}

TEST_CASE("Gauss–Bonnet: Σ K_i A_i = 2πχ on the sphere, the torus and the genus meshes") {
  auto integral = [](const TriMesh& m) { return gaussian_curvature(m).dot(vertex_areas(m)); };
  CHECK(integral(make_icosphere(3)) == doctest::Approx(4 * M_PI).epsilon(1e-9));
  CHECK(std::abs(integral(make_torus(3, 1, 40, 20))) < 1e-9);
  CHECK(integral(make_grid(6, 6, 1, 1, 0.3)) == doctest::Approx(2 * M_PI).epsilon(1e-9));  // disk: χ = 1
  if (fires::test::shared_dir().empty()) {
    MESSAGE("skipped the genus meshes: ../shared/meshes not found");
    return;
  }
  for (auto [name, chi] :
       {std::pair{"rocker-arm.obj", 0}, std::pair{"3holes.off", -4}, std::pair{"fertility.off", -6}}) {
    CAPTURE(name);
    const TriMesh m = load_trimesh(fires::test::shared_dir() + "/meshes/" + name).mesh;
    CHECK(integral(m) == doctest::Approx(2 * M_PI * chi).epsilon(1e-9));
  }
}

TEST_CASE("cotangent Laplacian of a linear function on an irregular planar patch is zero") {
  const TriMesh grid = make_grid(12, 10, 2.0, 1.5, 0.35);
  const Coordinates x = vertex_positions(grid);
  const Eigen::VectorXd f = (3.0 * x.col(0) - 2.0 * x.col(1)).array() + 0.5;
  for (auto norm : {LaplacianNormalization::Geometric, LaplacianNormalization::Unit}) {
    const Laplacian L = laplacian(grid, {LaplacianWeights::Cotangent, norm});
    const Eigen::VectorXd lf = L.apply(f);
    double worst = 0;
    for (const auto vh : grid.vertices())
      if (!grid.is_boundary(vh)) worst = std::max(worst, std::abs(lf[vh.idx()]));
    CHECK(worst < 1e-9);
  }
  // The uniform umbrella has tangential components on irregular planar rings (Fig. 1.2).
  const Laplacian U = laplacian(grid, {LaplacianWeights::Uniform});
  CHECK(U.apply(f).cwiseAbs().maxCoeff() > 1e-3);
}

TEST_CASE("rank of L̄ is N_v − k and its kernel is the constants per component (eq. 1.24)") {
  TriMesh m = make_icosphere(1);
  append(m, make_torus(2, 0.7, 9, 6), Vec3(5, 0, 0));
  append(m, make_grid(5, 4, 1, 1, 0.2), Vec3(0, 5, 0));
  const int n = static_cast<int>(m.n_vertices());
  const int sizes[3] = {42, 54, 20};
  REQUIRE(n == sizes[0] + sizes[1] + sizes[2]);
  for (auto w : kAllWeights) {
    const std::string weight_name = to_string(w);
    CAPTURE(weight_name);
    const Laplacian L = laplacian(m, {w});
    const Eigen::MatrixXd dense = Eigen::MatrixXd(L.Lbar);
    Eigen::FullPivLU<Eigen::MatrixXd> lu(dense);
    lu.setThreshold(1e-10);
    CHECK(lu.rank() == n - 3);
    int start = 0;
    for (int s : sizes) {  // the indicator of each component is in the kernel
      Eigen::VectorXd ind = Eigen::VectorXd::Zero(n);
      ind.segment(start, s).setOnes();
      CHECK((dense * ind).cwiseAbs().maxCoeff() < 1e-9);
      start += s;
    }
    const double asym = (Eigen::MatrixXd(L.Lbar) - Eigen::MatrixXd(L.Lbar.transpose())).cwiseAbs().maxCoeff();
    if (L.symmetric) CHECK(asym < 1e-12);
    const SparseMatrix S = L.symmetric_part();
    CHECK((Eigen::MatrixXd(S) - Eigen::MatrixXd(S.transpose())).cwiseAbs().maxCoeff() < 1e-12);
    CHECK((Eigen::MatrixXd(S) * Eigen::VectorXd::Ones(n)).cwiseAbs().maxCoeff() < 1e-9);
  }
  CHECK_FALSE(laplacian(m, {LaplacianWeights::MeanValue}).symmetric);
}

TEST_CASE("normalisations: unit rows sum to one, geometric D as in eqs. 1.18–1.22") {
  const TriMesh s = make_icosphere(2);
  for (auto w : kAllWeights) {
    const std::string weight_name = to_string(w);
    CAPTURE(weight_name);
    const Laplacian L = laplacian(s, {w, LaplacianNormalization::Unit});
    const SparseMatrix M = L.matrix();
    Eigen::VectorXd offsum = Eigen::VectorXd::Zero(M.rows());
    for (int k = 0; k < M.outerSize(); ++k)
      for (SparseMatrix::InnerIterator it(M, k); it; ++it)
        if (it.row() != it.col()) offsum[it.row()] += it.value();
    CHECK((offsum.array() - 1.0).abs().maxCoeff() < 1e-12);
  }
  const Laplacian U = laplacian(s, {LaplacianWeights::Uniform});
  for (const auto vh : s.vertices()) CHECK(U.D[vh.idx()] == doctest::Approx(1.0 / s.valence(vh)));
  const Laplacian C = laplacian(s, {LaplacianWeights::Cotangent});
  CHECK((C.D.cwiseInverse() / 2).sum() == doctest::Approx(surface_area(s)).epsilon(1e-12));  // D = 1/(2A_i)
  CHECK(laplacian(s, {LaplacianWeights::MeanValue}).D.isOnes());
}

TEST_CASE("k-th order Laplacian (eq. 1.23) is the k-th power") {
  const TriMesh s = make_icosphere(2);
  const Laplacian L = laplacian(s);
  const Coordinates x = vertex_positions(s);
  const Eigen::MatrixXd twice = apply_power(L, x, 2);
  const Eigen::MatrixXd by_matrix = laplacian_power(L, 2) * x;
  CHECK((twice - by_matrix).cwiseAbs().maxCoeff() < 1e-9 * twice.cwiseAbs().maxCoeff());
  CHECK((apply_power(L, x, 3) - laplacian_power(L, 3) * x).cwiseAbs().maxCoeff() <
        1e-8 * apply_power(L, x, 3).cwiseAbs().maxCoeff());
  CHECK_THROWS_AS(laplacian_power(L, 0), std::invalid_argument);
}

TEST_CASE("gradient and divergence (eqs. 1.5–1.12) are exact on linear data") {
  const TriMesh grid = make_grid(9, 8, 1.0, 1.0, 0.3);
  const Coordinates x = vertex_positions(grid);
  const Eigen::VectorXd f = 2.0 * x.col(0) + 5.0 * x.col(1);
  const SparseMatrix G = face_gradient_matrix(grid);
  const Eigen::VectorXd gf = G * f;
  for (Eigen::Index t = 0; t < gf.size() / 3; ++t) {
    CHECK(gf[3 * t] == doctest::Approx(2.0));
    CHECK(gf[3 * t + 1] == doctest::Approx(5.0));
    CHECK(std::abs(gf[3 * t + 2]) < 1e-12);
  }
  const VertexGradient W = vertex_gradient(grid);
  const Eigen::MatrixX3d g = gradient(W, f);
  CHECK((g.col(0).array() - 2.0).abs().maxCoeff() < 1e-12);
  CHECK((g.col(1).array() - 5.0).abs().maxCoeff() < 1e-12);
  // The divergence of a constant field is zero; div of (x, y, 0) is 2.
  CHECK(divergence(W, g).cwiseAbs().maxCoeff() < 1e-9);
  Eigen::MatrixX3d radial(x.rows(), 3);
  radial.col(0) = x.col(0);
  radial.col(1) = x.col(1);
  radial.col(2).setZero();
  CHECK((divergence(W, radial).array() - 2.0).abs().maxCoeff() < 1e-9);
}

TEST_CASE("volume (eq. 1.30)") {
  const TriMesh sphere = make_icosphere(5, 1.5);
  CHECK(volume(sphere) == doctest::Approx(4.0 / 3.0 * M_PI * 1.5 * 1.5 * 1.5).epsilon(2e-3));
  // An axis-aligned box made of two grids is exact: build a cube from the shared mesh when present.
  if (!fires::test::shared_dir().empty()) {
    const TriMesh cube = load_trimesh(fires::test::shared_dir() + "/meshes/cube.obj").mesh;
    const double d = bounding_box_diagonal(cube) / std::sqrt(3.0);
    CHECK(volume(cube) == doctest::Approx(d * d * d).epsilon(1e-12));
  }
  TriMesh inward = make_icosphere(2);  // reversed orientation gives the negative volume
  TriMesh flipped;
  for (const auto vh : inward.vertices()) flipped.add_vertex(inward.point(vh));
  for (const auto fh : inward.faces()) {
    std::vector<TriMesh::VertexHandle> v;
    for (const auto vh : inward.fv_range(fh)) v.push_back(vh);
    std::reverse(v.begin(), v.end());
    flipped.add_face(v);
  }
  CHECK(volume(flipped) == doctest::Approx(-volume(inward)));
}

TEST_CASE("Dirichlet constraints (§1.3): the Laplace equation with linear boundary data") {
  const TriMesh grid = make_grid(15, 11, 1.4, 1.0, 0.3);
  const Coordinates x = vertex_positions(grid);
  const Eigen::VectorXd exact = (x.col(0) - 3.0 * x.col(1)).array() + 1.0;
  const Laplacian L = laplacian(grid);
  const DirichletProblem problem(L.Lbar, boundary_vertices(grid));
  CHECK(problem.constrained_indices().size() == 2 * (15 + 11) - 4);
  const Eigen::MatrixXd rhs = problem.reduced_rhs(Eigen::VectorXd::Zero(x.rows()), exact);
  Eigen::SparseLU<SparseMatrix> lu(problem.free_matrix());
  REQUIRE(lu.info() == Eigen::Success);
  const Eigen::MatrixXd xf = lu.solve(rhs);
  const Eigen::MatrixXd full = problem.expand(xf, exact);
  CHECK((full.col(0) - exact).cwiseAbs().maxCoeff() < 1e-10);
  CHECK_THROWS_AS(DirichletProblem(L.Lbar, {-1}), std::invalid_argument);
}

TEST_CASE("no NaN on slivers, zero-area faces and zero-length edges") {
  const TriMesh m = degenerate_patch();
  const Eigen::VectorXd fa = face_areas(m);
  CHECK(fa.minCoeff() < 1e-12);  // the patch really is degenerate
  for (auto kind : {VertexAreaKind::MixedVoronoi, VertexAreaKind::Barycentric}) {
    const Eigen::VectorXd a = vertex_areas(m, kind);
    CHECK(a.allFinite());
    CHECK(a.minCoeff() > 0);
  }
  const Coordinates x = vertex_positions(m);
  for (auto w : kAllWeights)
    for (auto norm : {LaplacianNormalization::Geometric, LaplacianNormalization::Unit}) {
      const std::string weight_name = to_string(w);
      CAPTURE(weight_name);
      const Laplacian L = laplacian(m, {w, norm});
      CHECK(Eigen::MatrixXd(L.Lbar).allFinite());
      CHECK(L.D.allFinite());
      CHECK(L.apply(x).allFinite());
    }
  CHECK(mean_curvature_normal(m).allFinite());
  CHECK(mean_curvature_normal(m, MeanCurvatureMethod::DivGrad).allFinite());
  CHECK(gaussian_curvature(m).allFinite());
  const PrincipalCurvatures pc = principal_curvatures(m);
  CHECK(pc.k1.allFinite());
  CHECK(pc.k2.allFinite());
  const FaceCurvature fc = face_curvatures(m);
  CHECK(fc.k1.allFinite());
  CHECK(Eigen::MatrixXd(face_gradient_matrix(m)).allFinite());
  const VertexGradient W = vertex_gradient(m);
  CHECK(gradient(W, x.col(2)).allFinite());
  CHECK(vertex_normals(m).allFinite());
}
