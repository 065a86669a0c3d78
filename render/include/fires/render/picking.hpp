// fires/render/picking.hpp — picking by ray cast: which vertex, or which curve, is under a pixel.
//
// Vertex picking: the ray through the pixel (ViewParams::ray) is intersected with the mesh's
// triangles (the fan triangulation of its polygons) through a bounding-volume hierarchy built
// once per mesh (axis-aligned boxes, binned surface-area split, up to 4 triangles per leaf;
// Möller–Trumbore in double precision). The picked vertex is the corner of the nearest hit
// polygon closest to the hit point in 3-D.
// Curve picking: the polyline whose projected segments pass closest to the pixel, within a
// tolerance in pixels; segments behind the eye are skipped; ties go to the nearer curve.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "fires/render/camera.hpp"
#include "fires/render/scene.hpp"

namespace fires::render {

struct RayHit {
  double distance = 0;          ///< along the ray
  Eigen::Vector3d point;        ///< world coordinates
  std::uint32_t triangle = 0;   ///< index in the fan triangulation
  std::uint32_t polygon = 0;    ///< the mesh polygon (face) it belongs to
  Eigen::Vector3d barycentric;  ///< of `point` in the triangle
  std::uint32_t vertex = 0;     ///< the picked vertex: corner of `polygon` closest to `point`
};

class MeshRayCaster {
 public:
  /// Builds the hierarchy (the mesh is copied; ~0.3 s for a million triangles).
  explicit MeshRayCaster(const MeshData& mesh);
  /// Nearest hit with distance in (0, max_distance]; nullopt when the ray misses.
  std::optional<RayHit> intersect(const Ray& ray, double max_distance = 1e300) const;
  std::size_t triangle_count() const { return triangles_.size() / 3; }

 private:
  struct Node {
    float lo[3], hi[3];
    std::uint32_t first;  // leaf: first index into order_; inner: right child (left child = this + 1)
    std::uint32_t count;  // leaf: triangle count (> 0); inner: 0
  };
  std::uint32_t build(std::uint32_t begin, std::uint32_t end, std::vector<float>& centroids);

  std::vector<Eigen::Vector3d> positions_;
  std::vector<std::uint32_t> triangles_, polygon_of_, face_offsets_, face_indices_;
  std::vector<std::uint32_t> order_;
  std::vector<Node> nodes_;
  std::vector<float> boxes_;  // per-triangle boxes, during the build only
};

struct CurvePick {
  std::string set;        ///< the polyline set's name in the scene
  std::size_t line = 0;   ///< index in the set
  std::uint64_t id = 0;   ///< Polyline::id
  double pixels = 0;      ///< screen distance of the pixel to the curve
  Eigen::Vector3d point;  ///< closest point on the curve (world)
};

/// The curve nearest to pixel (x, y) within `tolerance_px` among the visible polyline sets.
std::optional<CurvePick> pick_curve(const Scene& scene, const ViewParams& view, double x, double y,
                                    double tolerance_px = 6);

}  // namespace fires::render
