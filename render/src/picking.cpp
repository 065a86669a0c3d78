#include "fires/render/picking.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace fires::render {

namespace {

constexpr int kBins = 12;
constexpr std::uint32_t kLeafSize = 4;
constexpr double kBarycentricSlack = 1e-9;

struct Box {
  float lo[3] = {std::numeric_limits<float>::max(), std::numeric_limits<float>::max(),
                 std::numeric_limits<float>::max()};
  float hi[3] = {-std::numeric_limits<float>::max(), -std::numeric_limits<float>::max(),
                 -std::numeric_limits<float>::max()};
  void extend(const float* p) {
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], p[a]);
      hi[a] = std::max(hi[a], p[a]);
    }
  }
  void extend(const Box& b) {
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], b.lo[a]);
      hi[a] = std::max(hi[a], b.hi[a]);
    }
  }
  float area() const {
    const float x = hi[0] - lo[0], y = hi[1] - lo[1], z = hi[2] - lo[2];
    if (x < 0 || y < 0 || z < 0) return 0;
    return 2 * (x * y + y * z + z * x);
  }
};

// Float boxes rounded outward so a double-precision hit is never culled by rounding.
float down(double v) { return std::nextafter(static_cast<float>(v), -std::numeric_limits<float>::infinity()); }
float up(double v) { return std::nextafter(static_cast<float>(v), std::numeric_limits<float>::infinity()); }

}  // namespace

MeshRayCaster::MeshRayCaster(const MeshData& mesh)
    : face_offsets_(mesh.face_offsets), face_indices_(mesh.face_indices) {
  mesh.validate();
  positions_.reserve(mesh.positions.size());
  for (const Vec3f& p : mesh.positions) positions_.push_back(p.cast<double>());
  mesh.triangles(triangles_, &polygon_of_);
  const std::uint32_t n = static_cast<std::uint32_t>(triangles_.size() / 3);
  order_.resize(n);
  for (std::uint32_t i = 0; i < n; ++i) order_[i] = i;
  // Per triangle: its centroid and its box rounded outward once (the build only reads these).
  std::vector<float> centroids(3 * static_cast<std::size_t>(n));
  boxes_.resize(6 * static_cast<std::size_t>(n));
  for (std::uint32_t t = 0; t < n; ++t) {
    const Eigen::Vector3d& a = positions_[triangles_[3 * t]];
    const Eigen::Vector3d& b = positions_[triangles_[3 * t + 1]];
    const Eigen::Vector3d& c = positions_[triangles_[3 * t + 2]];
    float* box = &boxes_[6 * static_cast<std::size_t>(t)];
    for (int k = 0; k < 3; ++k) {
      centroids[3 * static_cast<std::size_t>(t) + k] = static_cast<float>((a[k] + b[k] + c[k]) / 3.0);
      box[k] = down(std::min({a[k], b[k], c[k]}));
      box[3 + k] = up(std::max({a[k], b[k], c[k]}));
    }
  }
  nodes_.reserve(n ? 2 * n / kLeafSize + 1 : 1);
  if (n) build(0, n, centroids);
  boxes_.clear();
  boxes_.shrink_to_fit();
}

std::uint32_t MeshRayCaster::build(std::uint32_t begin, std::uint32_t end, std::vector<float>& centroids) {
  const std::uint32_t index = static_cast<std::uint32_t>(nodes_.size());
  nodes_.push_back({});
  Box box, centre_box;
  for (std::uint32_t i = begin; i < end; ++i) {
    const std::uint32_t t = order_[i];
    const float* b = &boxes_[6 * static_cast<std::size_t>(t)];
    box.extend(b);
    box.extend(b + 3);
    centre_box.extend(&centroids[3 * static_cast<std::size_t>(t)]);
  }
  Node node{};
  std::copy(box.lo, box.lo + 3, node.lo);
  std::copy(box.hi, box.hi + 3, node.hi);
  const std::uint32_t count = end - begin;
  auto make_leaf = [&] {
    node.first = begin;
    node.count = count;
    nodes_[index] = node;
    return index;
  };
  if (count <= kLeafSize) return make_leaf();

  // Binned surface-area heuristic along the widest axis of the centroids.
  int axis = 0;
  for (int a = 1; a < 3; ++a)
    if (centre_box.hi[a] - centre_box.lo[a] > centre_box.hi[axis] - centre_box.lo[axis]) axis = a;
  const float extent = centre_box.hi[axis] - centre_box.lo[axis];
  if (!(extent > 0)) {
    // All centroids coincide: split in the middle of the order.
    const std::uint32_t mid = begin + count / 2;
    build(begin, mid, centroids);
    node.first = build(mid, end, centroids);
    node.count = 0;
    nodes_[index] = node;
    return index;
  }
  Box bins[kBins];
  std::uint32_t bin_count[kBins] = {0};
  auto bin_of = [&](std::uint32_t t) {
    const float c = centroids[3 * static_cast<std::size_t>(t) + axis];
    return std::min(kBins - 1, static_cast<int>(kBins * (c - centre_box.lo[axis]) / extent));
  };
  for (std::uint32_t i = begin; i < end; ++i) {
    const std::uint32_t t = order_[i];
    const int b = bin_of(t);
    ++bin_count[b];
    bins[b].extend(&boxes_[6 * static_cast<std::size_t>(t)]);
    bins[b].extend(&boxes_[6 * static_cast<std::size_t>(t) + 3]);
  }
  float best_cost = std::numeric_limits<float>::max();
  int best_split = -1;
  for (int s = 1; s < kBins; ++s) {
    Box left, right;
    std::uint32_t nl = 0, nr = 0;
    for (int b = 0; b < s; ++b) {
      left.extend(bins[b]);
      nl += bin_count[b];
    }
    for (int b = s; b < kBins; ++b) {
      right.extend(bins[b]);
      nr += bin_count[b];
    }
    if (!nl || !nr) continue;
    const float cost = left.area() * static_cast<float>(nl) + right.area() * static_cast<float>(nr);
    if (cost < best_cost) {
      best_cost = cost;
      best_split = s;
    }
  }
  std::uint32_t mid;
  if (best_split < 0) {
    mid = begin + count / 2;
  } else {
    auto it = std::partition(order_.begin() + begin, order_.begin() + end,
                             [&](std::uint32_t t) { return bin_of(t) < best_split; });
    mid = static_cast<std::uint32_t>(it - order_.begin());
    if (mid == begin || mid == end) mid = begin + count / 2;
  }
  build(begin, mid, centroids);
  node.first = build(mid, end, centroids);
  node.count = 0;
  nodes_[index] = node;
  return index;
}

std::optional<RayHit> MeshRayCaster::intersect(const Ray& ray, double max_distance) const {
  if (nodes_.empty()) return std::nullopt;
  const Eigen::Vector3d& o = ray.origin;
  const Eigen::Vector3d& d = ray.direction;
  const Eigen::Vector3d inv(1.0 / d.x(), 1.0 / d.y(), 1.0 / d.z());
  auto box_entry = [&](const Node& n, double limit) {
    double t0 = 0, t1 = limit;
    for (int a = 0; a < 3; ++a) {
      double ta = (n.lo[a] - o[a]) * inv[a], tb = (n.hi[a] - o[a]) * inv[a];
      if (ta > tb) std::swap(ta, tb);
      if (std::isnan(ta)) ta = -std::numeric_limits<double>::infinity();  // 0 · ∞ on a box face
      if (std::isnan(tb)) tb = std::numeric_limits<double>::infinity();
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
      if (t0 > t1) return -1.0;
    }
    return t0;
  };
  std::optional<RayHit> best;
  double best_t = max_distance;
  std::uint32_t stack[256];
  int top = 0;
  if (box_entry(nodes_[0], best_t) >= 0) stack[top++] = 0;
  while (top > 0) {
    const Node& n = nodes_[stack[--top]];
    if (box_entry(n, best_t) < 0) continue;
    if (n.count) {
      for (std::uint32_t i = n.first; i < n.first + n.count; ++i) {
        const std::uint32_t t = order_[i];
        const Eigen::Vector3d& a = positions_[triangles_[3 * t]];
        const Eigen::Vector3d e1 = positions_[triangles_[3 * t + 1]] - a;
        const Eigen::Vector3d e2 = positions_[triangles_[3 * t + 2]] - a;
        const Eigen::Vector3d p = d.cross(e2);
        const double det = e1.dot(p);
        if (std::abs(det) < 1e-300) continue;
        const double inv_det = 1.0 / det;
        const Eigen::Vector3d s = o - a;
        // Barycentric tests with a small tolerance: a ray exactly through a shared vertex or
        // edge (picking at a vertex's projected pixel) must not slip between the triangles.
        const double u = s.dot(p) * inv_det;
        if (u < -kBarycentricSlack || u > 1 + kBarycentricSlack) continue;
        const Eigen::Vector3d q = s.cross(e1);
        const double v = d.dot(q) * inv_det;
        if (v < -kBarycentricSlack || u + v > 1 + kBarycentricSlack) continue;
        const double dist = e2.dot(q) * inv_det;
        if (dist <= 0 || dist >= best_t) continue;
        best_t = dist;
        RayHit h;
        h.distance = dist;
        h.point = o + dist * d;
        h.triangle = t;
        h.polygon = polygon_of_[t];
        h.barycentric = {1 - u - v, u, v};
        best = h;
      }
      continue;
    }
    const std::uint32_t left = static_cast<std::uint32_t>(&n - nodes_.data()) + 1, right = n.first;
    const double tl = box_entry(nodes_[left], best_t), tr = box_entry(nodes_[right], best_t);
    // Push the farther child first so the nearer one is searched first.
    if (tl >= 0 && tr >= 0) {
      if (top + 2 > 256) break;
      if (tl <= tr) {
        stack[top++] = right;
        stack[top++] = left;
      } else {
        stack[top++] = left;
        stack[top++] = right;
      }
    } else if (tl >= 0) {
      if (top + 1 > 256) break;
      stack[top++] = left;
    } else if (tr >= 0) {
      if (top + 1 > 256) break;
      stack[top++] = right;
    }
  }
  if (best) {
    double nearest = std::numeric_limits<double>::max();
    for (std::uint32_t k = face_offsets_[best->polygon]; k < face_offsets_[best->polygon + 1]; ++k) {
      const double dist = (positions_[face_indices_[k]] - best->point).squaredNorm();
      if (dist < nearest) {
        nearest = dist;
        best->vertex = face_indices_[k];
      }
    }
  }
  return best;
}

std::optional<CurvePick> pick_curve(const Scene& scene, const ViewParams& view, double x, double y,
                                    double tolerance_px) {
  std::optional<CurvePick> best;
  double best_depth = std::numeric_limits<double>::max();
  const Eigen::Vector2d q(x, y);
  for (const auto& [name, item] : scene.polylines()) {
    if (!item.visible || !item.data) continue;
    for (std::size_t li = 0; li < item.data->lines.size(); ++li) {
      const Polyline& line = item.data->lines[li];
      const std::size_t n = line.points.size();
      if (n == 0) continue;
      const std::size_t segments = n == 1 ? 1 : (line.closed ? n : n - 1);
      for (std::size_t s = 0; s < segments; ++s) {
        const Eigen::Vector3d a3 = line.points[s].cast<double>();
        const Eigen::Vector3d b3 = line.points[n == 1 ? s : (s + 1) % n].cast<double>();
        const Eigen::Vector3d pa = view.project(a3), pb = view.project(b3);
        if (pa.z() <= 0 || pb.z() <= 0) continue;  // behind the eye
        const Eigen::Vector2d a = pa.head<2>(), b = pb.head<2>();
        const Eigen::Vector2d ab = b - a;
        const double len2 = ab.squaredNorm();
        const double t = len2 > 0 ? std::clamp((q - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
        const double pixels = (a + t * ab - q).norm();
        if (pixels > tolerance_px) continue;
        const double depth = pa.z() + t * (pb.z() - pa.z());
        // Prefer the closer on screen; within half a pixel, the nearer in depth.
        if (!best || pixels < best->pixels - 0.5 || (std::abs(pixels - best->pixels) <= 0.5 && depth < best_depth)) {
          best = CurvePick{name, li, line.id, pixels, a3 + t * (b3 - a3)};
          best_depth = depth;
        }
      }
    }
  }
  return best;
}

}  // namespace fires::render
