#include "fires/geometry/reconstruction/nuliss.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "fires/geometry/coons_patch.hpp"

namespace fires::geometry {

namespace {

using Vec = Eigen::Vector3d;

// The refined mesh of one 1-to-n split: every old edge split at one point (given per edge with the
// two child polylines), every face joined to a new centre by straight edges.
struct SplitBuilder {
  const RefinedMesh& in;
  RefinedMesh out;
  std::vector<int> mid;
  std::vector<std::array<int, 2>> child;

  explicit SplitBuilder(const RefinedMesh& mesh) : in(mesh), mid(mesh.edges.size()), child(mesh.edges.size()) {
    out.vertices = mesh.vertices;
  }
  void split_edge(int e, Polyline first, Polyline second) {
    const RefinedEdge& edge = in.edges[e];
    mid[e] = out.add_vertex(first.points.back());
    child[e][0] = out.add_edge(edge.vertices[0], mid[e], std::move(first), edge.sharpness, edge.drawn, edge.original);
    child[e][1] = out.add_edge(mid[e], edge.vertices[1], std::move(second), edge.sharpness, edge.drawn, edge.original);
  }
  FaceEdge first_half(const FaceEdge& fe) const {
    return {static_cast<EdgeIndex>(child[fe.edge][fe.reversed ? 1 : 0]), fe.reversed};
  }
  FaceEdge second_half(const FaceEdge& fe) const {
    return {static_cast<EdgeIndex>(child[fe.edge][fe.reversed ? 0 : 1]), fe.reversed};
  }
  // Face f around a new centre: one quad per corner.
  void fan(int f, const Vec& centre) {
    const auto& fes = in.faces[f].edges;
    const int n = static_cast<int>(fes.size());
    const int c = out.add_vertex(centre);
    std::vector<int> spoke(n);
    for (int k = 0; k < n; ++k) {
      const int m = mid[fes[k].edge];
      spoke[k] = out.add_edge(c, m, straight_polyline(centre, out.vertices[m]), 0.0f, false, false);
    }
    for (int k = 0; k < n; ++k) {
      const int prev = (k + n - 1) % n;
      out.faces.push_back({{first_half(fes[k]),
                            {static_cast<EdgeIndex>(spoke[k]), true},
                            {static_cast<EdgeIndex>(spoke[prev]), false},
                            second_half(fes[prev])}});
    }
  }
};

// Lagrange quadratic through (t0, p0), (t1, p1), (t2, p2) at t.
Vec quadratic(double t0, double t1, double t2, const Vec& p0, const Vec& p1, const Vec& p2, double t) {
  const double l0 = (t - t1) * (t - t2) / ((t0 - t1) * (t0 - t2));
  const double l1 = (t - t0) * (t - t2) / ((t1 - t0) * (t1 - t2));
  const double l2 = (t - t0) * (t - t1) / ((t2 - t0) * (t2 - t1));
  return l0 * p0 + l1 * p1 + l2 * p2;
}

constexpr float kSharp = 0.5f;

}  // namespace

Vec four_point_rule(const Vec& p0, const Vec& p1, const Vec& p2, const Vec& p3) {
  const double d1 = std::sqrt((p1 - p0).norm()), d2 = std::sqrt((p2 - p1).norm()), d3 = std::sqrt((p3 - p2).norm());
  if (!(d2 > 0)) return 0.5 * (p1 + p2);
  const double t0 = 0, t1 = d1, t2 = d1 + d2, t3 = d1 + d2 + d3, t = 0.5 * (t1 + t2);
  const bool left = d1 > 0, right = d3 > 0;
  if (!left && !right) return 0.5 * (p1 + p2);
  const Vec a = left ? quadratic(t0, t1, t2, p0, p1, p2, t) : Vec::Zero();
  const Vec b = right ? quadratic(t1, t2, t3, p1, p2, p3, t) : Vec::Zero();
  if (!left) return b;
  if (!right) return a;
  return 0.5 * (a + b);
}

RefinedMesh nuliss_step(const RefinedMesh& mesh, NulissVariant variant) {
  for (std::size_t f = 0; f < mesh.faces.size(); ++f)
    if (mesh.faces[f].edges.size() != 4)
      throw std::invalid_argument("NULISS: face " + std::to_string(f) + " is not a quad");
  const int nv = static_cast<int>(mesh.vertices.size()), ne = static_cast<int>(mesh.edges.size());
  const auto edge_faces = mesh.edge_faces();
  std::vector<std::vector<int>> vertex_edges(nv);
  for (int e = 0; e < ne; ++e)
    for (int v : mesh.edges[e].vertices) vertex_edges[v].push_back(e);
  std::vector<char> feature(ne), boundary_vertex(nv, 0);
  std::vector<int> feature_count(nv, 0);
  for (int e = 0; e < ne; ++e) {
    const bool boundary = edge_faces[e].size() < 2;
    feature[e] = boundary || mesh.edges[e].sharpness >= kSharp;
    for (int v : mesh.edges[e].vertices) {
      feature_count[v] += feature[e];
      if (boundary) boundary_vertex[v] = 1;
    }
  }
  auto other_end = [&](int e, int v) {
    const auto& ev = mesh.edges[e].vertices;
    return ev[0] == v ? ev[1] : ev[0];
  };
  // The point beyond a on the mesh line through edge e = (a, b).
  auto beyond = [&](int a, int e) -> Vec {
    const Vec& pa = mesh.vertices[a];
    const Vec& pb = mesh.vertices[other_end(e, a)];
    if (feature[e]) {
      int next = -1, count = 0;
      for (int g : vertex_edges[a])
        if (g != e && feature[g]) next = g, ++count;
      return count == 1 ? mesh.vertices[other_end(next, a)] : Vec(2 * pa - pb);
    }
    const bool smooth_vertex = !boundary_vertex[a] && feature_count[a] <= 1;  // a dart is smooth
    if (!smooth_vertex) return 2 * pa - pb;
    if (vertex_edges[a].size() == 4) {
      for (int g : vertex_edges[a]) {
        if (g == e) continue;
        bool shares = false;
        for (int f : edge_faces[g])
          for (int h : edge_faces[e]) shares |= f == h;
        if (!shares) return mesh.vertices[other_end(g, a)];
      }
    }
    Vec mean = Vec::Zero();
    for (int g : vertex_edges[a]) mean += mesh.vertices[other_end(g, a)];
    mean /= static_cast<double>(vertex_edges[a].size());
    return 2 * mean - pb;
  };

  SplitBuilder build(mesh);
  std::vector<Vec> edge_point(ne);
  std::vector<double> edge_param(ne, 0.5);
  std::vector<char> informative(ne, 0);
  for (int e = 0; e < ne; ++e) {
    const auto& ev = mesh.edges[e].vertices;
    const Vec p = four_point_rule(beyond(ev[0], e), mesh.vertices[ev[0]], mesh.vertices[ev[1]], beyond(ev[1], e));
    const Polyline& poly = mesh.edges[e].polyline;
    informative[e] = variant == NulissVariant::Modified && poly.points.size() >= 3;
    if (informative[e]) {
      auto [q, t] = closest_point_on_polyline(poly, p);
      if (t > 1e-9 && t < 1 - 1e-9) {
        auto [first, second] = split_polyline(poly, t);
        edge_point[e] = first.points.back();
        edge_param[e] = t;
        build.split_edge(e, std::move(first), std::move(second));
        continue;
      }
      informative[e] = 0;  // the nearest point is an end: no usable polyline point there
    }
    edge_point[e] = p;
    build.split_edge(e, straight_polyline(mesh.vertices[ev[0]], p), straight_polyline(p, mesh.vertices[ev[1]]));
  }
  // Edge point of the side beyond side k of face f, across its edge (linear extrapolation across
  // a boundary or a sharp edge).
  auto beyond_side = [&](int f, int k) -> Vec {
    const auto& fes = mesh.faces[f].edges;
    const int e = fes[k].edge, opposite = fes[(k + 2) % 4].edge;
    if (!feature[e]) {
      for (int g : edge_faces[e]) {
        if (g == f) continue;
        const auto& ges = mesh.faces[g].edges;
        for (int j = 0; j < 4; ++j)
          if (static_cast<int>(ges[j].edge) == e) return edge_point[ges[(j + 2) % 4].edge];
      }
    }
    return 2 * edge_point[e] - edge_point[opposite];
  };
  for (int f = 0; f < static_cast<int>(mesh.faces.size()); ++f) {
    const auto& fes = mesh.faces[f].edges;
    bool coons = false;
    for (const auto& fe : fes) coons |= static_cast<bool>(informative[fe.edge]);
    Vec fp;
    if (coons) {
      std::array<Polyline, 4> side;
      std::array<double, 4> tau;
      for (int k = 0; k < 4; ++k) {
        const int e = fes[k].edge;
        if (informative[e]) {
          side[k] = mesh.directed_polyline(fes[k]);
          tau[k] = fes[k].reversed ? 1 - edge_param[e] : edge_param[e];
        } else {
          side[k] = Polyline{
              {mesh.vertices[mesh.start_vertex(fes[k])], edge_point[e], mesh.vertices[mesh.end_vertex(fes[k])]},
              {0.0, 0.5, 1.0}};
          tau[k] = 0.5;
        }
      }
      const CoonsPatch patch(side[0], side[1], reversed_polyline(side[2]), reversed_polyline(side[3]));
      fp = patch.evaluate(0.5 * (tau[0] + 1 - tau[2]), 0.5 * (tau[1] + 1 - tau[3]));
    } else {
      const Vec u =
          four_point_rule(beyond_side(f, 3), edge_point[fes[3].edge], edge_point[fes[1].edge], beyond_side(f, 1));
      const Vec v =
          four_point_rule(beyond_side(f, 0), edge_point[fes[0].edge], edge_point[fes[2].edge], beyond_side(f, 2));
      fp = 0.5 * (u + v);
    }
    build.fan(f, fp);
  }
  return std::move(build.out);
}

RefinedMesh generalized_split(const RefinedMesh& mesh) {
  SplitBuilder build(mesh);
  for (int e = 0; e < static_cast<int>(mesh.edges.size()); ++e) {
    auto [first, second] = split_polyline(mesh.edges[e].polyline, 0.5);
    build.split_edge(e, std::move(first), std::move(second));
  }
  for (int f = 0; f < static_cast<int>(mesh.faces.size()); ++f) {
    if (mesh.faces[f].edges.size() < 2)
      throw std::invalid_argument("generalized split: face " + std::to_string(f) + " has fewer than two edges");
    // Centroid of the boundary loop with every edge weighted alike: 8 points at equal parameter
    // steps per edge (a dense curve does not pull the centre towards itself).
    Vec sum = Vec::Zero();
    std::size_t count = 0;
    for (const auto& fe : mesh.faces[f].edges) {
      const Polyline p = mesh.directed_polyline(fe);
      for (int k = 0; k < 8; ++k) sum += p.evaluate(k / 8.0), ++count;
    }
    build.fan(f, sum / static_cast<double>(std::max<std::size_t>(count, 1)));
  }
  return std::move(build.out);
}

}  // namespace fires::geometry
