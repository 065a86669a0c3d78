// SurfaceMesh message <-> reconstructed surface (see the header).
#include "fires/mesh_codec/surface_mesh_codec.hpp"

#include <cmath>
#include <stdexcept>

namespace fires::mesh_codec {

namespace g = fires::geometry;

msgs::SurfaceMeshT to_message(const Surface& s) {
  const g::ControlMesh& m = s.mesh;
  if (!s.mean_curvature.empty() && s.mean_curvature.size() != m.points.size())
    throw std::invalid_argument("SurfaceMesh message: one mean curvature per vertex is needed");
  msgs::SurfaceMeshT out;
  out.revision = s.revision;
  out.source_revision = s.source_revision;
  out.method = s.method;
  out.subdivision = s.subdivision;
  out.vertices.reserve(m.points.size());
  for (const auto& p : m.points) out.vertices.emplace_back(p[0], p[1], p[2]);
  std::vector<g::Vec3> normal(m.points.size(), g::Vec3(0, 0, 0));
  const bool quads = m.all_quads();
  for (int f = 0; f < m.num_faces(); ++f) {
    const auto loop = m.face(f);
    g::Vec3 area(0, 0, 0);
    for (std::size_t k = 1; k + 1 < loop.size(); ++k) {
      out.triangles.insert(out.triangles.end(),
                           {static_cast<std::uint32_t>(loop[0]), static_cast<std::uint32_t>(loop[k]),
                            static_cast<std::uint32_t>(loop[k + 1])});
      area += cross(m.points[loop[k]] - m.points[loop[0]], m.points[loop[k + 1]] - m.points[loop[0]]);
    }
    for (int v : loop) normal[v] += area;
    if (quads)
      for (int v : loop) out.quads.push_back(static_cast<std::uint32_t>(v));
  }
  for (const auto& n : normal) {
    const double len = n.norm();
    out.normals.push_back(len > 0 && std::isfinite(len) ? msgs::Vec3(n[0] / len, n[1] / len, n[2] / len)
                                                        : msgs::Vec3(0, 0, 1));
  }
  for (double h : s.mean_curvature) out.quality.push_back(static_cast<float>(h));
  for (const auto& c : m.creases)
    if (c.sharpness > 0)
      out.sharp_edges.insert(out.sharp_edges.end(), {static_cast<std::uint32_t>(c.a), static_cast<std::uint32_t>(c.b)});
  return out;
}

flatbuffers::Offset<msgs::SurfaceMesh> build_message(flatbuffers::FlatBufferBuilder& builder, const Surface& surface) {
  const msgs::SurfaceMeshT obj = to_message(surface);
  return msgs::SurfaceMesh::Pack(builder, &obj);
}

Surface surface_from_message(const msgs::SurfaceMeshT& msg) {
  Surface s;
  s.revision = msg.revision;
  s.source_revision = msg.source_revision;
  s.method = msg.method;
  s.subdivision = msg.subdivision;
  const std::size_t n = msg.vertices.size();
  for (const auto& p : msg.vertices) s.mesh.points.emplace_back(p.x(), p.y(), p.z());
  auto check = [&](std::uint32_t v, const char* what) {
    if (v >= n)
      throw CodecError(std::string("SurfaceMesh message: ") + what + " index " + std::to_string(v) +
                       " is out of range (" + std::to_string(n) + " vertices).");
    return static_cast<int>(v);
  };
  if (!msg.quads.empty()) {
    if (msg.quads.size() % 4) throw CodecError("SurfaceMesh message: the quad list is not a multiple of 4 indices.");
    for (std::size_t k = 0; k < msg.quads.size(); k += 4)
      s.mesh.add_face({check(msg.quads[k], "quad"), check(msg.quads[k + 1], "quad"), check(msg.quads[k + 2], "quad"),
                       check(msg.quads[k + 3], "quad")});
  } else {
    if (msg.triangles.size() % 3)
      throw CodecError("SurfaceMesh message: the triangle list is not a multiple of 3 indices.");
    for (std::size_t k = 0; k < msg.triangles.size(); k += 3)
      s.mesh.add_face({check(msg.triangles[k], "triangle"), check(msg.triangles[k + 1], "triangle"),
                       check(msg.triangles[k + 2], "triangle")});
  }
  if (!msg.quality.empty()) {
    if (msg.quality.size() != n)
      throw CodecError("SurfaceMesh message: quality has " + std::to_string(msg.quality.size()) + " values for " +
                       std::to_string(n) + " vertices.");
    s.mean_curvature.assign(msg.quality.begin(), msg.quality.end());
  }
  if (msg.sharp_edges.size() % 2) throw CodecError("SurfaceMesh message: sharp_edges holds an odd number of indices.");
  for (std::size_t k = 0; k < msg.sharp_edges.size(); k += 2)
    s.mesh.creases.push_back(
        {check(msg.sharp_edges[k], "sharp edge"), check(msg.sharp_edges[k + 1], "sharp edge"), g::kInfinitelySharp});
  return s;
}

Surface surface_from_message(const msgs::SurfaceMesh& message) {
  msgs::SurfaceMeshT obj;
  message.UnPackTo(&obj);
  return surface_from_message(obj);
}

}  // namespace fires::mesh_codec
