// The Model tab's applications (App. A: "in the App dropdown menu we can select the primary
// application between Smoothing, Remeshing, Deformation and Reconstruction"). A panel is ONE
// file, panel_<name>.cpp, that defines a Panel subclass and registers it with MESHVIZ_PANEL;
// the CMake glob picks the file up and the App menu lists it — nothing else changes.
//
// A panel draws its parameter controls (through widgets.hpp, so each has a tooltip), enables
// and disables them for the chosen model, and runs its algorithm with App::run_mesh_job (worker
// thread, progress bar, Cancel, undo). It names "the current operator" for the Operator mode
// and the Selection Info, and may open extra file types (e.g. session files).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "document.hpp"

namespace fires::meshviz {

class App;

/// The left button over the 3-D view, as a panel with a tool of its own receives it.
enum class MouseAction { Press, Drag, Release };

class Panel {
 public:
  virtual ~Panel() = default;
  /// Draws the controls (inside the Model tab, below the App menu).
  virtual void draw(App& app) = 0;
  /// What the panel's Run button does with the current parameters: starts the job (false when
  /// it could not start, e.g. no mesh or another job running).
  virtual bool run(App& app) = 0;
  /// The operator of the current model (default: the cotangent Laplacian L X).
  virtual OperatorSpec current_operator() const { return default_operator(); }
  /// The left button over the 3-D view (not over a window), offered to the current panel before
  /// the camera: (x, y) framebuffer pixels from the top-left of a width × height view. Returns
  /// true when the panel used it (the camera then ignores it; default: never).
  virtual bool mouse(App& app, MouseAction action, double x, double y, int width, int height) {
    (void)app, (void)action, (void)x, (void)y, (void)width, (void)height;
    return false;
  }
  /// True while the panel's result changes on its own (e.g. an iteration converging): the window
  /// keeps drawing frames.
  virtual bool animating() const { return false; }
  /// Lower-case file extensions (".json") this panel opens instead of a mesh.
  virtual std::vector<std::string> file_extensions() const { return {}; }
  /// Opens such a file (called on the UI thread; may start a job).
  virtual void open_file(App& app, const std::string& path) {
    (void)app;
    (void)path;
  }
};

struct PanelEntry {
  const char* name;  ///< the App menu's label
  int order;         ///< position in the menu
  std::unique_ptr<Panel> (*make)();
};
/// Every registered panel, sorted by order.
std::vector<PanelEntry> panel_entries();

struct RegisterPanel {
  RegisterPanel(const char* name, int order, std::unique_ptr<Panel> (*make)());
};

}  // namespace fires::meshviz

/// Registers `Type` (default-constructible Panel) under `label` at position `order`.
#define MESHVIZ_PANEL(Type, label, order)                                                               \
  static const ::fires::meshviz::RegisterPanel fires_meshviz_register_##Type {                          \
    label, order, []() -> std::unique_ptr<::fires::meshviz::Panel> { return std::make_unique<Type>(); } \
  }
