// The deformation API's inputs and building blocks: bad selections are clear errors, an empty F
// moves the mesh rigidly (every method, error <= 1e-9), the rotated Laplacian coordinates of eqs.
// 2.74–2.77 reproduce the rest coordinates and rotate with a rigid motion, their Jacobian matches
// finite differences, the local shape matching recovers a rotation, the distortion measures and
// the selections, and the generated figure meshes are valid.
#include <doctest/doctest.h>

#include <cmath>

#include "fires/geometry/deformation/deformation_measures.hpp"
#include "fires/geometry/deformation/deformer.hpp"
#include "fires/geometry/deformation/figure_cases.hpp"
#include "fires/geometry/deformation/laplacian_rotation.hpp"
#include "fires/geometry/deformation/vertex_selection.hpp"
#include "fires/geometry/laplacian.hpp"
#include "fires/geometry/mesh_io.hpp"
#include "fires/geometry/mesh_measures.hpp"
#include "fires/geometry/mesh_validation.hpp"
#include "fires/geometry/primitives.hpp"
#include "fires/test/support.hpp"

using namespace fires::geometry;

namespace {

constexpr DeformMethod kAll[] = {DeformMethod::Stretch,          DeformMethod::Bend,
                                 DeformMethod::Combined,         DeformMethod::TotalAlternating,
                                 DeformMethod::TotalGaussNewton, DeformMethod::Laplacian};

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

Eigen::Affine3d some_rigid_motion() {
  return Eigen::Translation3d(0.3, -0.1, 0.2) * Eigen::AngleAxisd(1.1, Eigen::Vector3d(1, -2, 0.5).normalized());
}

}  // namespace

TEST_CASE("bad selections are clear errors") {
  const TriMesh mesh = make_icosphere(2);
  const int n = static_cast<int>(mesh.n_vertices());
  CHECK(message_of([&] { Deformer(mesh, {1, 2}, {}); }).find("handle set H is empty") != std::string::npos);
  const std::string overlap = message_of([&] { Deformer(mesh, {1, 2, 3}, {3, 4}); });
  CHECK(overlap.find("both the fixed set F and the handle set H") != std::string::npos);
  CHECK(overlap.find("vertex 3") != std::string::npos);
  const std::string range = message_of([&] { Deformer(mesh, {n}, {0}); });
  CHECK(range.find("out of range") != std::string::npos);
  CHECK(message_of([&] { Deformer(mesh, {}, {-1}); }).find("out of range") != std::string::npos);
  CHECK(message_of([&] { Deformer(mesh, {1}, {0}, {.iterations_per_frame = 0}); }).find("iterations_per_frame") !=
        std::string::npos);
  CHECK(parse_deform_method("total-gn") == DeformMethod::TotalGaussNewton);
  CHECK(message_of([] { parse_deform_method("arap"); }).find("unknown deformation method 'arap'") != std::string::npos);
  for (const DeformMethod m : kAll) CHECK(parse_deform_method(to_string(m)) == m);
  // duplicates within a set are fine
  CHECK_NOTHROW(Deformer(mesh, {1, 1, 2}, {5, 5}));
}

TEST_CASE("an empty F moves the mesh rigidly with the handle, for every method") {
  const TriMesh mesh = make_cylinder(0.3, 1.0, 12, 8, 1);
  const std::vector<int> handle = vertices_in_slab(mesh, 2, 0.9, 1.0);
  for (const DeformMethod m : kAll) {
    CAPTURE(std::string(to_string(m)));
    Deformer d(mesh, {}, handle, {.method = m});
    for (const Eigen::Affine3d& T : {Eigen::Affine3d(Eigen::Translation3d(0.5, -0.25, 2.0)), some_rigid_motion()}) {
      const Coordinates& Y = d.drag(T);
      double worst = 0;
      for (Eigen::Index i = 0; i < Y.rows(); ++i)
        worst = std::max(worst, (Y.row(i).transpose() - T * d.rest_positions().row(i).transpose()).norm());
      CHECK(worst <= 1e-9);
    }
  }
}

TEST_CASE("a translated handle with F fixed: linear methods translate the handle exactly, F stays bit for bit") {
  const DeformationCase c = bumpy_plane_case(0.3);
  for (const DeformMethod m : kAll) {
    CAPTURE(std::string(to_string(m)));
    Deformer d(c.mesh, c.fixed, c.handle, {.method = m});
    const Coordinates& Y = d.solve(c.transform, 50);
    for (const int f : c.fixed) CHECK(Y.row(f) == d.rest_positions().row(f));
    CHECK(max_handle_error(d.rest_positions(), Y, c.handle, c.transform) < 1e-12);
    CHECK(Y.allFinite());
  }
}

TEST_CASE("components without constraints stay where they are") {
  TriMesh two = make_icosphere(1);
  const auto n1 = static_cast<int>(two.n_vertices());
  TriMesh other = make_icosphere(1);
  std::vector<TriMesh::VertexHandle> map;
  for (const auto v : other.vertices()) map.push_back(two.add_vertex(other.point(v) + Vec3(5, 0, 0)));
  for (const auto f : other.faces()) {
    std::vector<TriMesh::VertexHandle> fv;
    for (const auto v : other.fv_range(f)) fv.push_back(map[static_cast<std::size_t>(v.idx())]);
    two.add_face(fv);
  }
  const std::vector<int> fixed = vertices_in_box(two, Vec3(-2, -2, -2), Vec3(2, 2, -0.5));
  const std::vector<int> handle = vertices_in_box(two, Vec3(-2, -2, 0.5), Vec3(2, 2, 2));
  for (const DeformMethod m : kAll) {
    CAPTURE(std::string(to_string(m)));
    Deformer d(two, fixed, handle, {.method = m});
    const Coordinates& Y = d.solve(Eigen::Affine3d(Eigen::Translation3d(0, 0, 0.3)), 30);
    for (Eigen::Index i = n1; i < Y.rows(); ++i) CHECK(Y.row(i) == d.rest_positions().row(i));
  }
}

TEST_CASE("rotated Laplacian coordinates (eqs. 2.74-2.77): exact at rest, rotate rigidly, exact Jacobian") {
  for (const TriMesh& mesh : {make_icosphere(2), bumpy_plane_case(0.2).mesh, make_cylinder(0.2, 1.0, 10, 6, 1)}) {
    const Coordinates X = vertex_positions(mesh);
    const Laplacian L = laplacian(mesh);
    const Eigen::MatrixXd beta = L.Lbar * Eigen::MatrixXd(X);
    RotatedLaplacianCoordinates rot(mesh, X, beta);
    CHECK(rot.rest_representation_error() < 1e-9);
    const double scale = beta.rowwise().norm().maxCoeff();
    CHECK((rot.evaluate(X) - beta).cwiseAbs().maxCoeff() < 1e-9 * scale);
    const Eigen::Affine3d T = some_rigid_motion();
    Eigen::MatrixXd Y(X.rows(), 3);
    for (Eigen::Index i = 0; i < X.rows(); ++i) Y.row(i) = (T * X.row(i).transpose()).transpose();
    const Eigen::MatrixXd expected = beta * T.rotation().transpose();
    CHECK((rot.evaluate(Y) - expected).cwiseAbs().maxCoeff() < 1e-9 * scale);
    // a non-rigid state: the Jacobian product against central differences
    Eigen::MatrixXd Z = Y + 0.05 * Eigen::MatrixXd::Random(X.rows(), 3) * edge_lengths(mesh).mean;
    const Eigen::MatrixXd V = Eigen::MatrixXd::Random(X.rows(), 3);
    rot.linearize(Z);
    const Eigen::MatrixXd J = rot.jacobian_product(V);
    const double h = 1e-6;
    const Eigen::MatrixXd fd = (rot.evaluate(Z + h * V) - rot.evaluate(Z - h * V)) / (2 * h);
    CHECK((J - fd).cwiseAbs().maxCoeff() < 1e-5 * std::max(1.0, fd.cwiseAbs().maxCoeff()));
    // local shape matching recovers the rigid rotation too
    LocalShapeMatching lsm(mesh, X, L.Lbar, beta);
    CHECK((lsm.evaluate(Y) - expected).cwiseAbs().maxCoeff() < 1e-9 * scale);
  }
}

TEST_CASE("distortion measures") {
  const TriMesh mesh = make_cube_grid(4);
  const Coordinates X = vertex_positions(mesh);
  const DeformationDistortion zero = deformation_distortion(mesh, X, X);
  CHECK(zero.edge_length_change_rms_pct == 0);
  CHECK(zero.normal_change_deg_mean == 0);
  CHECK(zero.dihedral_change_deg_mean == 0);
  CHECK(arap_energy(mesh, X, X) == doctest::Approx(0).epsilon(1e-12));
  Coordinates R(X.rows(), 3);
  const Eigen::Affine3d T = some_rigid_motion();
  for (Eigen::Index i = 0; i < X.rows(); ++i) R.row(i) = (T * X.row(i).transpose()).transpose();
  const DeformationDistortion rigid = deformation_distortion(mesh, X, R);
  CHECK(rigid.edge_length_change_rms_pct < 1e-10);
  CHECK(rigid.dihedral_change_deg_mean < 1e-8);
  CHECK(rigid.normal_change_deg_mean > 10);  // normals turn with the motion
  CHECK(arap_energy(mesh, X, R) < 1e-20);
  const DeformationDistortion scaled = deformation_distortion(mesh, X, 1.1 * X);
  CHECK(scaled.edge_length_change_rms_pct == doctest::Approx(10.0));
  CHECK(scaled.area_change_pct == doctest::Approx(21.0));
  CHECK(arap_energy(mesh, X, 1.1 * X) > 0);
  CHECK_THROWS_AS(deformation_distortion(mesh, X, X.topRows(3)), std::invalid_argument);
}

TEST_CASE("selections") {
  const TriMesh grid = make_grid(11, 11, 1.0, 1.0);
  CHECK(vertices_in_sphere(grid, Vec3(0.5, 0.5, 0), 0.05).size() == 1);
  CHECK(vertices_in_sphere(grid, Vec3(0.5, 0.5, 0), 0.1 + 1e-9).size() == 5);
  CHECK(vertices_in_box(grid, Vec3(1, 1, 1), Vec3(0.75, 0.75, -1)).size() == 9);  // corners in any order
  CHECK(vertices_in_slab(grid, 0, 0.0, 0.1).size() == 22);
  CHECK(vertices_in_sphere(grid, Vec3(5, 5, 5), 0.1).empty());
  CHECK_THROWS_AS(vertices_in_sphere(grid, Vec3(0, 0, 0), -1), std::invalid_argument);
  CHECK_THROWS_AS(vertices_in_slab(grid, 3, 0, 1), std::invalid_argument);
}

TEST_CASE("the generated figure meshes are valid") {
  fires::test::TempDir dir;
  for (const DeformationCase& c : {bumpy_plane_case(), cylinder_case(), cube_case()}) {
    CAPTURE(c.name);
    write_mesh(c.mesh, dir / (c.name + ".off"));
    const ValidationReport r = validate(read_polygon_soup(dir / (c.name + ".off")));
    CHECK(r.problems().empty());
    CHECK(r.components == 1);
    CHECK(!c.fixed.empty());
    CHECK(!c.handle.empty());
    if (c.name != "bumpy-plane") {
      CHECK(r.closed());
      CHECK(volume(c.mesh) > 0);  // outward orientation
    }
  }
  const TriMesh cyl = make_cylinder(1.0, 2.0, 64, 32, 8);
  CHECK(volume(cyl) == doctest::Approx(2 * M_PI).epsilon(0.01));
  CHECK_THROWS_AS(make_cylinder(1, 1, 2, 3), std::invalid_argument);
  CHECK_THROWS_AS(make_bumpy_plane(2), std::invalid_argument);
}
