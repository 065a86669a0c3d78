#include "fires/geometry/reconstruction/triquadrification.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "fires/geometry/coons_patch.hpp"

namespace fires::geometry {

Eigen::Vector3d least_squares_plane_normal(const std::vector<Eigen::Vector3d>& points) {
  if (points.size() < 3) return Eigen::Vector3d::UnitZ();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : points) cov += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  return eig.eigenvectors().col(0).normalized();
}

namespace {

// One entry of the polygon being split: the edge leaving vertex `k` (a position in the original
// face's vertex loop) towards the next entry's vertex.
struct Side {
  int k;
  FaceEdge edge;
};

}  // namespace

RefinedMesh triquadrify(const PolylineMesh& network, const TriquadrificationOptions& options,
                        TriquadrificationReport* report) {
  RefinedMesh out = refined_mesh_from_network(network);
  TriquadrificationReport r;
  std::vector<RefinedFace> faces;
  faces.reserve(out.faces.size());
  for (std::size_t f = 0; f < out.faces.size(); ++f) {
    const RefinedFace& face = out.faces[f];
    const int n = static_cast<int>(face.edges.size());
    if (n <= 4) {
      faces.push_back(face);
      continue;
    }
    ++r.split_faces;
    const QuadFace qf = quad_face(network, static_cast<FaceIndex>(f), options.tangent_fraction);
    const std::vector<int> verts = out.face_vertices(static_cast<int>(f));
    // Sides of Q′ each face vertex lies on (corners lie on two).
    std::vector<unsigned> on_side(n, 0);
    for (int s = 0; s < 4; ++s) {
      const int from = static_cast<int>(qf.corners[s]), to = static_cast<int>(qf.corners[(s + 1) % 4]);
      for (int k = from;; k = (k + 1) % n) {
        on_side[k] |= 1u << s;
        if (k == to) break;
      }
    }
    const Eigen::Vector3d face_normal =
        least_squares_plane_normal(network.face_boundary_points(static_cast<FaceIndex>(f)));
    std::size_t total_points = 0;
    for (const auto& fe : face.edges) total_points += out.edges[fe.edge].polyline.points.size();
    const int samples = std::max<int>(3, static_cast<int>(std::lround(double(total_points) / n)));
    std::vector<Side> poly;
    for (int k = 0; k < n; ++k) poly.push_back({k, face.edges[k]});
    auto side_points = [&](const Side& s) { return out.directed_polyline(s.edge).points; };
    while (poly.size() >= 5) {
      const int m = static_cast<int>(poly.size());
      int best = -1, best_any = -1;
      double best_cos = -1, best_any_cos = -1;
      for (int i = 0; i < m; ++i) {
        const Side& a = poly[i];
        const Side& d = poly[(i + 3) % m];
        std::vector<Eigen::Vector3d> pts;
        for (int j = 0; j < 3; ++j) {
          const auto p = side_points(poly[(i + j) % m]);
          pts.insert(pts.end(), p.begin(), p.end() - 1);
        }
        pts.push_back(out.vertices[verts[d.k]]);  // the new edge's chord closes the loop
        const double c = std::abs(least_squares_plane_normal(pts).dot(face_normal));
        if (c > best_any_cos) best_any_cos = c, best_any = i;
        if ((on_side[a.k] & on_side[d.k]) == 0 && c > best_cos) best_cos = c, best = i;
      }
      if (best < 0) best = best_any;
      const int i = best;
      const Side a = poly[i], d = poly[(i + 3) % m];
      const int va = verts[a.k], vd = verts[d.k];
      Polyline cut;
      if (options.polylines == NewPolylines::Coons) {
        const auto pts = qf.patch.sample_segment(qf.vertex_params[d.k], qf.vertex_params[a.k], samples);
        cut = make_polyline(pts);
      } else {
        cut = straight_polyline(out.vertices[vd], out.vertices[va], samples);
      }
      const int e = out.add_edge(vd, va, std::move(cut), 0.0f, false, false);
      ++r.new_edges;
      RefinedFace quad;
      for (int j = 0; j < 3; ++j) quad.edges.push_back(poly[(i + j) % m].edge);
      quad.edges.push_back({static_cast<EdgeIndex>(e), false});
      faces.push_back(quad);
      ++r.quads;
      // The rest: the new edge walked from v_i to v_{i+3}, then the sides after v_{i+3}.
      std::vector<Side> rest;
      rest.push_back({a.k, {static_cast<EdgeIndex>(e), true}});
      for (int j = 3; j < m; ++j) rest.push_back(poly[(i + j) % m]);
      poly.swap(rest);
    }
    RefinedFace last;
    for (const auto& s : poly) last.edges.push_back(s.edge);
    (poly.size() == 4 ? r.quads : r.triangles)++;
    faces.push_back(last);
  }
  out.faces.swap(faces);
  if (report) *report = r;
  return out;
}

}  // namespace fires::geometry
