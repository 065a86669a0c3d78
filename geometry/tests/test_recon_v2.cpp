// FIRES V2's surface diffusion (§6.4) on quad meshes with constrained vertices, and the quad
// cotangent Laplacian it uses (eqs. 1.18, 1.19, 1.28 with a local triangulation).
#include <doctest/doctest.h>

#include <cmath>
#include <map>

#include "fires/geometry/reconstruction/quad_laplacian.hpp"
#include "fires/geometry/reconstruction/surface_diffusion.hpp"

using namespace fires::geometry;

namespace {

// Generalized Catmull-Clark splitting with flat positions (face centroid = corner mean, edge
// point = midpoint); on_curve marks the vertices on the cage's edges.
ControlMesh flat_split(const ControlMesh& m, std::vector<char>& on_curve) {
  ControlMesh out;
  out.points = m.points;
  std::vector<char> next = on_curve;
  std::map<std::pair<int, int>, int> mid;
  auto edge_point = [&](int a, int b) {
    const auto key = std::minmax(a, b);
    if (auto it = mid.find(key); it != mid.end()) return it->second;
    out.points.push_back(0.5 * (m.points[a] + m.points[b]));
    next.push_back(on_curve[a] && on_curve[b]);
    return mid[key] = out.num_vertices() - 1;
  };
  for (int f = 0; f < m.num_faces(); ++f) {
    const auto loop = m.face(f);
    Vec3 c(0, 0, 0);
    for (int v : loop) c += m.points[v];
    out.points.push_back(c / double(loop.size()));
    next.push_back(0);
    const int centre = out.num_vertices() - 1;
    const int k = static_cast<int>(loop.size());
    for (int i = 0; i < k; ++i)
      out.add_face(
          {loop[i], edge_point(loop[i], loop[(i + 1) % k]), centre, edge_point(loop[(i + k - 1) % k], loop[i])});
  }
  on_curve = next;
  return out;
}

// The sphere network of Fig. 7.7 at its 16n refinement: octahedron topology, vertices on the
// octahedron's edges projected onto the three great circles, the rest flat.
struct OctantSphere {
  ControlMesh mesh;
  std::vector<int> constrained;
  std::vector<Vec3> targets;
};
OctantSphere octant_sphere(double R, int levels) {
  ControlMesh m;
  m.points = {{R, 0, 0}, {-R, 0, 0}, {0, R, 0}, {0, -R, 0}, {0, 0, R}, {0, 0, -R}};
  const int tri[8][3] = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  for (const auto& t : tri) m.add_face({t[0], t[1], t[2]});
  std::vector<char> on_curve(6, 1);
  for (int l = 0; l < levels; ++l) m = flat_split(m, on_curve);
  OctantSphere s;
  for (int i = 0; i < m.num_vertices(); ++i)
    if (on_curve[i]) {
      m.points[i] = m.points[i].normalized() * R;
      s.constrained.push_back(i);
      s.targets.push_back(m.points[i]);
    }
  s.mesh = m;
  return s;
}

struct RadialError {
  double max = 0, mean = 0;
};
RadialError radial_error(const ControlMesh& m, double R) {
  RadialError e;
  for (const auto& p : m.points) {
    const double d = std::abs(p.norm() - R) / R;
    e.max = std::max(e.max, d);
    e.mean += d;
  }
  e.mean /= m.num_vertices();
  return e;
}

}  // namespace

TEST_CASE("quad Laplacian: symmetric, rows sum to zero, H exact on a sphere, zero on a plane") {
  const double R = 50;
  OctantSphere s = octant_sphere(R, 3);
  for (auto& p : s.mesh.points) p = p.normalized() * R;  // every vertex on the sphere
  QuadLaplacian lap(s.mesh);
  const Coordinates X = to_coordinates(s.mesh.points);
  lap.assemble(X);
  const SparseMatrix& L = lap.Lbar();
  CHECK((SparseMatrix(L.transpose()) - L).norm() < 1e-12 * L.norm());
  CHECK((L * Eigen::VectorXd::Ones(L.rows())).cwiseAbs().maxCoeff() < 1e-12);
  CHECK(lap.areas().sum() == doctest::Approx(4 * M_PI * R * R).epsilon(0.02));
  const Eigen::VectorXd H = lap.mean_curvature(X);
  CHECK(H.minCoeff() > 2 / R * (1 - 2e-3));
  CHECK(H.maxCoeff() < 2 / R * (1 + 2e-3));
  // Meyer's obtuse rule alone would be 37 % off at the valence-3 octant centres; Delaunay
  // diagonals vs both diagonals: both exact here with circumcentric areas.
  // The matrix-free evaluation agrees with the assembled operator.
  CHECK((quad_mean_curvature(s.mesh) - H).cwiseAbs().maxCoeff() < 1e-12 * H.cwiseAbs().maxCoeff());
  QuadLaplacian both(s.mesh, QuadTriangulation::BothDiagonals);
  both.assemble(X);
  CHECK(both.mean_curvature(X).maxCoeff() < 2 / R * (1 + 2e-3));
  // The pattern is the same for other positions (factorisations keep their analysis).
  const int nnz = L.nonZeros();
  lap.assemble(X * 2.0);
  CHECK(lap.Lbar().nonZeros() == nnz);
  CHECK(lap.mean_curvature(X * 2.0).maxCoeff() < 1 / R * (1 + 2e-3));
  // A planar, irregular quad grid: H = 0 in the interior.
  ControlMesh grid;
  for (int j = 0; j < 6; ++j)
    for (int i = 0; i < 6; ++i)
      grid.points.emplace_back(i + 0.3 * std::sin(7.0 * i * j), j + 0.2 * std::cos(3.0 * i), 0);
  for (int j = 0; j < 5; ++j)
    for (int i = 0; i < 5; ++i) grid.add_face({j * 6 + i, j * 6 + i + 1, (j + 1) * 6 + i + 1, (j + 1) * 6 + i});
  QuadLaplacian flat(grid);
  const Coordinates G = to_coordinates(grid.points);
  flat.assemble(G);
  const Eigen::VectorXd h = flat.mean_curvature(G);
  for (int i = 0; i < grid.num_vertices(); ++i)
    if (!flat.boundary()[i]) CHECK(std::abs(h[i]) < 1e-9);
  ControlMesh pentagon;
  pentagon.points.resize(5);
  pentagon.add_face({0, 1, 2, 3, 4});
  CHECK_THROWS_AS(QuadLaplacian{pentagon}, std::invalid_argument);
}

TEST_CASE("sphere from three great circles: the flow inflates the flat 16n mesh onto the sphere") {
  const double R = 50;  // mm
  OctantSphere s = octant_sphere(R, 3);
  CHECK(s.mesh.num_faces() == 8 * 48);  // 16n quads per triangle
  const RadialError before = radial_error(s.mesh, R);
  CHECK(before.max > 0.3);    // the flat octant centres sit at 1/sqrt(3) R
  SurfaceDiffusionOptions o;  // thesis defaults: lambda 1, sigma 0.2, n_max 5, 5 outer iterations
  const SurfaceDiffusionReport r = surface_diffusion(s.mesh, s.constrained, s.targets, o);
  const RadialError after = radial_error(s.mesh, R);
  MESSAGE("V2 sphere (384 quads, defaults): max ", 100 * after.max, " % R, mean ", 100 * after.mean,
          " % R, constraint residual ", r.max_constraint_residual, " mm, ", r.seconds * 1e3, " ms");
  CHECK(r.outer_iterations == 5);
  CHECK(after.max < 0.003);
  CHECK(after.mean < 0.001);
  CHECK(r.max_constraint_residual < 0.001 * R);
  // Symbolic analysis once per system, numeric refactorisation every later outer iteration.
  CHECK(r.pattern_reuses == 2 * (o.outer_iterations - 1));
  // The phase profile: every phase ran, and one thread's CPU time cannot exceed the wall time.
  const double phases = r.cpu_seconds_setup + r.cpu_seconds_assemble + r.cpu_seconds_step_one +
                        r.cpu_seconds_step_two_assemble + r.cpu_seconds_step_two_factorise +
                        r.cpu_seconds_step_two_solve;
  CHECK(r.cpu_seconds_assemble > 0);
  CHECK(r.cpu_seconds_step_one > 0);
  CHECK(r.cpu_seconds_step_two_factorise > 0);
  CHECK(r.cpu_seconds_step_two_solve > 0);
  CHECK(phases <= r.seconds + 1e-3);
  // The same network in metres gives the same shape (λ, σ, τ act on the unit-diagonal copy).
  OctantSphere m = octant_sphere(R / 1000, 3);
  surface_diffusion(m.mesh, m.constrained, m.targets, o);
  double worst = 0;
  for (int i = 0; i < m.mesh.num_vertices(); ++i)
    worst = std::max(worst, (m.mesh.points[i] * 1000 - s.mesh.points[i]).norm());
  CHECK(worst < 1e-9 * R);
}

TEST_CASE("the sphere is a fixed point; hard constraints keep the curves exactly") {
  const double R = 1;
  OctantSphere s = octant_sphere(R, 3);
  for (auto& p : s.mesh.points) p = p.normalized() * R;
  surface_diffusion(s.mesh, s.constrained, s.targets);
  CHECK(radial_error(s.mesh, R).max < 1e-4);
  OctantSphere h = octant_sphere(R, 3);
  SurfaceDiffusionOptions o;
  o.hard_constraints = true;
  const auto r = surface_diffusion(h.mesh, h.constrained, h.targets, o);
  CHECK(r.max_constraint_residual == 0);
  CHECK(radial_error(h.mesh, R).max < 0.003);
}

TEST_CASE("surface diffusion refuses bad input and leaves the mesh alone") {
  OctantSphere s = octant_sphere(1, 1);
  const auto before = s.mesh.points;
  SurfaceDiffusionOptions bad;
  bad.tau = 0;
  CHECK_THROWS_AS(surface_diffusion(s.mesh, s.constrained, s.targets, bad), std::invalid_argument);
  CHECK_THROWS_AS(surface_diffusion(s.mesh, {}, {}), std::invalid_argument);
  CHECK_THROWS_AS(surface_diffusion(s.mesh, {0}, {}), std::invalid_argument);
  CHECK_THROWS_AS(surface_diffusion(s.mesh, {100000}, {Vec3(0, 0, 0)}), std::invalid_argument);
  CHECK(s.mesh.points == before);
}

TEST_CASE("a workspace keeps the analysis for the next flow on the same faces, with the same result") {
  OctantSphere a = octant_sphere(50, 3), b = octant_sphere(50, 3);
  SurfaceDiffusionWorkspace workspace;
  ControlMesh first = a.mesh;
  const auto r1 = surface_diffusion(first, a.constrained, a.targets, {}, workspace);
  CHECK(workspace.reuses() == 0);
  // An edit that reshapes the curves (the sphere grows by 10 %) but keeps the topology.
  for (auto& t : b.targets) t *= 1.1;
  for (auto& p : b.mesh.points) p *= 1.1;
  ControlMesh second = b.mesh, alone = b.mesh;
  const auto r2 = surface_diffusion(second, b.constrained, b.targets, {}, workspace);
  CHECK(workspace.reuses() == 1);
  CHECK(r2.pattern_reuses == 2 * 5);  // every factorisation of the second flow was numeric only
  CHECK(r1.pattern_reuses == 2 * 4);
  surface_diffusion(alone, b.constrained, b.targets);
  double worst = 0;
  for (int i = 0; i < second.num_vertices(); ++i) worst = std::max(worst, (second.points[i] - alone.points[i]).norm());
  CHECK(worst < 1e-12 * 55);
  // Other faces: the workspace starts over.
  OctantSphere c = octant_sphere(50, 2);
  surface_diffusion(c.mesh, c.constrained, c.targets, {}, workspace);
  CHECK(workspace.reuses() == 1);
}
