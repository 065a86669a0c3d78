#include "app.hpp"

#include <imgui.h>

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "fires/geometry/mesh_io.hpp"
#include "fires/geometry/mesh_validation.hpp"
#include "fires/render/gl.hpp"

namespace fires::meshviz {

using namespace fires::geometry;

App::App() {
  for (const PanelEntry& e : panel_entries()) {
    panels_.push_back(e.make());
    panel_names_.push_back(e.name);
  }
  std::error_code ec;
  dialog_folder_ = std::filesystem::current_path(ec).string();
}

App::~App() {
  jobs_.cancel();
  jobs_.wait();
  if (preparer_.joinable()) preparer_.join();
}

void App::open(const std::string& path, bool repair) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  for (std::size_t i = 0; i < panels_.size(); ++i) {
    const auto exts = panels_[i]->file_extensions();
    if (std::find(exts.begin(), exts.end(), ext) != exts.end()) {
      set_current_panel(static_cast<int>(i));
      panels_[i]->open_file(*this, path);
      return;
    }
  }
  const OperatorSpec op = current_operator();
  log_.info("opening " + path + (repair ? " (repairing it)" : ""));
  const bool started = jobs_.start(
      "Open",
      [this, path, op, repair](JobProgress& progress) -> std::function<void()> {
        progress.update(0.1, "reading " + path);
        Loaded loaded;
        try {
          loaded = load_mesh(path, op, {repair});
        } catch (const LoadError& e) {
          // The Log gets the sentence and the validation report; the document stays as it was.
          std::string text = e.what();
          if (!e.report().empty()) text += "\n" + e.report();
          return [this, text] {
            log_.error(text);
            select_tab("Log");
          };
        }
        progress.update(1.0, "done");
        return [this, path, loaded] {
          for (const auto& n : loaded.notes) log_.warning(path + ": " + n);
          log_.info(loaded.input.text());
          set_document(path, loaded.state);
        };
      },
      wake);
  if (!started) log_.warning("a job is running: wait for it or cancel it before opening " + path);
}

void App::set_document(const std::string& path, std::shared_ptr<const MeshState> state) {
  document_ = std::make_unique<Document>(path, std::move(state));
  shown_revision_ = 0;
  select(std::nullopt);
  fit_pending_ = true;
  const MeshStatistics& s = document_->state()->statistics();
  log_.info("showing " + path + ": " + std::to_string(s.vertices) + " vertices, " + std::to_string(s.faces) +
            " faces, " + std::to_string(s.edges) + " edges");
}

bool App::save_as(const std::string& path) {
  if (!state()) {
    log_.error("nothing to save: open a mesh first.");
    return false;
  }
  if (!is_supported_mesh_extension(path)) {
    log_.error("cannot save '" + path + "': use the extension .obj, .off, .ply or .stl.");
    return false;
  }
  try {
    const MeshState& s = *state();
    if (!s.polygons().empty()) {
      PolygonSoup soup;
      for (auto v : s.mesh().vertices()) soup.points.push_back(s.mesh().point(v));
      soup.faces = s.polygons();
      write_mesh(build_polymesh(soup, path), path);
    } else {
      write_mesh(s.mesh(), path);
    }
  } catch (const std::exception& e) {
    log_.error(e.what());
    return false;
  }
  document_->set_path(path);
  log_.info("saved " + path);
  return true;
}

bool App::screenshot(const std::string& path, int width, int height) {
  try {
    GLint previous = 0;
    glGetIntegerv(GL_FRAMEBUFFER_BINDING, &previous);
    GLint viewport[4];
    glGetIntegerv(GL_VIEWPORT, viewport);
    {
      render::Framebuffer target(width, height);
      target.bind();
      render_view(width, height, true);
      render::write_png(target.read(), path);
    }
    glBindFramebuffer(GL_FRAMEBUFFER, static_cast<GLuint>(previous));
    glViewport(viewport[0], viewport[1], viewport[2], viewport[3]);
  } catch (const std::exception& e) {
    log_.error(e.what());
    return false;
  }
  log_.info("screenshot " + path + " (" + std::to_string(width) + "x" + std::to_string(height) + ")");
  return true;
}

bool App::undo() {
  if (!document_ || jobs_.active() || !document_->can_undo()) return false;
  log_.info("undo: " + document_->undo_label());
  document_->undo();
  select(std::nullopt);
  return true;
}

bool App::redo() {
  if (!document_ || jobs_.active() || !document_->can_redo()) return false;
  log_.info("redo: " + document_->redo_label());
  document_->redo();
  select(std::nullopt);
  return true;
}

bool App::run_mesh_job(const std::string& name, std::function<TriMesh(const TriMesh&, JobProgress&)> work,
                       bool keeps_connectivity) {
  if (!document_) {
    log_.error(name + ": open a mesh first.");
    return false;
  }
  std::shared_ptr<const MeshState> input = document_->state();
  const OperatorSpec op = current_operator();
  const bool started = jobs_.start(
      name,
      [this, input, op, name, keeps_connectivity, work = std::move(work)](JobProgress& p) -> std::function<void()> {
        TriMesh result = work(input->mesh(), p);
        p.check();
        result.garbage_collection();  // operators index vertices by idx(): compact
        const bool same = keeps_connectivity && result.n_vertices() == input->mesh().n_vertices() &&
                          result.n_faces() == input->mesh().n_faces();
        auto next = std::make_shared<const MeshState>(
            std::move(result), same ? input->polygons() : std::vector<std::vector<int>>(), name, op);
        return [this, next, input] {
          if (!document_ || document_->state() != input) {
            log_.warning(next->description() + ": the mesh changed meanwhile; result dropped.");
            return;
          }
          document_->push(next);
          select(std::nullopt);
        };
      },
      wake);
  if (!started) log_.warning(name + ": another job is running.");
  return started;
}

void App::report(const JobRunner::Finished& f) {
  char seconds[32];
  std::snprintf(seconds, sizeof seconds, "%.2f s", f.seconds);
  if (f.cancelled)
    log_.warning(f.name + ": cancelled after " + seconds + "; the mesh is unchanged.");
  else if (!f.ok)
    log_.error(f.name + " failed: " + f.error);
  else if (f.name != "Open" && f.name != "Operator")
    log_.info(f.name + ": done in " + seconds + ".");
}

void App::set_current_panel(int index) {
  if (index < 0 || index >= static_cast<int>(panels_.size()) || index == current_panel_) return;
  current_panel_ = index;
  set_preview(nullptr);
  refresh_operator();
}

void App::set_preview(std::shared_ptr<const render::MeshData> display) {
  if (display == preview_) return;
  preview_ = std::move(display);
  preview_changed_ = true;
}

OperatorSpec App::current_operator() const {
  return panels_.empty() ? default_operator() : panels_[current_panel_]->current_operator();
}

void App::refresh_operator() {
  if (!document_) return;
  const OperatorSpec op = current_operator();
  if (document_->state()->operator_name() == op.name) return;
  std::shared_ptr<const MeshState> input = document_->state();
  jobs_.start(
      "Operator",
      [this, input, op](JobProgress& p) -> std::function<void()> {
        p.update(0.5, op.name);
        auto next = input->with_operator(op);
        return [this, input, next] {
          if (document_ && document_->state() == input) document_->replace_current(next);
        };
      },
      wake);
}

void App::fit_view(render::ViewPreset preset) { camera_.set_preset(preset, scene_.bounding_sphere(), aspect_); }

void App::sync_scene() {
  if (!document_) {
    if (!scene_.meshes().empty()) scene_.clear();
    return;
  }
  if (shown_revision_ != document_->revision()) {
    preview_.reset();  // a preview belongs to the state it was made from
    preview_changed_ = false;
    scene_.set_mesh("mesh", document_->state()->display());
    shown_revision_ = document_->revision();
    caster_.reset();
    if (fit_pending_) {
      camera_.set_preset(camera_.preset(), scene_.bounding_sphere(), aspect_);
      fit_pending_ = false;
    }
  }
  if (preview_changed_) {
    scene_.set_mesh("mesh", preview_ ? preview_ : document_->state()->display());
    preview_changed_ = false;
  }
  if (selection_) {
    auto p = std::make_shared<render::PointSet>();
    p->positions.push_back(selection_->position.cast<float>());
    p->color = {1, 0.1f, 0.6f, 1};
    p->size_px = 10;
    const auto& current = scene_.points().find("selection");
    if (current == scene_.points().end() || current->second.data->positions[0] != p->positions[0])
      scene_.set_points("selection", p);
  } else if (scene_.points().count("selection")) {
    scene_.remove("selection");
  }
}

std::optional<int> App::vertex_at(double x, double y, int width, int height) {
  if (!state()) return std::nullopt;
  if (!caster_ || caster_revision_ != document_->revision()) {
    caster_ = std::make_unique<render::MeshRayCaster>(*state()->display());
    caster_revision_ = document_->revision();
  }
  const render::ViewParams view = camera_.view(width, height);
  const auto hit = caster_->intersect(view.ray(x, y));
  if (!hit) return std::nullopt;
  return static_cast<int>(hit->vertex);
}

std::optional<int> App::pick(double x, double y, int width, int height) {
  const std::optional<int> v = vertex_at(x, y, width, height);
  select(v);
  return v;
}

void App::select(std::optional<int> vertex) {
  pending_vertex_.reset();
  if (!vertex || !state()) {
    selection_.reset();
    return;
  }
  if (!state()->operators_ready()) {
    pending_vertex_ = vertex;
    if (pending_state_ != document_->state()) {
      if (preparer_.joinable()) preparer_.join();
      pending_state_ = document_->state();
      preparer_ = std::thread([state = pending_state_, wake = wake] {
        state->prepare_operators();
        if (wake) wake();
      });
    }
    return;
  }
  try {
    selection_ = state()->vertex_info(*vertex, current_operator());
  } catch (const std::exception& e) {
    log_.error(e.what());
    selection_.reset();
  }
}

void App::finish_selection() {
  if (!pending_vertex_) return;
  if (preparer_.joinable()) preparer_.join();
  select(pending_vertex_);
}

bool App::animating() const {
  return jobs_.active() || pending_vertex_.has_value() || camera_.preset() == render::ViewPreset::Rotating ||
         (!panels_.empty() && panels_[current_panel_]->animating());
}

void App::render_view(int width, int height, bool legend) {
  sync_scene();
  const render::ViewParams view = camera_.view(width, height);
  renderer_.render(scene_, view, options_);
  if (!legend || !document_) return;
  const auto range = renderer_.scalar_range(scene_, "mesh", options_);
  if (!range) return;
  if (!overlay_) overlay_ = std::make_unique<render::ImGuiOverlay>();
  ImDrawList* list = overlay_->begin(width, height);
  render::draw_legend(list, render::legend_layout(width, height), renderer_.color_map(), *range,
                      render::label(options_.mode));
  overlay_->end();
}

void App::handle_input(int width, int height) {
  ImGuiIO& io = ImGui::GetIO();
  const float sx = io.DisplayFramebufferScale.x, sy = io.DisplayFramebufferScale.y;
  bool panel_used = false;
  if (!io.WantCaptureMouse && !panels_.empty()) {
    // a panel's tool (e.g. painting regions, dragging a handle) has the left button first
    Panel& p = *panels_[current_panel_];
    const double x = io.MousePos.x * sx, y = io.MousePos.y * sy;
    if (ImGui::IsMouseClicked(ImGuiMouseButton_Left))
      panel_used = p.mouse(*this, MouseAction::Press, x, y, width, height);
    else if (ImGui::IsMouseDown(ImGuiMouseButton_Left) && (io.MouseDelta.x != 0 || io.MouseDelta.y != 0))
      panel_used = p.mouse(*this, MouseAction::Drag, x, y, width, height);
    else if (ImGui::IsMouseReleased(ImGuiMouseButton_Left))
      panel_used = p.mouse(*this, MouseAction::Release, x, y, width, height);
  }
  if (!io.WantCaptureMouse && !panel_used) {
    if (ImGui::IsMouseDragging(ImGuiMouseButton_Left, 3.0f))
      camera_.rotate_drag(io.MouseDelta.x, io.MouseDelta.y);
    else if (ImGui::IsMouseReleased(ImGuiMouseButton_Left) && io.MouseDragMaxDistanceSqr[0] < 9.0f)
      pick(io.MousePos.x * sx, io.MousePos.y * sy, width, height);
    if (ImGui::IsMouseDragging(ImGuiMouseButton_Right, 3.0f)) camera_.zoom_drag(io.MouseDelta.y);
    if (ImGui::IsMouseDragging(ImGuiMouseButton_Middle, 3.0f))
      camera_.pan_drag(io.MouseDelta.x * sx, io.MouseDelta.y * sy, height);
    if (io.MouseWheel != 0) camera_.wheel(io.MouseWheel);
  }
  if (!io.WantCaptureKeyboard) {
    // Keys by their GLFW codes (ASCII for letters), as the 1.86 GLFW backend reports them.
    if (io.KeyCtrl && ImGui::IsKeyPressed('Z', false)) io.KeyShift ? redo() : undo();
    if (io.KeyCtrl && ImGui::IsKeyPressed('Y', false)) redo();
    if (io.KeyCtrl && ImGui::IsKeyPressed('O', false)) dialog_ = Dialog::Open;
    if (io.KeyCtrl && ImGui::IsKeyPressed('S', false)) dialog_ = Dialog::SaveAs;
    if (io.KeyCtrl && ImGui::IsKeyPressed('Q', false)) quit_ = true;
    if (!io.KeyCtrl && ImGui::IsKeyPressed('F', false)) fit_view(render::ViewPreset::Free);
  }
}

void App::frame(int width, int height, double seconds) {
  aspect_ = static_cast<double>(std::max(1, width)) / std::max(1, height);
  view_height_ = height;
  if (auto f = jobs_.poll()) report(*f);
  if (pending_vertex_ && state() && state()->operators_ready()) select(pending_vertex_);
  handle_input(width, height);
  camera_.advance(seconds);
  render_view(width, height, false);
  draw_ui(width, height);
}

}  // namespace fires::meshviz
