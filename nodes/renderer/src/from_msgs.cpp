#include "fires/renderer/from_msgs.hpp"

namespace fires::renderer {
namespace {
Eigen::Vector3d v3(const msgs::Vec3& v) { return {v.x(), v.y(), v.z()}; }
}  // namespace

CameraImage camera_image(const msgs::CameraFrame& f, const msgs::BlobList* blobs) {
  CameraImage im;
  im.camera = f.camera_id() ? f.camera_id()->str() : "left";
  const bool wide = f.format() == msgs::PixelFormat::Gray16;
  const std::size_t bpp = wide ? 2 : 1, stride = f.stride() != 0 ? f.stride() : f.width() * bpp;
  if (!f.data() || f.width() == 0 || f.height() == 0 || stride < f.width() * bpp ||
      f.data()->size() < stride * (f.height() - 1) + f.width() * bpp)
    return im;
  im.width = static_cast<int>(f.width());
  im.height = static_cast<int>(f.height());
  im.gray.resize(static_cast<std::size_t>(im.width) * im.height);
  const std::uint8_t* d = f.data()->data();
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      const std::uint8_t* p = d + y * stride + x * bpp;
      im.gray[static_cast<std::size_t>(y) * im.width + x] = wide ? p[1] : p[0];  // little-endian high byte
    }
  if (blobs && blobs->blobs())
    for (const auto* b : *blobs->blobs()) im.blobs.emplace_back(b->centroid().x(), b->centroid().y());
  return im;
}

std::vector<Eigen::Vector3d> led_points(const msgs::LedPoints3D& points) {
  std::vector<Eigen::Vector3d> out;
  if (points.points())
    for (const auto* p : *points.points()) out.push_back(v3(p->position()));
  return out;
}

std::vector<Eigen::Vector3d> stroke_points(const msgs::Stroke& stroke) {
  std::vector<Eigen::Vector3d> out;
  if (stroke.points())
    for (const auto* p : *stroke.points()) out.push_back(v3(*p));
  return out;
}

Curve curve(const msgs::SmoothedCurve& c) {
  Curve out;
  out.id = c.stroke_id();
  out.sharp = c.sharp();
  if (c.points())
    for (const auto* p : *c.points()) out.points.push_back(v3(*p));
  return out;
}

Network network(const msgs::PolylineMesh& mesh) {
  Network out;
  out.revision = mesh.revision();
  if (!mesh.vertices() || !mesh.curves()) return out;
  const auto& verts = *mesh.vertices();
  for (const auto* c : *mesh.curves()) {
    Curve k;
    k.id = c->id();
    k.sharp = c->sharp();
    k.closed = c->closed();
    if (c->vertices())
      for (const std::uint32_t i : *c->vertices())
        if (i < verts.size()) k.points.push_back(v3(*verts.Get(i)));
    out.curves.push_back(std::move(k));
  }
  return out;
}

Surface surface(const msgs::SurfaceMesh& mesh) {
  Surface out;
  out.revision = mesh.revision();
  if (mesh.vertices())
    for (const auto* v : *mesh.vertices()) out.vertices.push_back(v3(*v));
  if (mesh.triangles()) {
    const auto& t = *mesh.triangles();
    for (std::size_t i = 0; i + 2 < t.size(); i += 3)
      if (t[i] < out.vertices.size() && t[i + 1] < out.vertices.size() && t[i + 2] < out.vertices.size())
        out.triangles.insert(out.triangles.end(), {t[i], t[i + 1], t[i + 2]});
  }
  if (mesh.quality() && mesh.quality()->size() == out.vertices.size())
    out.quality.assign(mesh.quality()->begin(), mesh.quality()->end());
  return out;
}

std::string tool_name(msgs::Tool tool) {
  const char* name = msgs::EnumNameTool(tool);
  return name && *name ? name : "tool " + std::to_string(static_cast<int>(tool));
}

std::string diagnostic_line(const msgs::Diagnostic& d) {
  std::string s = msgs::EnumNameSeverity(d.severity());
  if (d.code()) s.append(" ").append(d.code()->str());
  if (d.text()) s.append(": ").append(d.text()->str());
  return s;
}

}  // namespace fires::renderer
