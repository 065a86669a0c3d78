// PolylineMesh message <-> polyline mesh (see the header for the layout).
#include "fires/mesh_codec/polyline_mesh_codec.hpp"

#include <cmath>
#include <string>

namespace fires::mesh_codec {

namespace g = fires::geometry;

namespace {

msgs::Vec3 vec(const Eigen::Vector3d& p) { return msgs::Vec3(p.x(), p.y(), p.z()); }
Eigen::Vector3d vec(const msgs::Vec3& p) { return {p.x(), p.y(), p.z()}; }

}  // namespace

msgs::PolylineMeshT to_message(const g::PolylineMesh& mesh, std::uint64_t revision) {
  msgs::PolylineMeshT out;
  out.revision = revision;
  out.next_curve_id = mesh.next_curve_id();
  for (g::VertexIndex v = 0; v < mesh.n_vertices(); ++v) {
    out.vertices.push_back(vec(mesh.vertex(v).position));
    out.network_vertices.push_back(v);
    out.corner_vertices.push_back(mesh.vertex(v).corner);
  }
  for (g::EdgeIndex e = 0; e < mesh.n_edges(); ++e) {
    const auto& ed = mesh.edge(e);
    const auto& pl = mesh.edge_polyline(e);
    const auto& info = mesh.curve(ed.curve);
    auto p = std::make_unique<msgs::PolylineT>();
    p->id = ed.curve;
    p->sharpness = info.sharpness;
    p->sharp = info.sharpness >= 0.5f;
    p->generated = info.kind == g::CurveKind::kGenerated;
    p->closed = false;
    p->params = pl.params;
    p->vertices.push_back(ed.vertices[0]);
    for (std::size_t i = 1; i + 1 < pl.points.size(); ++i) {
      p->vertices.push_back(static_cast<std::uint32_t>(out.vertices.size()));
      out.vertices.push_back(vec(pl.points[i]));
    }
    p->vertices.push_back(ed.vertices[1]);
    out.curves.push_back(std::move(p));
  }
  for (g::FaceIndex f = 0; f < mesh.n_faces(); ++f) {
    auto face = std::make_unique<msgs::PolylineFaceT>();
    for (const auto& fe : mesh.face(f).edges)
      face->curves.push_back(fe.reversed ? -static_cast<int>(fe.edge) - 1 : static_cast<int>(fe.edge));
    out.faces.push_back(std::move(face));
  }
  return out;
}

flatbuffers::Offset<msgs::PolylineMesh> build_message(flatbuffers::FlatBufferBuilder& builder,
                                                      const g::PolylineMesh& mesh, std::uint64_t revision) {
  const msgs::PolylineMeshT obj = to_message(mesh, revision);
  return msgs::PolylineMesh::Pack(builder, &obj);
}

g::PolylineMesh from_message(const msgs::PolylineMeshT& m) {
  const std::size_t np = m.vertices.size();
  for (const auto& p : m.vertices)
    if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z()))
      throw CodecError("PolylineMesh message: a point has a non-finite coordinate.");
  if (!m.corner_vertices.empty() && m.corner_vertices.size() != m.network_vertices.size())
    throw CodecError("PolylineMesh message: corner_vertices has " + std::to_string(m.corner_vertices.size()) +
                     " entries for " + std::to_string(m.network_vertices.size()) + " network vertices.");
  // Point index -> network vertex index.
  std::vector<std::uint32_t> vertex_of(np, g::kNoIndex);
  std::vector<g::PolylineMeshVertex> vertices;
  for (std::size_t v = 0; v < m.network_vertices.size(); ++v) {
    const auto pi = m.network_vertices[v];
    if (pi >= np)
      throw CodecError("PolylineMesh message: network vertex " + std::to_string(v) + " names point " +
                       std::to_string(pi) + " of " + std::to_string(np) + ".");
    if (vertex_of[pi] != g::kNoIndex)
      throw CodecError("PolylineMesh message: point " + std::to_string(pi) + " is listed twice as a network vertex.");
    vertex_of[pi] = static_cast<std::uint32_t>(v);
    g::PolylineMeshVertex vx;
    vx.position = vec(m.vertices[pi]);
    vx.corner = !m.corner_vertices.empty() && m.corner_vertices[v];
    vertices.push_back(std::move(vx));
  }
  std::vector<g::PolylineMeshEdge> edges;
  std::vector<g::Polyline> polylines;
  std::map<g::CurveId, g::CurveInfo> curves;
  for (std::size_t e = 0; e < m.curves.size(); ++e) {
    const auto& c = *m.curves[e];
    const std::string name = "PolylineMesh message: polyline " + std::to_string(e);
    if (c.vertices.size() < 2) throw CodecError(name + " has fewer than two points.");
    if (c.params.size() != c.vertices.size())
      throw CodecError(name + " has " + std::to_string(c.params.size()) + " parameters for " +
                       std::to_string(c.vertices.size()) + " points.");
    if (c.id == 0) throw CodecError(name + " has curve id 0, which is reserved.");
    g::Polyline pl;
    for (auto pi : c.vertices) {
      if (pi >= np) throw CodecError(name + " names point " + std::to_string(pi) + " of " + std::to_string(np) + ".");
      pl.points.push_back(vec(m.vertices[pi]));
    }
    pl.params = c.params;
    const auto a = vertex_of[c.vertices.front()], b = vertex_of[c.vertices.back()];
    if (a == g::kNoIndex || b == g::kNoIndex) throw CodecError(name + " does not start and end at network vertices.");
    g::PolylineMeshEdge ed;
    ed.vertices = {a, b};
    ed.polyline = static_cast<g::PolylineIndex>(polylines.size());
    ed.curve = c.id;
    polylines.push_back(std::move(pl));
    edges.push_back(ed);
    const g::CurveInfo info{c.sharpness, c.generated ? g::CurveKind::kGenerated : g::CurveKind::kDrawn};
    const auto [it, inserted] = curves.emplace(c.id, info);
    if (!inserted && !(it->second == info))
      throw CodecError(name + " belongs to curve " + std::to_string(c.id) +
                       " but disagrees with the curve's other polylines on sharpness or kind.");
  }
  std::vector<g::PolylineMeshFace> faces;
  for (std::size_t f = 0; f < m.faces.size(); ++f) {
    g::PolylineMeshFace face;
    for (int entry : m.faces[f]->curves) {
      const long idx = entry >= 0 ? entry : -static_cast<long>(entry) - 1;
      if (idx >= static_cast<long>(edges.size()))
        throw CodecError("PolylineMesh message: face " + std::to_string(f) + " names polyline " + std::to_string(idx) +
                         " of " + std::to_string(edges.size()) + ".");
      face.edges.push_back(g::FaceEdge{static_cast<g::EdgeIndex>(idx), entry < 0});
    }
    faces.push_back(std::move(face));
  }
  // A writer that leaves next_curve_id out (0) gets the lowest unused id; any other value is kept
  // and checked by validate().
  g::CurveId next = m.next_curve_id;
  if (next == 0) next = curves.empty() ? 1 : curves.rbegin()->first + 1;
  auto mesh = g::PolylineMesh::from_parts(std::move(vertices), std::move(edges), std::move(polylines), std::move(faces),
                                          std::move(curves), next);
  const auto check = mesh.validate();
  if (!check.ok) throw CodecError("PolylineMesh message: " + check.message);
  return mesh;
}

g::PolylineMesh from_message(const msgs::PolylineMesh& message) {
  msgs::PolylineMeshT obj;
  message.UnPackTo(&obj);
  return from_message(obj);
}

}  // namespace fires::mesh_codec
