// fires/render/scene.hpp — what is drawn: named meshes, polyline sets, point sets, pen glyphs
// and camera frames, with revision numbers so the renderer re-uploads only what changed.
//
// Items hold their data through shared_ptr<const T>: a producer builds the data on any thread
// and hands it over without copying (live_scene.hpp); the Scene itself is used by one thread.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "fires/render/camera.hpp"
#include "fires/render/color_map.hpp"

namespace fires::render {

using Vec3f = Eigen::Vector3f;

/// The per-vertex scalar fields of the App. A colour modes.
enum class ScalarField { Operator, MeanCurvature, GaussianCurvature, Area };
const char* to_string(ScalarField field);

/// A polygon mesh: triangles, quads or any n-gon (drawn as a fan, edges as the polygons').
struct MeshData {
  std::vector<Vec3f> positions;
  /// Per-vertex unit normals; empty → area-weighted face normals are computed at upload.
  std::vector<Vec3f> normals;
  /// Polygon i has corners face_indices[face_offsets[i] .. face_offsets[i+1]).
  std::vector<std::uint32_t> face_offsets{0};
  std::vector<std::uint32_t> face_indices;
  /// Optional per-vertex colours (used by the smooth/flat modes instead of the base colour).
  std::vector<Color> vertex_colors;
  /// Optional per-vertex scalar fields (one value per vertex).
  std::map<ScalarField, std::vector<float>> fields;
  /// Optional per-vertex flags (empty, or one per vertex): 1 for a vertex on the boundary of an
  /// open mesh, whose one-ring is incomplete, so its curvature values (MeanCurvature,
  /// GaussianCurvature) are not the surface's — a flat square's boundary has |H| in the hundreds.
  /// The curvature fields' automatic range ignores these vertices, and they are drawn with the
  /// mean of their interior neighbours' values (shown_values); `fields` keep the library's values.
  std::vector<std::uint8_t> boundary;

  std::size_t face_count() const { return face_offsets.empty() ? 0 : face_offsets.size() - 1; }
  void add_face(std::initializer_list<std::uint32_t> corners);
  void add_face(const std::uint32_t* corners, std::size_t n);
  /// Fan triangulation: three indices per triangle, and the polygon each triangle came from.
  void triangles(std::vector<std::uint32_t>& indices, std::vector<std::uint32_t>* polygon_of = nullptr) const;
  /// Distinct undirected polygon edges, two indices each (diagonals of the fans excluded).
  std::vector<std::uint32_t> edges() const;
  /// Area-weighted vertex normals of the polygons (fan triangles).
  std::vector<Vec3f> computed_normals() const;
  Bounds bounds() const;
  /// Centred on bounds(), through the farthest vertex.
  Sphere bounding_sphere() const;
  /// Throws std::invalid_argument naming the defect: an index out of range, a polygon with
  /// fewer than 3 corners, non-finite positions, a normal/colour/field array of the wrong size.
  void validate() const;
};

/// The values of `field` as drawn: the field itself, except for the curvature fields of a mesh
/// with boundary flags, where a boundary vertex shows the mean of its interior neighbours (through
/// polygon edges), or the median of the interior values when it has none, or its own value when
/// the mesh has no interior vertex. Empty when the mesh lacks the field.
std::vector<float> shown_values(const MeshData& mesh, ScalarField field);

/// The automatic colour range of `field` (robust_range with `rule`, docs/rendering.md): over the
/// interior vertices only for the curvature fields of a mesh with boundary flags (over every
/// vertex if none is interior), and with ε = rule.negligible raised to 1e-6 / R for MeanCurvature
/// and 1e-6 / R² for GaussianCurvature, R the mesh's bounding radius: a curvature whose radius is a
/// million times the mesh's size is flat. Nullopt when the mesh lacks the field.
std::optional<ScalarRange> automatic_range(const MeshData& mesh, ScalarField field, const RangeRule& rule = {});

struct Polyline {
  std::uint64_t id = 0;
  std::vector<Vec3f> points;
  Color color{0.9f, 0.2f, 0.2f, 1};
  bool closed = false;
};

struct PolylineSet {
  std::vector<Polyline> lines;
  float width_px = 2;
  /// Drawn after the other sets with no depth test: always visible (finished curves over the pen's
  /// trail that runs along them, a network over the surface it lies on).
  bool on_top = false;
};

struct PointSet {
  std::vector<Vec3f> positions;
  std::vector<Color> colors;  ///< per point, or empty for `color`
  Color color{1, 0.85f, 0.1f, 1};
  float size_px = 6;
};

/// The pen: a segment from the tip along `direction` (tip → LEDs) and a dot at the tip.
struct PenGlyph {
  Vec3f tip = Vec3f::Zero();
  Vec3f direction = Vec3f::UnitX();
  float length = 0.15f;  ///< m
  Color color{0.3f, 1, 0.4f, 1};
};

/// A 2-D marker drawn on a frame (a detected blob): circle in image pixel coordinates.
struct FrameMarker {
  float x = 0, y = 0, radius = 4;
  Color color{1, 0.2f, 0.2f, 1};
};

/// A camera image shown picture-in-picture.
struct FrameImage {
  int width = 0, height = 0;
  int channels = 1;                  ///< 1 (grey), 3 (RGB) or 4 (RGBA)
  std::vector<std::uint8_t> pixels;  ///< rows top to bottom
  /// Placement in the viewport as fractions of its size, from the top-left corner.
  float x = 0.01f, y = 0.01f, w = 0.25f, h = 0.25f;
  std::vector<FrameMarker> markers;
};

template <class T>
struct SceneItem {
  std::shared_ptr<const T> data;
  std::uint64_t revision = 0;  ///< changes whenever `data` is replaced
  bool visible = true;
  Color color{0.72f, 0.75f, 0.82f, 1};  ///< base colour (meshes)
};

class Scene {
 public:
  void set_mesh(const std::string& name, std::shared_ptr<const MeshData> mesh);
  void set_mesh_color(const std::string& name, Color color);
  void set_polylines(const std::string& name, std::shared_ptr<const PolylineSet> lines);
  /// Appends one polyline to the set `name` (created if absent): finished curves arrive one by one.
  void append_polyline(const std::string& name, Polyline line);
  void append_polylines(const std::string& name, std::vector<Polyline> lines);
  void set_points(const std::string& name, std::shared_ptr<const PointSet> points);
  void set_pen(const std::string& name, std::shared_ptr<const PenGlyph> pen);
  void set_frame(const std::string& name, std::shared_ptr<const FrameImage> frame);
  void set_visible(const std::string& name, bool visible);
  /// Removes the item of any kind called `name`.
  void remove(const std::string& name);
  void clear();

  const std::map<std::string, SceneItem<MeshData>>& meshes() const { return meshes_; }
  const std::map<std::string, SceneItem<PolylineSet>>& polylines() const { return polylines_; }
  const std::map<std::string, SceneItem<PointSet>>& points() const { return points_; }
  const std::map<std::string, SceneItem<PenGlyph>>& pens() const { return pens_; }
  const std::map<std::string, SceneItem<FrameImage>>& frames() const { return frames_; }

  /// Box around every visible 3-D item.
  Bounds bounds() const;
  /// Centred on bounds(), through the farthest point of any visible 3-D item (what the camera frames).
  Sphere bounding_sphere() const;
  /// Increases on every change (a viewer redraws when it moved).
  std::uint64_t revision() const { return revision_; }

 private:
  std::uint64_t next() { return ++revision_; }
  std::map<std::string, SceneItem<MeshData>> meshes_;
  std::map<std::string, SceneItem<PolylineSet>> polylines_;
  std::map<std::string, SceneItem<PointSet>> points_;
  std::map<std::string, SceneItem<PenGlyph>> pens_;
  std::map<std::string, SceneItem<FrameImage>> frames_;
  std::uint64_t revision_ = 0;
};

}  // namespace fires::render
