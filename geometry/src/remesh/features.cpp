#include "fires/geometry/remesh/features.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <stdexcept>

namespace fires::geometry {
namespace {

constexpr double kPi = 3.14159265358979323846;

Vec3 face_normal_unnormalized(const TriMesh& mesh, TriMesh::FaceHandle f) {
  auto h = mesh.halfedge_handle(f);
  const Vec3& a = mesh.point(mesh.from_vertex_handle(h));
  const Vec3& b = mesh.point(mesh.to_vertex_handle(h));
  const Vec3& c = mesh.point(mesh.to_vertex_handle(mesh.next_halfedge_handle(h)));
  return OpenMesh::cross(b - a, c - a);
}

double angle_between(const Vec3& u, const Vec3& v) {
  const double nu = u.norm(), nv = v.norm();
  if (!(nu > 0) || !(nv > 0)) return 0;
  return std::acos(std::clamp(OpenMesh::dot(u, v) / (nu * nv), -1.0, 1.0));
}

// Douglas–Peucker on points[first..last] of a chain: marks kept interior points.
void douglas_peucker(const std::vector<Vec3>& p, int first, int last, double tol, std::vector<char>& keep) {
  if (last <= first + 1) return;
  const Vec3 a = p[first], d = p[last] - a;
  const double l2 = d.sqrnorm();
  double worst = -1;
  int at = -1;
  for (int i = first + 1; i < last; ++i) {
    const Vec3 q = p[i] - a;
    const double u = l2 > 0 ? std::clamp(OpenMesh::dot(q, d) / l2, 0.0, 1.0) : 0.0;
    const double dist = (q - u * d).norm();
    if (dist > worst) worst = dist, at = i;
  }
  if (worst <= tol) return;
  keep[at] = 1;
  douglas_peucker(p, first, at, tol, keep);
  douglas_peucker(p, at, last, tol, keep);
}

}  // namespace

std::vector<double> dihedral_angles(const TriMesh& mesh) {
  std::vector<double> out(mesh.n_edges(), 0.0);
  for (const auto e : mesh.edges()) {
    if (mesh.is_boundary(e)) continue;
    const auto h0 = mesh.halfedge_handle(e, 0), h1 = mesh.halfedge_handle(e, 1);
    out[e.idx()] = angle_between(face_normal_unnormalized(mesh, mesh.face_handle(h0)),
                                 face_normal_unnormalized(mesh, mesh.face_handle(h1)));
  }
  return out;
}

MeshFeatures detect_features(const TriMesh& mesh, const FeatureOptions& o) {
  if (!(o.angle_deg > 0 && o.angle_deg < 180))
    throw std::invalid_argument("feature angle must be between 0 and 180 degrees");
  if (!std::isfinite(o.tolerance)) throw std::invalid_argument("the feature tolerance must be a finite number");
  if (o.min_edges < 1) throw std::invalid_argument("the smallest feature must have at least one edge");
  const double threshold = o.angle_deg * kPi / 180.0;
  MeshFeatures f;
  f.edge.assign(mesh.n_edges(), 0);
  f.role.assign(mesh.n_vertices(), FeatureRole::Free);
  const std::vector<double> dihedral = dihedral_angles(mesh);
  // Sharp edges grouped by shared vertices (union–find); small groups are noise.
  std::vector<int> parent(mesh.n_vertices());
  for (std::size_t i = 0; i < parent.size(); ++i) parent[i] = static_cast<int>(i);
  auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  auto sharp = [&](TriMesh::EdgeHandle e) { return !mesh.is_boundary(e) && dihedral[e.idx()] > threshold; };
  for (const auto e : mesh.edges()) {
    if (!sharp(e)) continue;
    const auto h = mesh.halfedge_handle(e, 0);
    parent[find(mesh.from_vertex_handle(h).idx())] = find(mesh.to_vertex_handle(h).idx());
  }
  std::vector<int> group_edges(mesh.n_vertices(), 0), group_corners(mesh.n_vertices(), 0);
  std::vector<std::vector<TriMesh::VertexHandle>> sharp_nbrs(mesh.n_vertices());
  for (const auto e : mesh.edges()) {
    if (!sharp(e)) continue;
    const auto h = mesh.halfedge_handle(e, 0);
    const auto a = mesh.from_vertex_handle(h), b = mesh.to_vertex_handle(h);
    ++group_edges[find(a.idx())];
    sharp_nbrs[a.idx()].push_back(b);
    sharp_nbrs[b.idx()].push_back(a);
  }
  // Ends and sharp turns of the sharp-edge graph alone (branch points are not counted: a cube's
  // corners are branches).
  auto turns_sharply = [&](TriMesh::VertexHandle v, TriMesh::VertexHandle a, TriMesh::VertexHandle b) {
    return angle_between(mesh.point(v) - mesh.point(a), mesh.point(b) - mesh.point(v)) > threshold;
  };
  for (const auto v : mesh.vertices()) {
    const auto& nb = sharp_nbrs[v.idx()];
    if (nb.empty()) continue;
    if (nb.size() == 1 || (nb.size() == 2 && turns_sharply(v, nb[0], nb[1]))) ++group_corners[find(v.idx())];
  }
  // A group is a feature if it is long enough and has no more than one end or sharp turn per ten
  // edges (scan noise gives short, zigzagging groups).
  auto kept = [&](int vertex) {
    const int g = find(vertex);
    return group_edges[g] >= o.min_edges && 10 * group_corners[g] <= group_edges[g];
  };
  std::vector<int> degree(mesh.n_vertices(), 0);
  for (const auto e : mesh.edges()) {
    const bool boundary = mesh.is_boundary(e);
    if (!boundary && !sharp(e)) continue;
    if (!boundary && !kept(mesh.from_vertex_handle(mesh.halfedge_handle(e, 0)).idx())) continue;
    f.edge[e.idx()] = 1;
    ++(boundary ? f.boundary_edges : f.sharp_edges);
    const auto h = mesh.halfedge_handle(e, 0);
    ++degree[mesh.from_vertex_handle(h).idx()];
    ++degree[mesh.to_vertex_handle(h).idx()];
  }
  // The feature edges at each vertex (at most a few).
  auto feature_neighbours = [&](TriMesh::VertexHandle v) {
    std::vector<TriMesh::HalfedgeHandle> out;
    for (const auto h : mesh.voh_range(v))
      if (f.edge[mesh.edge_handle(h).idx()]) out.push_back(h);
    return out;
  };
  for (const auto v : mesh.vertices()) {
    const int d = degree[v.idx()];
    if (d == 0) continue;
    bool corner = d != 2;
    if (!corner) {
      const auto hs = feature_neighbours(v);
      const Vec3 in = mesh.point(v) - mesh.point(mesh.to_vertex_handle(hs[0]));
      const Vec3 out = mesh.point(mesh.to_vertex_handle(hs[1])) - mesh.point(v);
      corner = angle_between(in, out) > threshold;
    }
    f.role[v.idx()] = corner ? FeatureRole::Corner : FeatureRole::Slide;
    if (corner) ++f.corners;
  }
  // Walk the polylines: from every corner along each feature edge, then the corner-free loops.
  std::vector<char> used(mesh.n_edges(), 0);
  auto walk = [&](TriMesh::HalfedgeHandle h) {
    std::vector<int> chain{mesh.from_vertex_handle(h).idx()};
    while (true) {
      used[mesh.edge_handle(h).idx()] = 1;
      const auto v = mesh.to_vertex_handle(h);
      chain.push_back(v.idx());
      if (f.role[v.idx()] == FeatureRole::Corner) break;
      TriMesh::HalfedgeHandle next;
      for (const auto g : feature_neighbours(v))
        if (!used[mesh.edge_handle(g).idx()]) next = g;
      if (!next.is_valid()) break;  // closed loop back at its start
      h = next;
    }
    return chain;
  };
  for (const auto v : mesh.vertices()) {
    if (f.role[v.idx()] != FeatureRole::Corner) continue;
    for (const auto h : feature_neighbours(v))
      if (!used[mesh.edge_handle(h).idx()]) f.polylines.push_back(walk(h));
  }
  for (const auto e : mesh.edges()) {
    if (!f.edge[e.idx()] || used[e.idx()]) continue;
    const auto h = mesh.halfedge_handle(e, 0);
    f.polylines.push_back(walk(h));
  }
  // Pin the Douglas–Peucker vertices of every polyline (a loop is split at its start and at the
  // vertex farthest from it, both pinned).
  for (const auto& chain : f.polylines) {
    if (o.tolerance < 0) break;
    std::vector<Vec3> p;
    p.reserve(chain.size());
    for (int i : chain) p.push_back(mesh.point(TriMesh::VertexHandle(i)));
    std::vector<char> keep(chain.size(), 0);
    keep.front() = keep.back() = 1;
    const bool loop = chain.front() == chain.back();
    if (loop) {
      int far = 0;
      for (int i = 1; i + 1 < static_cast<int>(chain.size()); ++i)
        if ((p[i] - p[0]).sqrnorm() > (p[far] - p[0]).sqrnorm()) far = i;
      keep[far] = 1;
      douglas_peucker(p, 0, far, o.tolerance, keep);
      douglas_peucker(p, far, static_cast<int>(chain.size()) - 1, o.tolerance, keep);
    } else {
      douglas_peucker(p, 0, static_cast<int>(chain.size()) - 1, o.tolerance, keep);
    }
    for (std::size_t i = 0; i < chain.size(); ++i)
      if (keep[i] && f.role[chain[i]] == FeatureRole::Slide) f.role[chain[i]] = FeatureRole::Pinned;
  }
  for (const auto r : f.role) f.pinned += r == FeatureRole::Pinned;
  return f;
}

std::vector<FeatureSector> narrow_feature_sectors(const TriMesh& mesh, const MeshFeatures& features, double max_angle) {
  std::vector<FeatureSector> out;
  for (const auto v : mesh.vertices()) {
    int count = 0;
    TriMesh::HalfedgeHandle start;
    for (const auto h : mesh.voh_range(v))
      if (features.edge[mesh.edge_handle(h).idx()]) ++count, start = h;
    if (count < 2) continue;
    // Turn around v from a feature edge, summing face angles until the next feature edge.
    // The outgoing halfedges are visited by h → prev(h).opposite (counter-clockwise order of
    // faces on the left of h); a boundary halfedge has no face and ends a sector.
    auto h = start;
    double sector = 0;
    std::vector<int> faces;
    for (int guard = 0; guard < 4096; ++guard) {
      if (!mesh.is_boundary(h)) {
        faces.push_back(mesh.face_handle(h).idx());
        const auto next = mesh.next_halfedge_handle(h);
        const Vec3 a = mesh.point(mesh.to_vertex_handle(h)) - mesh.point(v);
        const Vec3 b = mesh.point(mesh.to_vertex_handle(next)) - mesh.point(v);
        sector += angle_between(a, b);
      }
      h = mesh.opposite_halfedge_handle(mesh.prev_halfedge_handle(h));
      if (features.edge[mesh.edge_handle(h).idx()]) {
        if (sector > 0 && sector < max_angle) out.push_back({v.idx(), sector, faces});
        sector = 0;
        faces.clear();
      }
      if (h == start) break;
    }
  }
  return out;
}

}  // namespace fires::geometry
