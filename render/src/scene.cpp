#include "fires/render/scene.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace fires::render {

const char* to_string(ScalarField field) {
  switch (field) {
    case ScalarField::Operator: return "operator";
    case ScalarField::MeanCurvature: return "mean curvature";
    case ScalarField::GaussianCurvature: return "Gaussian curvature";
    case ScalarField::Area: return "vertex area";
  }
  return "?";
}

void MeshData::add_face(std::initializer_list<std::uint32_t> corners) { add_face(corners.begin(), corners.size()); }

void MeshData::add_face(const std::uint32_t* corners, std::size_t n) {
  if (face_offsets.empty()) face_offsets.push_back(0);
  face_indices.insert(face_indices.end(), corners, corners + n);
  face_offsets.push_back(static_cast<std::uint32_t>(face_indices.size()));
}

void MeshData::triangles(std::vector<std::uint32_t>& out, std::vector<std::uint32_t>* polygon_of) const {
  out.clear();
  if (polygon_of) polygon_of->clear();
  const std::size_t faces = face_count();
  out.reserve(3 * faces);
  for (std::size_t f = 0; f < faces; ++f) {
    const std::uint32_t b = face_offsets[f], e = face_offsets[f + 1];
    for (std::uint32_t k = b + 1; k + 1 < e; ++k) {
      out.push_back(face_indices[b]);
      out.push_back(face_indices[k]);
      out.push_back(face_indices[k + 1]);
      if (polygon_of) polygon_of->push_back(static_cast<std::uint32_t>(f));
    }
  }
}

std::vector<std::uint32_t> MeshData::edges() const {
  std::vector<std::uint64_t> keys;
  keys.reserve(face_indices.size());
  const std::size_t faces = face_count();
  for (std::size_t f = 0; f < faces; ++f) {
    const std::uint32_t b = face_offsets[f], e = face_offsets[f + 1];
    for (std::uint32_t k = b; k < e; ++k) {
      std::uint32_t u = face_indices[k], v = face_indices[k + 1 < e ? k + 1 : b];
      if (u > v) std::swap(u, v);
      keys.push_back((static_cast<std::uint64_t>(u) << 32) | v);
    }
  }
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  std::vector<std::uint32_t> out;
  out.reserve(2 * keys.size());
  for (std::uint64_t k : keys) {
    out.push_back(static_cast<std::uint32_t>(k >> 32));
    out.push_back(static_cast<std::uint32_t>(k & 0xffffffffu));
  }
  return out;
}

std::vector<Vec3f> MeshData::computed_normals() const {
  std::vector<Eigen::Vector3d> sum(positions.size(), Eigen::Vector3d::Zero());
  const std::size_t faces = face_count();
  for (std::size_t f = 0; f < faces; ++f) {
    const std::uint32_t b = face_offsets[f], e = face_offsets[f + 1];
    const Eigen::Vector3d p0 = positions[face_indices[b]].cast<double>();
    for (std::uint32_t k = b + 1; k + 1 < e; ++k) {
      const Eigen::Vector3d p1 = positions[face_indices[k]].cast<double>();
      const Eigen::Vector3d p2 = positions[face_indices[k + 1]].cast<double>();
      const Eigen::Vector3d n = (p1 - p0).cross(p2 - p0);  // twice the area times the unit normal
      sum[face_indices[b]] += n;
      sum[face_indices[k]] += n;
      sum[face_indices[k + 1]] += n;
    }
  }
  std::vector<Vec3f> out(positions.size());
  for (std::size_t i = 0; i < sum.size(); ++i) {
    const double n = sum[i].norm();
    out[i] = n > 0 ? Vec3f((sum[i] / n).cast<float>()) : Vec3f::UnitZ();
  }
  return out;
}

Bounds MeshData::bounds() const {
  Bounds b;
  for (const Vec3f& p : positions) b.extend(p.cast<double>());
  return b;
}

namespace {
double tiny_radius(const Bounds& b) { return 1e-3 * std::max(1.0, b.empty() ? 1.0 : b.lo.cwiseAbs().maxCoeff()); }
}  // namespace

Sphere MeshData::bounding_sphere() const {
  const Bounds b = bounds();
  Sphere s{b.center(), 0};
  for (const Vec3f& p : positions)
    if (p.allFinite()) s.radius = std::max(s.radius, (p.cast<double>() - s.center).norm());
  if (!(s.radius > 0)) s.radius = b.empty() ? 1 : tiny_radius(b);
  return s;
}

void MeshData::validate() const {
  const std::size_t n = positions.size();
  for (std::size_t i = 0; i < n; ++i)
    if (!positions[i].allFinite())
      throw std::invalid_argument("mesh vertex " + std::to_string(i) + " has a non-finite position");
  if (face_offsets.empty() || face_offsets.front() != 0 || face_offsets.back() != face_indices.size())
    throw std::invalid_argument("mesh face offsets do not cover the face index list");
  for (std::size_t f = 0; f + 1 < face_offsets.size(); ++f) {
    if (face_offsets[f + 1] < face_offsets[f] + 3)
      throw std::invalid_argument("mesh face " + std::to_string(f) + " has fewer than 3 corners");
  }
  for (std::uint32_t v : face_indices)
    if (v >= n)
      throw std::invalid_argument("a mesh face refers to vertex " + std::to_string(v) + " of " + std::to_string(n));
  if (!normals.empty() && normals.size() != n)
    throw std::invalid_argument("mesh has " + std::to_string(normals.size()) + " normals for " + std::to_string(n) +
                                " vertices");
  if (!vertex_colors.empty() && vertex_colors.size() != n)
    throw std::invalid_argument("mesh has " + std::to_string(vertex_colors.size()) + " colours for " +
                                std::to_string(n) + " vertices");
  for (const auto& [field, values] : fields)
    if (values.size() != n)
      throw std::invalid_argument(std::string("mesh field '") + to_string(field) + "' has " +
                                  std::to_string(values.size()) + " values for " + std::to_string(n) + " vertices");
  if (!boundary.empty() && boundary.size() != n)
    throw std::invalid_argument("mesh has " + std::to_string(boundary.size()) + " boundary flags for " +
                                std::to_string(n) + " vertices");
}

namespace {
bool is_curvature(ScalarField f) { return f == ScalarField::MeanCurvature || f == ScalarField::GaussianCurvature; }

// The finite values of `values` at vertices that are not boundary vertices.
std::vector<float> interior_values(const MeshData& m, const std::vector<float>& values) {
  std::vector<float> out;
  for (std::size_t i = 0; i < values.size(); ++i)
    if (!m.boundary[i] && std::isfinite(values[i])) out.push_back(values[i]);
  return out;
}

bool flags_apply(const MeshData& m, ScalarField f, std::size_t n) {
  return is_curvature(f) && m.boundary.size() == n && n > 0;
}
}  // namespace

std::vector<float> shown_values(const MeshData& m, ScalarField field) {
  const auto it = m.fields.find(field);
  if (it == m.fields.end()) return {};
  std::vector<float> shown = it->second;
  const std::size_t n = shown.size();
  if (!flags_apply(m, field, n)) return shown;
  std::vector<float> interior = interior_values(m, it->second);
  if (interior.empty()) return shown;
  std::nth_element(interior.begin(), interior.begin() + interior.size() / 2, interior.end());
  const float median = interior[interior.size() / 2];
  std::vector<double> sum(n, 0.0);
  std::vector<int> count(n, 0);
  const std::vector<std::uint32_t> e = m.edges();
  for (std::size_t k = 0; k + 1 < e.size(); k += 2)
    for (const auto& [a, b] : {std::pair{e[k], e[k + 1]}, std::pair{e[k + 1], e[k]}})
      if (m.boundary[a] && !m.boundary[b] && std::isfinite(it->second[b])) {
        sum[a] += it->second[b];
        ++count[a];
      }
  for (std::size_t i = 0; i < n; ++i)
    if (m.boundary[i]) shown[i] = count[i] ? static_cast<float>(sum[i] / count[i]) : median;
  return shown;
}

std::optional<ScalarRange> automatic_range(const MeshData& m, ScalarField field, const RangeRule& rule) {
  const auto it = m.fields.find(field);
  if (it == m.fields.end()) return std::nullopt;
  RangeRule r = rule;
  if (is_curvature(field) && !m.positions.empty()) {
    const double radius = std::max(m.bounding_sphere().radius, 1e-12);
    r.negligible =
        std::max(r.negligible, field == ScalarField::MeanCurvature ? 1e-6 / radius : 1e-6 / (radius * radius));
  }
  if (flags_apply(m, field, it->second.size())) {
    const std::vector<float> interior = interior_values(m, it->second);
    if (!interior.empty()) return robust_range(interior, r);
  }
  return robust_range(it->second, r);
}

// --- Scene ---------------------------------------------------------------------------------

void Scene::set_mesh(const std::string& name, std::shared_ptr<const MeshData> mesh) {
  auto& item = meshes_[name];
  item.data = std::move(mesh);
  item.revision = next();
}

void Scene::set_mesh_color(const std::string& name, Color color) {
  auto it = meshes_.find(name);
  if (it == meshes_.end()) return;
  it->second.color = color;
  next();
}

void Scene::set_polylines(const std::string& name, std::shared_ptr<const PolylineSet> lines) {
  auto& item = polylines_[name];
  item.data = std::move(lines);
  item.revision = next();
}

void Scene::append_polyline(const std::string& name, Polyline line) {
  auto& item = polylines_[name];
  auto copy = item.data ? std::make_shared<PolylineSet>(*item.data) : std::make_shared<PolylineSet>();
  copy->lines.push_back(std::move(line));
  item.data = std::move(copy);
  item.revision = next();
}

void Scene::append_polylines(const std::string& name, std::vector<Polyline> lines) {
  if (lines.empty()) return;
  auto& item = polylines_[name];
  auto copy = item.data ? std::make_shared<PolylineSet>(*item.data) : std::make_shared<PolylineSet>();
  for (Polyline& l : lines) copy->lines.push_back(std::move(l));
  item.data = std::move(copy);
  item.revision = next();
}

void Scene::set_points(const std::string& name, std::shared_ptr<const PointSet> points) {
  auto& item = points_[name];
  item.data = std::move(points);
  item.revision = next();
}

void Scene::set_pen(const std::string& name, std::shared_ptr<const PenGlyph> pen) {
  auto& item = pens_[name];
  item.data = std::move(pen);
  item.revision = next();
}

void Scene::set_frame(const std::string& name, std::shared_ptr<const FrameImage> frame) {
  auto& item = frames_[name];
  item.data = std::move(frame);
  item.revision = next();
}

void Scene::set_visible(const std::string& name, bool visible) {
  auto apply = [&](auto& map) {
    auto it = map.find(name);
    if (it != map.end()) it->second.visible = visible;
  };
  apply(meshes_);
  apply(polylines_);
  apply(points_);
  apply(pens_);
  apply(frames_);
  next();
}

void Scene::remove(const std::string& name) {
  meshes_.erase(name);
  polylines_.erase(name);
  points_.erase(name);
  pens_.erase(name);
  frames_.erase(name);
  next();
}

void Scene::clear() {
  meshes_.clear();
  polylines_.clear();
  points_.clear();
  pens_.clear();
  frames_.clear();
  next();
}

Bounds Scene::bounds() const {
  Bounds b;
  for (const auto& [name, item] : meshes_)
    if (item.visible && item.data) b.extend(item.data->bounds());
  for (const auto& [name, item] : polylines_)
    if (item.visible && item.data)
      for (const Polyline& l : item.data->lines)
        for (const Vec3f& p : l.points) b.extend(p.cast<double>());
  for (const auto& [name, item] : points_)
    if (item.visible && item.data)
      for (const Vec3f& p : item.data->positions) b.extend(p.cast<double>());
  for (const auto& [name, item] : pens_)
    if (item.visible && item.data) {
      b.extend(item.data->tip.cast<double>());
      b.extend((item.data->tip + item.data->length * item.data->direction.normalized()).cast<double>());
    }
  return b;
}

Sphere Scene::bounding_sphere() const {
  const Bounds b = bounds();
  Sphere s{b.center(), 0};
  auto see = [&](const Vec3f& p) {
    if (p.allFinite()) s.radius = std::max(s.radius, (p.cast<double>() - s.center).norm());
  };
  for (const auto& [name, item] : meshes_)
    if (item.visible && item.data)
      for (const Vec3f& p : item.data->positions) see(p);
  for (const auto& [name, item] : polylines_)
    if (item.visible && item.data)
      for (const Polyline& l : item.data->lines)
        for (const Vec3f& p : l.points) see(p);
  for (const auto& [name, item] : points_)
    if (item.visible && item.data)
      for (const Vec3f& p : item.data->positions) see(p);
  for (const auto& [name, item] : pens_)
    if (item.visible && item.data) {
      see(item.data->tip);
      see(item.data->tip + item.data->length * item.data->direction.normalized());
    }
  if (!(s.radius > 0)) s.radius = b.empty() ? 1 : tiny_radius(b);
  return s;
}

}  // namespace fires::render
