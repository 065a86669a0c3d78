// Model tab > Deformation: the interactive deformation of §2.3 (fires/geometry/deformation).
// Paint the fixed region F (red) and the handle H (green) with a spherical brush under the left
// button, then drag the handle: it moves in the plane through its centroid facing the viewer and
// the surface follows live through Deformer::drag (linear methods: the handle-basis product;
// nonlinear ones: warm-started iterations within a per-frame time budget). "Apply" makes the
// deformed surface the current (undoable) mesh. The Deformer is built once per (mesh, F, H,
// method), on the first drag after one of them changed.
#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>

#include "app.hpp"
#include "fires/geometry/coordinates.hpp"
#include "fires/geometry/deformation/deformer.hpp"
#include "fires/geometry/deformation/vertex_selection.hpp"
#include "fires/geometry/mesh_measures.hpp"
#include "panel.hpp"
#include "widgets.hpp"

namespace fires::meshviz {
namespace {

using namespace fires::geometry;

const std::vector<std::string> kMethods = {"stretch (eq. 2.57)",
                                           "bend (eq. 2.58)",
                                           "combined (eq. 2.59)",
                                           "total curvature, alternating",
                                           "total curvature, Gauss-Newton",
                                           "Laplacian editing (rotated)"};
const DeformMethod kMethodIds[] = {DeformMethod::Stretch,          DeformMethod::Bend,
                                   DeformMethod::Combined,         DeformMethod::TotalAlternating,
                                   DeformMethod::TotalGaussNewton, DeformMethod::Laplacian};

class DeformationPanel : public Panel {
 public:
  void draw(App& app) override {
    const MeshState* s = app.state();
    sync(app);
    // a nonlinear method keeps iterating, one frame budget per frame, while the handle rests
    if (converging() && !moved_this_frame_) {
      positions_ = deformer_->drag(Eigen::Affine3d(Eigen::Translation3d(translation_)));
      show(app);
    }
    moved_this_frame_ = false;
    if (ui::combo("Method", &method_, kMethods,
                  "The deformation model of thesis section 2.3. Linear ones are exact per frame; the nonlinear ones "
                  "iterate within the frame budget and keep converging while the handle rests."))
      deformer_.reset();
    ui::slider_double("Frame budget ms", &budget_ms_, 2, 50, "%.0f",
                      "Nonlinear methods: time per drag frame for their iterations (16 ms: 60 Hz).");
    ImGui::Separator();
    if (!ImGui::GetIO().WantCaptureKeyboard) {  // keys 1-4 choose the tool
      if (ImGui::IsKeyPressed('1', false)) tool_ = Tool::Camera;
      if (ImGui::IsKeyPressed('2', false)) tool_ = Tool::Fixed;
      if (ImGui::IsKeyPressed('3', false)) tool_ = Tool::Handle;
      if (ImGui::IsKeyPressed('4', false)) tool_ = Tool::Drag;
    }
    if (ui::radio("Camera", tool_ == Tool::Camera, "Key 1: the left button orbits the view.")) tool_ = Tool::Camera;
    ImGui::SameLine();
    if (ui::radio("Fixed F", tool_ == Tool::Fixed, "Key 2: the left button paints the fixed region (red)."))
      tool_ = Tool::Fixed;
    ImGui::SameLine();
    if (ui::radio("Handle H", tool_ == Tool::Handle, "Key 3: the left button paints the handle (green)."))
      tool_ = Tool::Handle;
    ImGui::SameLine();
    if (ui::radio("Drag", tool_ == Tool::Drag, "Key 4: the left button drags the handle; the surface follows."))
      tool_ = Tool::Drag;
    ui::slider_double("Brush radius", &brush_, 0.005, 0.5, "%.3f",
                      "Radius of the paint brush as a fraction of the bounding-box diagonal.", true);
    ui::checkbox("Erase", &erase_, "Painting removes vertices from the region instead of adding them.");
    ImGui::Text("F: %zu vertices, H: %zu vertices", count(kFixed), count(kHandle));
    if (ui::button("Clear regions", "Empty F and H and show the mesh as it is.")) clear(app);
    ImGui::SameLine();
    if (ui::button("Reset shape", "Put the surface back to the current mesh (F and H stay).")) reset_shape(app);
    if (!message_.empty()) ImGui::TextWrapped("%s", message_.c_str());
    ImGui::BeginDisabled(!s || !deformed() || app.jobs().active());
    if (ui::button("Apply deformation", "Make the deformed surface the current mesh (Undo restores it).")) run(app);
    ImGui::EndDisabled();
  }

  bool run(App& app) override {
    if (!app.state() || !deformed()) return false;
    const Coordinates Y = positions_;
    const std::string name = std::string("deformation (") + to_string(kMethodIds[method_]) + ")";
    const bool ok = app.run_mesh_job(
        name,
        [Y](const TriMesh& input, JobProgress&) {
          TriMesh mesh = input;
          set_vertex_positions(mesh, Y);
          return mesh;
        },
        true);
    return ok;
  }

  bool animating() const override { return converging(); }

  bool mouse(App& app, MouseAction action, double x, double y, int width, int height) override {
    if (tool_ == Tool::Camera || !app.state()) return false;
    sync(app);
    if (tool_ == Tool::Drag) {
      drag(app, action, x, y, width, height);
    } else if (action != MouseAction::Release) {
      paint(app, x, y, width, height);
    }
    return true;
  }

 private:
  enum class Tool { Camera, Fixed, Handle, Drag };
  static constexpr char kFree = 0, kFixed = 1, kHandle = 2;

  std::size_t count(char label) const {
    return static_cast<std::size_t>(std::count(region_.begin(), region_.end(), label));
  }
  bool deformed() const { return shown_ && positions_.rows() > 0; }
  bool converging() const {
    return deformer_ && shown_ && !is_linear(deformer_->method()) && !deformer_->last_frame().converged &&
           !deformer_->last_frame().stalled;
  }

  // Follows the document: another mesh (open, undo, another panel's result) restarts the panel.
  void sync(App& app) {
    std::shared_ptr<const MeshState> s = app.document() ? app.document()->state() : nullptr;
    if (s == state_) return;
    state_ = s;
    deformer_.reset();
    shown_ = false;
    message_.clear();
    if (!s) {
      region_.clear();
      positions_.resize(0, 3);
      app.set_preview(nullptr);
      return;
    }
    region_.assign(s->mesh().n_vertices(), kFree);
    rest_ = vertex_positions(s->mesh());
    positions_ = rest_;
    diagonal_ = bounding_box_diagonal(s->mesh());
    app.set_preview(nullptr);
  }

  void clear(App& app) {
    std::fill(region_.begin(), region_.end(), kFree);
    reset_shape(app);
  }

  void reset_shape(App& app) {
    deformer_.reset();
    positions_ = rest_;
    shown_ = false;
    show(app);
  }

  void paint(App& app, double x, double y, int width, int height) {
    const auto hit = app.vertex_at(x, y, width, height);
    if (!hit) return;
    const TriMesh& mesh = app.state()->mesh();
    // the brush acts on the rest shape: regions are chosen before dragging
    const Vec3 c = to_vec3(rest_.row(*hit).transpose());
    const char label = tool_ == Tool::Fixed ? kFixed : kHandle;
    for (const int v : vertices_in_sphere(mesh, c, brush_ * diagonal_)) {
      if (erase_) {
        if (region_[static_cast<std::size_t>(v)] == label) region_[static_cast<std::size_t>(v)] = kFree;
      } else {
        region_[static_cast<std::size_t>(v)] = label;
      }
    }
    deformer_.reset();
    positions_ = rest_;
    shown_ = false;
    show(app);
  }

  void drag(App& app, MouseAction action, double x, double y, int width, int height) {
    const render::ViewParams view = app.camera().view(width, height);
    if (action == MouseAction::Press) {
      if (!deformer_ && !build(app)) return;
      dragging_ = true;
      press_ = plane_point(view, x, y);
      start_ = translation_;
      return;
    }
    if (!dragging_ || !deformer_) return;
    if (const auto p = plane_point(view, x, y); p && press_) translation_ = start_ + (*p - *press_);
    positions_ = deformer_->drag(Eigen::Affine3d(Eigen::Translation3d(translation_)));
    shown_ = true;
    moved_this_frame_ = true;
    show(app);
    if (action == MouseAction::Release) dragging_ = false;
  }

  // Where the ray through pixel (x, y) meets the plane through the handle's centroid facing the
  // viewer.
  std::optional<Eigen::Vector3d> plane_point(const render::ViewParams& view, double x, double y) const {
    const render::Ray ray = view.ray(x, y);
    const Eigen::Vector3d forward = -view.view.block<1, 3>(2, 0).transpose();
    const double denom = forward.dot(ray.direction);
    if (std::abs(denom) < 1e-12) return std::nullopt;
    const double t = forward.dot(handle_centre_ - ray.origin) / denom;
    return ray.origin + t * ray.direction;
  }

  bool build(App& app) {
    std::vector<int> fixed, handle;
    for (std::size_t v = 0; v < region_.size(); ++v) {
      if (region_[v] == kFixed) fixed.push_back(static_cast<int>(v));
      if (region_[v] == kHandle) handle.push_back(static_cast<int>(v));
    }
    DeformOptions o;
    o.method = kMethodIds[method_];
    o.frame_seconds = budget_ms_ * 1e-3;
    try {
      deformer_.emplace(app.state()->mesh(), fixed, handle, o);
    } catch (const std::exception& e) {
      message_ = e.what();
      app.log().error(std::string("Deformation: ") + e.what());
      return false;
    }
    handle_centre_ = Eigen::Vector3d::Zero();
    for (const int h : handle) handle_centre_ += deformer_->rest_positions().row(h).transpose();
    handle_centre_ /= static_cast<double>(handle.size());
    translation_ = Eigen::Vector3d::Zero();
    char text[160];
    std::snprintf(text, sizeof text, "%s: set up in %.0f ms (|F| = %zu, |H| = %zu)", to_string(o.method),
                  1e3 * deformer_->setup_seconds(), fixed.size(), handle.size());
    message_ = text;
    return true;
  }

  // The preview: the state's display with the current positions and F/H coloured.
  void show(App& app) {
    const MeshState* s = app.state();
    if (!s) return;
    auto d = std::make_shared<render::MeshData>(*s->display());
    if (d->positions.size() != region_.size()) return;  // display and mesh disagree: nothing to show
    for (std::size_t v = 0; v < region_.size(); ++v)
      d->positions[v] = positions_.row(static_cast<Eigen::Index>(v)).transpose().cast<float>();
    if (shown_) d->normals.clear();  // recomputed at upload from the moved positions
    d->vertex_colors.assign(region_.size(), render::Color{0.75f, 0.77f, 0.82f, 1});
    for (std::size_t v = 0; v < region_.size(); ++v) {
      if (region_[v] == kFixed) d->vertex_colors[v] = {0.9f, 0.15f, 0.1f, 1};
      if (region_[v] == kHandle) d->vertex_colors[v] = {0.1f, 0.8f, 0.2f, 1};
    }
    app.set_preview(d);
  }

  int method_ = 1;
  double budget_ms_ = 16, brush_ = 0.05, diagonal_ = 1;
  bool erase_ = false, dragging_ = false, shown_ = false, moved_this_frame_ = false;
  Tool tool_ = Tool::Camera;
  std::shared_ptr<const MeshState> state_;
  std::vector<char> region_;
  Coordinates rest_, positions_;
  std::optional<Deformer> deformer_;
  std::optional<Eigen::Vector3d> press_;
  Eigen::Vector3d handle_centre_ = Eigen::Vector3d::Zero(), translation_ = Eigen::Vector3d::Zero(),
                  start_ = Eigen::Vector3d::Zero();
  std::string message_;
};

}  // namespace

MESHVIZ_PANEL(DeformationPanel, "Deformation", 30);

}  // namespace fires::meshviz
