#include "headless.hpp"

#include <nlohmann/json.hpp>

#include <chrono>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "document.hpp"
#include "fires/render/context.hpp"
#include "fires/render/overlay.hpp"
#include "fires/render/picking.hpp"
#include "fires/render/renderer.hpp"
#include "fires/render/view_json.hpp"

namespace fires::meshviz {

using json = nlohmann::json;

namespace {

json row_json(const SparseRow& row) {
  json entries = json::array();
  for (const auto& [col, value] : row) entries.push_back({col, value});
  return entries;
}

class Stages {
 public:
  // Progress on stderr, only once the run has lasted a second.
  void note(const std::string& what) const {
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    if (t >= 1.0) std::cerr << "meshviz: " << what << " (" << static_cast<int>(t * 10) / 10.0 << " s)" << std::endl;
  }
  double seconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }

 private:
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

}  // namespace

int run_headless(const Options& o) {
  Stages stages;
  if (!o.snapshot.empty()) {
    const auto folder = std::filesystem::path(o.snapshot).parent_path();
    if (!folder.empty() && !std::filesystem::is_directory(folder)) {
      std::cerr << "meshviz: cannot write '" << o.snapshot << "': the folder '" << folder.string()
                << "' does not exist." << std::endl;
      return 2;
    }
  }
  const OperatorSpec op = default_operator();
  Loaded loaded;
  try {
    loaded = load_mesh(o.file, op);
  } catch (const LoadError& e) {
    std::cerr << "meshviz: " << e.what() << std::endl;
    return 2;
  }
  stages.note("loaded " + o.file);
  const MeshState& state = *loaded.state;
  render::Scene scene;
  scene.set_mesh("mesh", state.display());
  render::Camera camera;
  camera.set_preset(o.view, scene.bounding_sphere(), static_cast<double>(o.width) / o.height);
  const render::ViewParams view = camera.view(o.width, o.height);
  render::RenderOptions options;
  options.mode = o.mode;
  if (o.range) options.fixed_range = render::fixed_range(o.range->first, o.range->second);

  json out = {{"file", o.file},
              {"mode", render::to_string(o.mode)},
              {"view", render::to_string(o.view)},
              {"size", {o.width, o.height}},
              {"vertices", state.statistics().vertices},
              {"faces", state.statistics().faces},
              {"camera", render::view_params_json(view)}};
  std::ostringstream human;

  // Picking needs no GL: a ray cast through the same view the snapshot uses.
  std::optional<VertexInfo> picked;
  if (o.pick) {
    const render::MeshRayCaster caster(*state.display());
    const auto hit = caster.intersect(view.ray(o.pick->first, o.pick->second));
    json p = {{"pixel", {o.pick->first, o.pick->second}}, {"hit", hit.has_value()}};
    if (!hit) {
      p["vertex"] = nullptr;
      human << "pixel (" << o.pick->first << ", " << o.pick->second << "): no surface\n";
    } else {
      picked = state.vertex_info(static_cast<int>(hit->vertex), op);
      const VertexInfo& v = *picked;
      p["vertex"] = v.vertex;
      p["face"] = hit->polygon;
      p["hit_point"] = {hit->point.x(), hit->point.y(), hit->point.z()};
      p["distance"] = hit->distance;
      p["position"] = {v.position.x(), v.position.y(), v.position.z()};
      p["mean_curvature"] = v.mean_curvature;
      p["gaussian_curvature"] = v.gaussian_curvature;
      p["area"] = v.area;
      p["neighbours"] = {{"faces", v.faces}, {"edges", v.edges}, {"vertices", v.vertices}};
      p["laplacian_row"] = {
          {"weights", "cotangent"}, {"normalization", "geometric"}, {"entries", row_json(v.laplacian_row)}};
      p["gradient_rows"] = {{"x", row_json(v.gradient_rows[0])},
                            {"y", row_json(v.gradient_rows[1])},
                            {"z", row_json(v.gradient_rows[2])}};
      std::vector<double> value(v.operator_value.data(), v.operator_value.data() + v.operator_value.size());
      p["operator"] = {{"name", v.operator_name}, {"value", value}, {"norm", v.operator_value.norm()}};
      human.precision(10);
      human << "vertex " << v.vertex << " at (" << v.position.x() << ", " << v.position.y() << ", " << v.position.z()
            << ")\n  mean curvature " << v.mean_curvature << ", Gaussian curvature " << v.gaussian_curvature
            << ", area " << v.area << "\n  faces";
      for (int f : v.faces) human << ' ' << f;
      human << "\n  edges";
      for (int e : v.edges) human << ' ' << e;
      human << "\n  vertices";
      for (int n : v.vertices) human << ' ' << n;
      human << "\n  Laplacian row (cotangent, D = 1/(2A)):";
      for (const auto& [c, w] : v.laplacian_row) human << ' ' << c << ':' << w;
      const char* axis[] = {"x", "y", "z"};
      for (int c = 0; c < 3; ++c) {
        human << "\n  gradient row W" << axis[c] << ':';
        for (const auto& [col, w] : v.gradient_rows[c]) human << ' ' << col << ':' << w;
      }
      human << "\n  operator " << v.operator_name << ": norm " << v.operator_value.norm() << "\n";
    }
    out["pick"] = p;
  }

  if (!o.snapshot.empty()) {
    try {
      render::HeadlessContext context;
      render::Renderer renderer;
      render::Framebuffer target(o.width, o.height);
      if (picked) {
        auto marker = std::make_shared<render::PointSet>();
        marker->positions.push_back(picked->position.cast<float>());
        marker->color = {1, 0.1f, 0.6f, 1};
        marker->size_px = 10;
        scene.set_points("selection", marker);
      }
      target.bind();
      renderer.render(scene, view, options);
      const auto range = renderer.scalar_range(scene, "mesh", options);
      if (range) {
        render::ImGuiOverlay overlay;
        const render::LegendLayout layout = render::legend_layout(o.width, o.height);
        render::draw_legend(overlay.begin(o.width, o.height), layout, renderer.color_map(), *range,
                            render::label(o.mode));
        overlay.end();
        out["range"] = {{"lo", range->lo},         {"hi", range->hi},
                        {"fixed", range->fixed},   {"constant", range->constant},
                        {"median", range->median}, {"map", renderer.color_map().name()}};
        out["legend"] = {{"x", layout.x}, {"y", layout.y}, {"w", layout.w}, {"h", layout.h}};
      } else {
        out["range"] = nullptr;
        out["legend"] = nullptr;
      }
      stages.note("rendered");
      render::write_png(target.read(), o.snapshot);
      out["snapshot"] = o.snapshot;
      human << "wrote " << o.snapshot << " (" << o.width << "x" << o.height << ", " << render::to_string(o.mode) << ", "
            << render::to_string(o.view) << ")\n";
    } catch (const render::ImageFileError& e) {
      std::cerr << "meshviz: " << e.what() << std::endl;
      return 2;
    } catch (const render::ContextError& e) {
      std::cerr << "meshviz: " << e.what() << std::endl;
      return 1;
    }
  }
  out["seconds"] = stages.seconds();
  if (o.json)
    std::cout << out.dump() << std::endl;
  else
    std::cout << human.str() << std::flush;
  return 0;
}

}  // namespace fires::meshviz
