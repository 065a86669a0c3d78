#include "fires/geometry/reconstruction/refined_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>

#include "fires/geometry/mesh_io.hpp"
#include "fires/geometry/reconstruction/sharpness.hpp"

namespace fires::geometry {

int RefinedMesh::start_vertex(const FaceEdge& fe) const {
  const auto& e = edges.at(fe.edge);
  return fe.reversed ? e.vertices[1] : e.vertices[0];
}

int RefinedMesh::end_vertex(const FaceEdge& fe) const {
  const auto& e = edges.at(fe.edge);
  return fe.reversed ? e.vertices[0] : e.vertices[1];
}

std::vector<int> RefinedMesh::face_vertices(int f) const {
  std::vector<int> out;
  for (const auto& fe : faces.at(f).edges) out.push_back(start_vertex(fe));
  return out;
}

Polyline RefinedMesh::directed_polyline(const FaceEdge& fe) const {
  const Polyline& p = edges.at(fe.edge).polyline;
  return fe.reversed ? reversed_polyline(p) : p;
}

int RefinedMesh::add_vertex(const Eigen::Vector3d& p) {
  vertices.push_back(p);
  return static_cast<int>(vertices.size()) - 1;
}

int RefinedMesh::add_edge(int a, int b, Polyline polyline, float sharpness, bool drawn, bool original) {
  if (polyline.points.size() < 2 || polyline.params.size() != polyline.points.size())
    throw std::invalid_argument("RefinedMesh::add_edge: a polyline needs two points or more and one parameter each");
  polyline.points.front() = vertices.at(a);
  polyline.points.back() = vertices.at(b);
  edges.push_back({{a, b}, std::move(polyline), sharpness, drawn, original});
  return static_cast<int>(edges.size()) - 1;
}

std::vector<std::vector<int>> RefinedMesh::edge_faces() const {
  std::vector<std::vector<int>> out(edges.size());
  for (std::size_t f = 0; f < faces.size(); ++f)
    for (const auto& fe : faces[f].edges) out.at(fe.edge).push_back(static_cast<int>(f));
  return out;
}

RefinedMesh refined_mesh_from_network(const PolylineMesh& network) {
  const PolylineMeshValidation v = network.validate();
  if (!v.ok) throw MeshInputError("the curve network is invalid: " + v.message);
  if (network.n_faces() == 0)
    throw MeshInputError("the curve network has no face: close a loop of curves before reconstructing a surface.");
  RefinedMesh m;
  m.vertices.reserve(network.n_vertices());
  for (const auto& vtx : network.vertices()) m.vertices.push_back(vtx.position);
  m.edges.reserve(network.n_edges());
  for (std::size_t e = 0; e < network.n_edges(); ++e) {
    const auto& edge = network.edge(static_cast<EdgeIndex>(e));
    const CurveInfo info = network.has_curve(edge.curve) ? network.curve(edge.curve) : CurveInfo{};
    m.add_edge(static_cast<int>(edge.vertices[0]), static_cast<int>(edge.vertices[1]),
               network.edge_polyline(static_cast<EdgeIndex>(e)), std::clamp(info.sharpness, 0.0f, 1.0f),
               info.kind == CurveKind::kDrawn, true);
  }
  for (const auto& face : network.faces()) m.faces.push_back({face.edges});
  return m;
}

ControlMesh to_control_mesh(const RefinedMesh& mesh) {
  ControlMesh out;
  out.points.reserve(mesh.vertices.size());
  for (const auto& p : mesh.vertices) out.points.emplace_back(p.x(), p.y(), p.z());
  std::set<std::pair<int, int>> seen;
  for (const auto& e : mesh.edges)
    if (!seen.insert(std::minmax(e.vertices[0], e.vertices[1])).second)
      throw std::invalid_argument("to_control_mesh: two edges join the same pair of vertices");
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    const auto loop = mesh.face_vertices(static_cast<int>(f));
    if (loop.size() < 3) throw std::invalid_argument("to_control_mesh: a face has fewer than three corners");
    out.add_face(std::span<const int>(loop.data(), loop.size()));
  }
  for (const auto& e : mesh.edges)
    if (e.sharpness > 0) out.creases.push_back({e.vertices[0], e.vertices[1], opensubdiv_sharpness(e.sharpness)});
  return out;
}

Polyline reversed_polyline(const Polyline& p) {
  Polyline r;
  r.points.assign(p.points.rbegin(), p.points.rend());
  r.params.resize(p.params.size());
  for (std::size_t i = 0; i < p.params.size(); ++i) r.params[i] = 1.0 - p.params[p.params.size() - 1 - i];
  if (!r.params.empty()) r.params.front() = 0.0, r.params.back() = 1.0;
  return r;
}

std::pair<Polyline, Polyline> split_polyline(const Polyline& p, double t) {
  if (p.points.size() < 2 || p.params.size() != p.points.size())
    throw std::invalid_argument("split_polyline: a polyline needs two points or more and one parameter each");
  if (!(t > 0 && t < 1)) throw std::invalid_argument("split_polyline: the split parameter must be inside (0, 1)");
  Polyline a, b;
  const Eigen::Vector3d mid = p.evaluate(t);
  for (std::size_t j = 0; j < p.points.size(); ++j) {
    if (p.params[j] < t - 1e-12) {
      a.points.push_back(p.points[j]);
      a.params.push_back(p.params[j] / t);
    }
  }
  a.points.push_back(mid);
  a.params.push_back(1.0);
  b.points.push_back(mid);
  b.params.push_back(0.0);
  for (std::size_t j = 0; j < p.points.size(); ++j) {
    if (p.params[j] > t + 1e-12) {
      b.points.push_back(p.points[j]);
      b.params.push_back((p.params[j] - t) / (1 - t));
    }
  }
  b.params.back() = 1.0;
  return {std::move(a), std::move(b)};
}

Polyline straight_polyline(const Eigen::Vector3d& a, const Eigen::Vector3d& b, int points) {
  points = std::max(points, 2);
  Polyline p;
  for (int k = 0; k < points; ++k) {
    const double t = static_cast<double>(k) / (points - 1);
    p.points.push_back((1 - t) * a + t * b);
    p.params.push_back(t);
  }
  return p;
}

std::pair<Eigen::Vector3d, double> closest_point_on_polyline(const Polyline& p, const Eigen::Vector3d& q) {
  double best = std::numeric_limits<double>::infinity(), best_t = 0;
  Eigen::Vector3d best_point = p.points.front();
  for (std::size_t j = 0; j + 1 < p.points.size(); ++j) {
    const Eigen::Vector3d d = p.points[j + 1] - p.points[j];
    const double len2 = d.squaredNorm();
    const double s = len2 > 0 ? std::clamp((q - p.points[j]).dot(d) / len2, 0.0, 1.0) : 0.0;
    const Eigen::Vector3d c = p.points[j] + s * d;
    const double dist = (c - q).squaredNorm();
    if (dist < best) {
      best = dist;
      best_point = c;
      best_t = p.params[j] + s * (p.params[j + 1] - p.params[j]);
    }
  }
  return {best_point, best_t};
}

}  // namespace fires::geometry
