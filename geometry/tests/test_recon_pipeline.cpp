// The whole reconstruction (Fig. 3.2): triquadrification (§6.1), V1 basic refinement (§6.2),
// NULISS/NULISSmod (§6.3.1), V2 (§6.4) and the subdivision, on networks with known answers:
// the sphere of Fig. 7.7, the box of Fig. 7.6, a skinned cylinder and a handle.
#include <doctest/doctest.h>

#include <cmath>
#include <random>

#include "fires/geometry/coons_patch.hpp"
#include "fires/geometry/reconstruction/basic_refinement.hpp"
#include "fires/geometry/reconstruction/catmull_clark.hpp"
#include "fires/geometry/reconstruction/example_networks.hpp"
#include "fires/geometry/reconstruction/nuliss.hpp"
#include "fires/geometry/reconstruction/reconstruct.hpp"
#include "fires/geometry/reconstruction/sharpness.hpp"
#include "fires/geometry/reconstruction/triquadrification.hpp"

using namespace fires::geometry;
using Vec = Eigen::Vector3d;

namespace {

struct Radial {
  double max = 0, mean = 0;
};
template <class Points>
Radial radial(const Points& pts, double R) {
  Radial r;
  for (const auto& p : pts) {
    const double e = std::abs(std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]) - R) / R;
    r.max = std::max(r.max, e);
    r.mean += e;
  }
  r.mean /= static_cast<double>(pts.size());
  return r;
}

ReconstructionOptions with(ReconstructionMethod method, const std::string& subdivision, int steps = 2) {
  ReconstructionOptions o;
  o.method = method;
  o.subdivision = parse_subdivision(subdivision, steps);
  return o;
}

// A planar star polygon network: one face of n edges around the origin (radii alternating).
PolylineMesh star_network(int n, std::mt19937& rng, bool planar) {
  std::uniform_real_distribution<double> radius(0.6, 1.4), height(-0.3, 0.3);
  PolylineMesh m;
  std::vector<VertexIndex> v;
  for (int k = 0; k < n; ++k) {
    const double a = 2 * M_PI * k / n;
    v.push_back(m.add_vertex(Vec(radius(rng) * std::cos(a), radius(rng) * std::sin(a), planar ? 0.0 : height(rng))));
  }
  std::vector<FaceEdge> face;
  for (int k = 0; k < n; ++k) {
    const Vec a = m.vertex(v[k]).position, b = m.vertex(v[(k + 1) % n]).position;
    std::vector<Vec> pts;
    for (int j = 0; j <= 6; ++j) {
      const double t = j / 6.0;
      Vec p = (1 - t) * a + t * b;
      p += 0.1 * std::sin(M_PI * t) * Vec(p.x(), p.y(), 0);  // bulge outwards in the plane
      pts.push_back(p);
    }
    const CurveId id = m.new_curve();
    face.push_back({m.add_edge(v[k], v[(k + 1) % n], make_polyline(pts), id), false});
  }
  m.add_face(face);
  return m;
}

}  // namespace

TEST_CASE("sphere from three orthogonal great circles (Fig. 7.7, R = 50 mm)") {
  const double R = 50;
  const PolylineMesh net = sphere_network(R, 17);
  const Reconstruction v2 = reconstruct(net);  // the default pipeline: V2 + interpolating Catmull-Clark
  CHECK(v2.refined.faces.size() == 8 * 48u);   // 16n quads per triangle
  const Radial refined = radial(v2.refined.vertices, R);
  const Radial final_surface = radial(v2.surface.points, R);
  const CurveDistance curves = curve_distance(net, v2.surface);
  MESSAGE("V2 mesh before subdivision: max ", 100 * refined.max, " % R, mean ", 100 * refined.mean,
          " % R; final surface (cc-interp x2, ", v2.surface.num_faces(), " quads): max ", 100 * final_surface.max,
          " % R, mean ", 100 * final_surface.mean, " % R; curves max ", curves.max, " mm");
  CHECK(refined.max < 0.003);
  CHECK(refined.mean < 0.001);
  CHECK(final_surface.max < 0.005);
  CHECK(curves.max < 0.005 * R);
  // Plain Catmull-Clark shrinks the same mesh (≈ 1.2 % R): the reason the default interpolates.
  const Radial cc = radial(reconstruct(net, with(ReconstructionMethod::V2, "cc")).surface.points, R);
  CHECK(cc.max > 0.01);
  // V1 + Catmull-Clark beside it: bilinear Coons patches of the octants are flatter than the sphere.
  const Reconstruction v1 = reconstruct(net, with(ReconstructionMethod::V1, "cc"));
  const Radial v1r = radial(v1.surface.points, R);
  MESSAGE("V1 + Catmull-Clark x2: max ", 100 * v1r.max, " % R, mean ", 100 * v1r.mean, " % R; V2 + cc x2: max ",
          100 * cc.max, " % R");
  CHECK(v1r.max > refined.max);
  CHECK(surface_topology(v2.surface).genus == 0);
  // Mean curvature per vertex: 2/R, whether refined from the Refined Mesh or evaluated on the surface.
  ReconstructionOptions exact;
  exact.curvature = CurvatureSource::Surface;
  for (const auto& H : {v2.mean_curvature, reconstruct(net, exact).mean_curvature}) {
    REQUIRE(H.size() == v2.surface.points.size());
    for (double h : H) CHECK(h == doctest::Approx(2 / R).epsilon(0.02));
  }
}

TEST_CASE("box network (Fig. 7.6, 100 mm) with the four curves of one face sharp") {
  const double a = 100;
  const PolylineMesh net = box_network(a, box_top_face_edges(), 9);
  const Reconstruction r = reconstruct(net);
  double top = 0, bulge = 0;
  for (const auto& p : r.surface.points) {
    const double ax = std::abs(p[0]), ay = std::abs(p[1]);
    if (p[2] > 0 && p[2] >= std::max(ax, ay) && ax < a / 2 && ay < a / 2) top = std::max(top, std::abs(p[2] - a / 2));
    if (ax >= std::max(ay, std::abs(p[2]))) bulge = std::max(bulge, ax - a / 2);
  }
  MESSAGE("sharp top face: max distance from its plane ", top, " mm; smooth side faces bulge ", bulge, " mm");
  CHECK(top < 0.005 * a);   // planar within 0.5 % of the edge
  CHECK(bulge > 0.10 * a);  // the smooth faces round out by more than 10 % of the edge
  // eq. 6.5's S(X_i) on the Refined Mesh: the top corners have two sharp edges (crease), the other
  // corners none; every vertex inside a sharp curve is a crease vertex.
  const ControlMesh refined = to_control_mesh(r.refined);
  const auto S = vertex_sharpness(refined);
  const auto feature = classify_vertices(refined);
  for (int v : {4, 5, 6, 7}) CHECK((S[v] == 2 && feature[v] == VertexFeature::Crease));
  for (int v : {0, 1, 2, 3}) CHECK((S[v] == 0 && feature[v] == VertexFeature::Smooth));
  int crease_vertices = 0;
  for (const auto& e : r.refined.edges)
    if (e.sharpness > 0)
      for (int v : e.vertices) crease_vertices += feature[v] == VertexFeature::Crease;
  CHECK(crease_vertices == 2 * 4 * 8);  // 4 curves of 8 edges, each edge's two ends
  // One more sharp curve, the vertical edge 3-7: vertex 7 joins three sharp curves (corner, S = 3),
  // vertex 3 ends one (dart, S = 1).
  auto sharp = box_top_face_edges();
  sharp.push_back({3, 7});
  const Reconstruction d = reconstruct(box_network(a, sharp, 9));
  const ControlMesh dm = to_control_mesh(d.refined);
  const auto dS = vertex_sharpness(dm);
  const auto df = classify_vertices(dm);
  CHECK((dS[7] == 3 && df[7] == VertexFeature::Corner));
  CHECK((dS[3] == 1 && df[3] == VertexFeature::Dart));
  CHECK((dS[5] == 2 && df[5] == VertexFeature::Crease));
  CHECK((dS[0] == 0 && df[0] == VertexFeature::Smooth));
}

TEST_CASE("all twelve box curves sharp: the box stays a box through the final subdivision") {
  const double a = 100;
  const PolylineMesh net = box_network(a, box_all_edges(), 9);
  for (const char* sub : {"cc-interp", "cc", "nulissmod"}) {
    CAPTURE(sub);
    const Reconstruction r = reconstruct(net, with(ReconstructionMethod::V2, sub, 3));
    double worst = 0;
    for (const auto& p : r.surface.points)
      worst = std::max(worst, std::abs(std::max({std::abs(p[0]), std::abs(p[1]), std::abs(p[2])}) - a / 2));
    CHECK(worst < 1e-9);
  }
  const Reconstruction v1 = reconstruct(net, with(ReconstructionMethod::V1, "cc", 3));
  double worst = 0;
  for (const auto& p : v1.surface.points)
    worst = std::max(worst, std::abs(std::max({std::abs(p[0]), std::abs(p[1]), std::abs(p[2])}) - a / 2));
  CHECK(worst < 1e-9);
}

TEST_CASE("cylinder by skinning (r = 30 mm, h = 100 mm, 3 profiles + 2 spines)") {
  const double r = 30, h = 100;
  const PolylineMesh net = cylinder_network(r, h, 3, 17);
  for (auto method : {ReconstructionMethod::V2, ReconstructionMethod::V1}) {
    CAPTURE(std::string(to_string(method)));
    ReconstructionOptions o;
    o.method = method;
    const Reconstruction rec = reconstruct(net, o);
    double worst = 0;
    for (const auto& p : rec.surface.points)
      if (p[2] > h / 4 && p[2] < 3 * h / 4) worst = std::max(worst, std::abs(std::hypot(p[0], p[1]) - r));
    MESSAGE(to_string(method), " cylinder, middle half: max ", 100 * worst / r, " % r");
    CHECK(worst < 0.015 * r);
    const SurfaceTopology t = surface_topology(rec.surface);
    CHECK(t.manifold);
    CHECK(t.boundary_loops == 2);
  }
}

TEST_CASE("a genus-1 handle network (disk, two holes, glued tube): manifold, genus 1, one boundary loop") {
  const PolylineMesh net = handle_network(10.0, 9);
  REQUIRE(net.validate().ok);
  for (auto method : {ReconstructionMethod::V2, ReconstructionMethod::V1}) {
    CAPTURE(std::string(to_string(method)));
    ReconstructionOptions o;
    o.method = method;
    const SurfaceTopology t = surface_topology(reconstruct(net, o).surface);
    CHECK(t.manifold);
    CHECK(t.genus == 1);
    CHECK(t.boundary_loops == 1);
  }
}

TEST_CASE("triquadrification: n-gons become (n-2)/2 quads, or (n-3)/2 quads and a triangle") {
  std::mt19937 rng(7);
  for (int n = 5; n <= 12; ++n) {
    for (bool planar : {true, false}) {
      CAPTURE(n);
      CAPTURE(planar);
      const PolylineMesh net = star_network(n, rng, planar);
      TriquadrificationReport report;
      const RefinedMesh base = triquadrify(net, {}, &report);
      CHECK(report.split_faces == 1);
      CHECK(report.quads == (n % 2 == 0 ? (n - 2) / 2 : (n - 3) / 2));
      CHECK(report.triangles == n % 2);
      CHECK(report.new_edges == report.quads + report.triangles - 1);
      CHECK(base.faces.size() == static_cast<std::size_t>(report.quads + report.triangles));
      // Every edge used once or twice, faces closed, polyline ends on their vertices.
      const auto uses = base.edge_faces();
      for (std::size_t e = 0; e < base.edges.size(); ++e) {
        CHECK(uses[e].size() == (base.edges[e].original ? 1u : 2u));
        CHECK((base.edges[e].polyline.points.front() - base.vertices[base.edges[e].vertices[0]]).norm() == 0);
        CHECK((base.edges[e].polyline.points.back() - base.vertices[base.edges[e].vertices[1]]).norm() == 0);
      }
      for (std::size_t f = 0; f < base.faces.size(); ++f) {
        const auto& fes = base.faces[f].edges;
        for (std::size_t k = 0; k < fes.size(); ++k)
          CHECK(base.end_vertex(fes[k]) == base.start_vertex(fes[(k + 1) % fes.size()]));
      }
      // On a planar face the Coons-sampled new polylines stay in the plane.
      if (planar)
        for (const auto& e : base.edges)
          for (const auto& p : e.polyline.points) CHECK(std::abs(p.z()) < 1e-12);
      // The whole V1 pipeline on it gives a valid disk.
      const Reconstruction r = reconstruct(net, with(ReconstructionMethod::V1, "nulissmod", 1));
      const SurfaceTopology t = surface_topology(r.surface);
      CHECK((t.manifold && t.genus == 0 && t.boundary_loops == 1));
    }
  }
}

TEST_CASE("basic refinement: S steps sample the Coons patch on the (2^S + 1)^2 grid, 4^S quads per quad") {
  // One quad face with curved sides.
  PolylineMesh net;
  const Vec c[4] = {{0, 0, 0}, {2, 0, 0.3}, {2, 1.5, 0}, {0, 1.5, -0.2}};
  std::vector<VertexIndex> v;
  for (const auto& p : c) v.push_back(net.add_vertex(p));
  std::vector<FaceEdge> face;
  for (int k = 0; k < 4; ++k) {
    const Vec a = c[k], b = c[(k + 1) % 4];
    std::vector<Vec> pts;
    for (int j = 0; j <= 10; ++j) {
      const double t = j / 10.0;
      pts.push_back((1 - t) * a + t * b + Vec(0, 0, 0.4 * std::sin(M_PI * t) * (k % 2 ? 1 : -1)));
    }
    face.push_back({net.add_edge(v[k], v[(k + 1) % 4], make_polyline(pts), net.new_curve()), false});
  }
  net.add_face(face);
  const RefinedMesh base = refined_mesh_from_network(net);
  const auto& fe = base.faces[0].edges;
  const CoonsPatch patch(base.directed_polyline(fe[0]), base.directed_polyline(fe[1]),
                         reversed_polyline(base.directed_polyline(fe[2])),
                         reversed_polyline(base.directed_polyline(fe[3])));
  for (int S = 1; S <= 3; ++S) {
    const RefinedMesh refined = basic_refinement(base, S);
    CHECK(refined.faces.size() == static_cast<std::size_t>(1 << (2 * S)));
    const int g = 1 << S;
    // Every refined vertex is a grid point x(i/2^S, j/2^S) of the base patch.
    int matched = 0;
    for (const auto& p : refined.vertices) {
      double best = 1e9;
      for (int i = 0; i <= g; ++i)
        for (int j = 0; j <= g; ++j) best = std::min(best, (patch.evaluate(double(i) / g, double(j) / g) - p).norm());
      matched += best < 1e-12;
    }
    CHECK(matched == (g + 1) * (g + 1));
    CHECK(refined.vertices.size() == static_cast<std::size_t>((g + 1) * (g + 1)));
  }
  // A triangle becomes three quads, then twelve.
  std::mt19937 rng(3);
  CHECK(basic_refinement(refined_mesh_from_network(star_network(3, rng, false)), 2).faces.size() == 12u);
}

TEST_CASE(
    "NULISS interpolates, reproduces planes, and is the 4-point scheme on a uniform grid; NULISSmod edge "
    "points lie on the polylines") {
  CHECK((four_point_rule(Vec(0, 0, 0), Vec(1, 0, 0), Vec(2, 0, 0), Vec(3, 0, 0)) - Vec(1.5, 0, 0)).norm() < 1e-15);
  // Uniform knots: Dyn-Levin-Gregory's (-1, 9, 9, -1)/16.
  const Vec p0(0, 0, 0), p1(0.6, 0.8, 0), p2(1.6, 0.8, 0), p3(2.2, 0, 0);  // equal spacing: uniform knots
  CHECK((four_point_rule(p0, p1, p2, p3) - (-p0 + 9 * p1 + 9 * p2 - p3) / 16).norm() < 1e-15);

  const PolylineMesh net = sphere_network(1.0, 17);
  const Reconstruction r = reconstruct(net, with(ReconstructionMethod::V1, "cc", 0));
  const RefinedMesh& refined = r.refined;
  for (auto variant : {NulissVariant::Plain, NulissVariant::Modified}) {
    const RefinedMesh next = nuliss_step(refined, variant);
    CHECK(next.faces.size() == 4 * refined.faces.size());
    for (std::size_t v = 0; v < refined.vertices.size(); ++v)
      CHECK((next.vertices[v] - refined.vertices[v]).norm() == 0);
  }
  // NULISSmod: the new vertices on the network's curves lie on their polylines.
  const RefinedMesh mod = nuliss_step(refined, NulissVariant::Modified);
  int on_curve = 0;
  for (const auto& e : mod.edges) {
    if (!e.original || e.polyline.points.size() < 2) continue;
    for (int v : e.vertices) {
      const Vec p = mod.vertices[v];
      double best = 1e9;
      for (std::size_t k = 0; k < net.n_edges(); ++k)
        best = std::min(best,
                        (closest_point_on_polyline(net.edge_polyline(static_cast<EdgeIndex>(k)), p).first - p).norm());
      CHECK(best < 1e-12);
      ++on_curve;
    }
  }
  CHECK(on_curve > 0);
  // A planar quad grid stays planar under both variants.
  const PolylineMesh flat = box_network(1.0, {}, 5);
  RefinedMesh plane = refined_mesh_from_network(flat);
  for (auto& p : plane.vertices) p.z() = 0;
  for (auto& e : plane.edges)
    for (auto& p : e.polyline.points) p.z() = 0;
  plane.faces = {plane.faces[0]};  // the bottom face, now with its boundary
  RefinedMesh sub = nuliss_step(basic_refinement(plane, 1), NulissVariant::Plain);
  for (const auto& p : sub.vertices) CHECK(std::abs(p.z()) < 1e-15);
}

TEST_CASE("parsing and bad networks") {
  CHECK(to_string(parse_subdivision("hybrid:1+2")) == "hybrid:1+2");
  CHECK(parse_subdivision("nulissmod", 3).steps == 3);
  CHECK_THROWS_AS(parse_subdivision("loop"), std::invalid_argument);
  CHECK_THROWS_AS(parse_subdivision("hybrid:1"), std::invalid_argument);
  CHECK_THROWS_AS(parse_subdivision("hybrid:x+2"), std::invalid_argument);
  CHECK_THROWS_AS(parse_reconstruction_method("v3"), std::invalid_argument);
  PolylineMesh empty;
  CHECK_THROWS_WITH_AS(reconstruct(empty), doctest::Contains("no face"), MeshInputError);
  PolylineMesh open;  // two vertices joined by one curve: no face
  const auto a = open.add_vertex(Vec(0, 0, 0)), b = open.add_vertex(Vec(1, 0, 0));
  open.add_edge(a, b, make_polyline({Vec(0, 0, 0), Vec(1, 0, 0)}), open.new_curve());
  CHECK_THROWS_AS(reconstruct(open), MeshInputError);
}
