// meshviz's application state and its frame: the document, the scene, the camera, the panels,
// the jobs and the Log; and the four areas of App. A — the graphics window (the whole window;
// the panels float over it), the Display and Model tabs on the left, Selection Info and Log at
// the bottom, the main menu bar at the top.
//
// The App needs a current OpenGL 3.3 context and an ImGui context; it knows nothing about GLFW
// (viewer.cpp runs it in a window; the benchmark and the tests run it headless).
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "document.hpp"
#include "fires/render/camera.hpp"
#include "fires/render/overlay.hpp"
#include "fires/render/picking.hpp"
#include "fires/render/renderer.hpp"
#include "fires/render/scene.hpp"
#include "jobs.hpp"
#include "log.hpp"
#include "panel.hpp"

namespace fires::meshviz {

class App {
 public:
  App();
  ~App();
  App(const App&) = delete;
  App& operator=(const App&) = delete;

  // --- files (File menu) ---
  /// Opens a mesh (or a file a panel claims) in a job; problems go to the Log.
  void open(const std::string& path, bool repair = false);
  /// Installs a loaded state as a new document (what the open job does when done).
  void set_document(const std::string& path, std::shared_ptr<const MeshState> state);
  /// Writes the current mesh (polygons kept while the connectivity is the file's). False + Log on error.
  bool save_as(const std::string& path);
  /// Renders the 3-D view (with the legend, without panels) offscreen and writes a PNG.
  bool screenshot(const std::string& path, int width, int height);
  bool has_document() const { return document_ != nullptr; }
  Document* document() { return document_.get(); }
  const MeshState* state() const { return document_ ? document_->state().get() : nullptr; }

  // --- history ---
  bool undo();
  bool redo();
  /// Runs `work` on a copy of the current mesh in the worker thread; its result becomes the
  /// current state (undoable). `keeps_connectivity`: the file's polygons stay displayed.
  bool run_mesh_job(const std::string& name,
                    std::function<geometry::TriMesh(const geometry::TriMesh&, JobProgress&)> work,
                    bool keeps_connectivity);

  // --- per frame ---
  /// One frame: installs finished jobs, applies mouse/keyboard input, draws the scene and the
  /// UI. Call between ImGui::NewFrame() and ImGui::Render(); the framebuffer is bound by the caller.
  void frame(int width, int height, double seconds);
  /// The scene and the legend only (into the bound framebuffer).
  void render_view(int width, int height, bool legend);
  /// True while something moves on its own (rotating view, a running job).
  bool animating() const;

  // --- picking ---
  /// Picks the vertex under pixel (x, y) of a width × height view, selects it and returns it.
  std::optional<int> pick(double x, double y, int width, int height);
  /// The vertex under pixel (x, y), without selecting it (a panel's tools).
  std::optional<int> vertex_at(double x, double y, int width, int height);
  const std::optional<VertexInfo>& selection() const { return selection_; }
  /// Selects a vertex. The Selection Info needs the state's operators: when they are not
  /// assembled yet, that happens on a helper thread and the selection fills in a later frame
  /// (selection_pending()); the window never waits for it.
  void select(std::optional<int> vertex);
  bool selection_pending() const { return pending_vertex_.has_value(); }
  /// Waits for a pending selection (headless use, tests).
  void finish_selection();

  // --- panels ---
  const std::vector<std::string>& panel_names() const { return panel_names_; }
  int current_panel() const { return current_panel_; }
  void set_current_panel(int index);
  Panel* panel(int index) {
    return index >= 0 && index < static_cast<int>(panels_.size()) ? panels_[index].get() : nullptr;
  }
  OperatorSpec current_operator() const;
  /// Recomputes the Operator field after the current panel or its model changed.
  void refresh_operator();
  /// Shows `display` instead of the current state's mesh until the state changes or the panel is
  /// switched (a panel's live result, e.g. a deformation being dragged); nullptr: the state again.
  /// It must have the state's vertices and faces.
  void set_preview(std::shared_ptr<const render::MeshData> display);
  bool has_preview() const { return preview_ != nullptr; }

  // --- state shared with the UI ---
  Log& log() { return log_; }
  JobRunner& jobs() { return jobs_; }
  render::Camera& camera() { return camera_; }
  render::RenderOptions& options() { return options_; }
  render::Renderer& renderer() { return renderer_; }
  const render::Scene& scene() const { return scene_; }
  void fit_view(render::ViewPreset preset);
  /// Brings a tab to the front on the next frame: "Display", "Model", "Selection Info" or "Log".
  void select_tab(const std::string& name) { requested_tab_ = name; }
  bool quit_requested() const { return quit_; }
  void request_quit() { quit_ = true; }
  /// Called (from the worker) when a job ends: the window loop wakes up.
  std::function<void()> wake;
  /// Aspect of the last frame (for fit()).
  double aspect() const { return aspect_; }

 private:
  void sync_scene();
  void handle_input(int width, int height);
  void draw_ui(int width, int height);
  void draw_menu(int width, int height);
  void draw_left(int width, int height);
  void draw_display_tab();
  void draw_model_tab();
  void draw_bottom(int width, int height);
  void draw_selection_tab();
  void draw_log_tab();
  void draw_file_dialog();
  void report(const JobRunner::Finished& f);
  int tab_flags(const char* name) const;

  std::unique_ptr<Document> document_;
  std::uint64_t shown_revision_ = 0;
  std::shared_ptr<const render::MeshData> preview_;
  bool preview_changed_ = false;
  render::Scene scene_;
  render::Camera camera_;
  render::RenderOptions options_;
  render::Renderer renderer_;
  std::unique_ptr<render::MeshRayCaster> caster_;
  std::uint64_t caster_revision_ = 0;
  std::unique_ptr<render::ImGuiOverlay> overlay_;
  std::optional<VertexInfo> selection_;
  std::optional<int> pending_vertex_;
  std::shared_ptr<const MeshState> pending_state_;
  std::thread preparer_;
  Log log_;
  JobRunner jobs_;
  std::vector<std::unique_ptr<Panel>> panels_;
  std::vector<std::string> panel_names_;
  int current_panel_ = 0;
  bool quit_ = false;
  double aspect_ = 1.6;
  int view_height_ = 1;
  bool fit_pending_ = false;
  // File dialog state.
  enum class Dialog { None, Open, OpenRepair, SaveAs, Screenshot } dialog_ = Dialog::None;
  bool dialog_opened_ = false;
  std::string dialog_path_, dialog_folder_;
  int screenshot_counter_ = 0;
  double range_lo_ = 0, range_hi_ = 1;  // the Display tab's fixed range
  std::string requested_tab_, tab_request_;
};

}  // namespace fires::meshviz
