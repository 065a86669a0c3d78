// fires/render/renderer.hpp — draws a Scene with OpenGL 3.3 core in the App. A render modes.
//
// Modes (thesis App. A): Wireframe (the polygons' edges only, every edge visible), Normals (the
// unit vertex normal n as the colour (n + 1)/2, unlit), Smooth (per-pixel lighting of the
// interpolated vertex normals), Flat (one normal per facet, from the screen-space derivatives
// of the position, so a facet has exactly one intensity), and the false-colour modes Operator,
// Mean curvature, Gaussian curvature and Area, which show the mesh's per-vertex field through
// the colour map (color_map.hpp; the value is interpolated and mapped per pixel). False colours
// are drawn unlit unless RenderOptions::shade_scalar is set: lighting would make equal values
// look different, and the legend must read the same as the surface.
// Toggles draw faces, edges (over the faces), vertices and normal vectors in any mode.
// Lighting: one light near the eye (view-space direction (0.25, 0.35, 1)), ambient 0.25,
// diffuse 0.75, a weak specular highlight; back faces are tinted warm.
//
// A Renderer owns GL objects of the context current when it was made and must be used and
// destroyed with that context current. It uploads an item when its revision changes and keeps
// everything else on the GPU between frames.
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "fires/render/camera.hpp"
#include "fires/render/color_map.hpp"
#include "fires/render/image.hpp"
#include "fires/render/scene.hpp"

namespace fires::render {

enum class RenderMode { Wireframe, Normals, Smooth, Flat, Operator, MeanCurvature, GaussianCurvature, Area };

/// Every mode in App. A order.
const std::vector<RenderMode>& all_render_modes();
/// Command-line name: wireframe, normals, smooth, flat, operator, mean, gaussian, area.
const char* to_string(RenderMode mode);
/// Menu label: "Mean curvature", ...
const char* label(RenderMode mode);
/// Accepts the names above and "mean-curvature", "gaussian-curvature", "gauss".
std::optional<RenderMode> parse_render_mode(const std::string& name);
/// The field a false-colour mode shows; nullopt for the others.
std::optional<ScalarField> scalar_field(RenderMode mode);

struct RenderOptions {
  RenderMode mode = RenderMode::Smooth;
  bool faces = true;  ///< ignored in Wireframe mode (no faces)
  bool edges = false;
  bool vertices = false;
  bool normals = false;
  /// Replaces the robust range of every false-colour mode.
  std::optional<ScalarRange> fixed_range;
  RangeRule range_rule;
  bool shade_scalar = false;
  Color background{0.12f, 0.13f, 0.15f, 1};
  Color wire_color{0.88f, 0.9f, 0.94f, 1};  ///< edges in Wireframe mode
  Color edge_color{0.08f, 0.08f, 0.1f, 1};  ///< edges drawn over faces
  Color vertex_color{1, 0.85f, 0.1f, 1};
  float vertex_size_px = 4;
  Color normal_color{0.35f, 0.65f, 1, 1};
  /// Length of the normal vectors; 0 = 4 % of the scene's bounding-box radius.
  double normal_length = 0;
  bool clear = true;
};

/// GL names of a mesh's buffers (for a benchmark that draws the very same buffers bare).
struct GpuMeshBuffers {
  unsigned vertex_array = 0;  ///< attribute 0 position, 1 normal (interleaved, 6 floats)
  unsigned vertex_buffer = 0;
  unsigned index_buffer = 0;  ///< GL_UNSIGNED_INT triangles
  int index_count = 0;
};

/// An offscreen RGBA8 + depth target (snapshots, screenshots, headless rendering).
class Framebuffer {
 public:
  Framebuffer(int width, int height);
  ~Framebuffer();
  Framebuffer(const Framebuffer&) = delete;
  Framebuffer& operator=(const Framebuffer&) = delete;
  /// Binds it for drawing and sets the viewport to its size.
  void bind() const;
  /// Binds the window's framebuffer (0) with a viewport of the given size.
  static void bind_default(int width, int height);
  /// The pixels, top row first (waits for drawing to finish).
  Image read() const;
  /// The back buffer of the window's framebuffer (0), top row first: what the next swap shows.
  static Image read_default(int width, int height);
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  int width_, height_;
  unsigned fbo_ = 0, color_ = 0, depth_ = 0;
};

class Renderer {
 public:
  /// Compiles the shaders; needs a current 3.3 core context. Throws std::runtime_error.
  Renderer();
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// Draws the scene into the bound framebuffer over the viewport (0, 0, view.width, view.height).
  void render(const Scene& scene, const ViewParams& view, const RenderOptions& options);

  /// The colour range the options' false-colour mode uses for mesh `name` (nullopt for other
  /// modes or when the mesh lacks the field). Cached per mesh revision.
  std::optional<ScalarRange> scalar_range(const Scene& scene, const std::string& name, const RenderOptions& options);
  const ColorMap& color_map() const { return ColorMap::rainbow(); }
  std::optional<GpuMeshBuffers> mesh_buffers(const std::string& name) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fires::render
