// The panels of App. A drawn with Dear ImGui (App's member functions that draw).
#include <imgui.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "app.hpp"
#include "widgets.hpp"

namespace fires::meshviz {

namespace {

constexpr float kLeftWidth = 340;
constexpr float kBottomHeight = 230;

std::string format_row(const SparseRow& row, std::size_t max_entries = 40) {
  std::ostringstream s;
  s.precision(6);
  std::size_t k = 0;
  for (const auto& [col, value] : row) {
    if (k++ == max_entries) {
      s << " ... (" << row.size() << " entries)";
      break;
    }
    s << (k > 1 ? "  " : "") << col << ": " << value;
  }
  return s.str();
}

std::string format_ids(const std::vector<int>& ids) {
  std::ostringstream s;
  for (std::size_t k = 0; k < ids.size(); ++k) s << (k ? " " : "") << ids[k];
  return s.str();
}

}  // namespace

int App::tab_flags(const char* name) const { return tab_request_ == name ? ImGuiTabItemFlags_SetSelected : 0; }

void App::draw_ui(int framebuffer_width, int framebuffer_height) {
  // Panels are laid out in ImGui's display units (window points), which differ from the
  // framebuffer's pixels on a scaled (HiDPI) screen.
  const ImVec2 display = ImGui::GetIO().DisplaySize;
  const int width = display.x > 0 ? static_cast<int>(display.x) : framebuffer_width;
  const int height = display.y > 0 ? static_cast<int>(display.y) : framebuffer_height;
  ui::reset_counters();
  tab_request_ = requested_tab_;
  requested_tab_.clear();
  // The legend of a false-colour mode, in the part of the view the bottom pane leaves free.
  if (document_) {
    if (const auto range = renderer_.scalar_range(scene_, "mesh", options_)) {
      const int free_height = std::max(50, height - static_cast<int>(kBottomHeight));
      render::draw_legend(ImGui::GetBackgroundDrawList(), render::legend_layout(width, free_height),
                          renderer_.color_map(), *range, render::label(options_.mode));
    }
  }
  draw_menu(width, height);
  draw_left(width, height);
  draw_bottom(width, height);
  draw_file_dialog();
}

void App::draw_menu(int width, int height) {
  if (!ImGui::BeginMainMenuBar()) return;
  if (ImGui::BeginMenu("File")) {
    if (ui::menu_item("Open...", "Ctrl+O", !jobs_.active(), "Open a mesh (OBJ, OFF, PLY, STL) or a panel's file."))
      dialog_ = Dialog::Open;
    if (ui::menu_item("Open and repair...", nullptr, !jobs_.active(),
                      "Open a mesh and repair what the validation refuses (the Log lists every change)."))
      dialog_ = Dialog::OpenRepair;
    if (ui::menu_item("Save As...", "Ctrl+S", has_document() && !jobs_.active(),
                      "Write the current mesh; the extension chooses the format."))
      dialog_ = Dialog::SaveAs;
    if (ui::menu_item("Screenshot...", nullptr, has_document(),
                      "Write the 3-D view (with the legend, without the panels) as a PNG of the window's size."))
      dialog_ = Dialog::Screenshot;
    ImGui::Separator();
    if (ui::menu_item("Quit", "Ctrl+Q", true, "Close meshviz (a running job is cancelled).")) quit_ = true;
    ImGui::EndMenu();
  }
  if (ImGui::BeginMenu("Edit")) {
    const std::string undo_label = "Undo " + (document_ ? document_->undo_label() : std::string());
    const std::string redo_label = "Redo " + (document_ ? document_->redo_label() : std::string());
    if (ui::menu_item(undo_label.c_str(), "Ctrl+Z", document_ && document_->can_undo() && !jobs_.active(),
                      "Go back to the mesh before the last Smoothing/Simplification/... result."))
      undo();
    if (ui::menu_item(redo_label.c_str(), "Ctrl+Y", document_ && document_->can_redo() && !jobs_.active(),
                      "Restore the result undone last."))
      redo();
    ImGui::EndMenu();
  }
  if (jobs_.active()) {
    ImGui::SameLine(static_cast<float>(width) - 330);
    char text[96];
    std::snprintf(text, sizeof text, "%s: %.0f %%", jobs_.name().c_str(), 100 * jobs_.fraction());
    ImGui::ProgressBar(static_cast<float>(jobs_.fraction()), ImVec2(220, 0), text);
    ui::tooltip("job progress", "The running job (worker thread); Cancel is in the Model tab.");
  } else if (document_) {
    ImGui::SameLine(static_cast<float>(width) - 330);
    ImGui::TextDisabled("%s", std::filesystem::path(document_->path()).filename().string().c_str());
  }
  (void)height;
  ImGui::EndMainMenuBar();
}

void App::draw_left(int width, int height) {
  const float top = ImGui::GetFrameHeight();
  ImGui::SetNextWindowPos(ImVec2(0, top), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize(ImVec2(kLeftWidth, static_cast<float>(height) - top - kBottomHeight),
                           ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowBgAlpha(0.88f);
  if (ImGui::Begin("Controls", nullptr, ImGuiWindowFlags_NoCollapse)) {
    if (ImGui::BeginTabBar("left")) {
      if (ImGui::BeginTabItem("Display", nullptr, tab_flags("Display"))) {
        draw_display_tab();
        ImGui::EndTabItem();
      }
      if (ImGui::BeginTabItem("Model", nullptr, tab_flags("Model"))) {
        draw_model_tab();
        ImGui::EndTabItem();
      }
      ImGui::EndTabBar();
    }
  }
  ImGui::End();
  (void)width;
}

void App::draw_display_tab() {
  std::vector<std::string> modes;
  int mode = 0;
  for (std::size_t i = 0; i < render::all_render_modes().size(); ++i) {
    modes.push_back(render::label(render::all_render_modes()[i]));
    if (render::all_render_modes()[i] == options_.mode) mode = static_cast<int>(i);
  }
  if (ui::combo("Render mode", &mode, modes,
                "Wireframe: edges only. Normals: the normal as a colour. Smooth/Flat: lit with vertex/facet "
                "normals. Operator, Mean curvature, Gaussian curvature, Area: the per-vertex value through the colour "
                "map (legend at the right)."))
    options_.mode = render::all_render_modes()[mode];

  ImGui::Separator();
  ImGui::TextUnformatted("Show");
  ui::checkbox("Faces", &options_.faces, "Draw the faces (not in Wireframe mode).");
  ImGui::SameLine();
  ui::checkbox("Edges", &options_.edges, "Draw the polygon edges over the faces.");
  ui::checkbox("Vertices", &options_.vertices, "Draw every vertex as a dot.");
  ImGui::SameLine();
  ui::checkbox("Normals", &options_.normals, "Draw the unit vertex normals as short blue lines.");
  ui::checkbox("Shade colour maps", &options_.shade_scalar,
               "Light the false colours too (off: the colour is exactly the legend's, which is what values read).");

  ImGui::Separator();
  ImGui::TextUnformatted("Colour range");
  bool fixed = options_.fixed_range.has_value();
  double& lo = range_lo_;
  double& hi = range_hi_;
  if (ui::checkbox("Fixed range", &fixed,
                   "Off: the 2nd-98th percentile of the field (one colour when that span is below 5 % of its "
                   "magnitude). On: the range below.")) {
    if (fixed) {
      if (const auto r = renderer_.scalar_range(scene_, "mesh", options_)) {
        lo = r->lo;
        hi = r->hi;
      }
    }
  }
  ImGui::BeginDisabled(!fixed);
  ui::input_double("min", &lo, "%.6g", "Value drawn blue (lower values too).");
  ui::input_double("max", &hi, "%.6g", "Value drawn red (higher values too).");
  ImGui::EndDisabled();
  if (fixed && lo < hi)
    options_.fixed_range = render::fixed_range(lo, hi);
  else if (!fixed)
    options_.fixed_range.reset();

  ImGui::Separator();
  ImGui::TextUnformatted("Camera");
  const render::ViewPreset presets[] = {render::ViewPreset::Free, render::ViewPreset::Rotating, render::ViewPreset::Top,
                                        render::ViewPreset::Side};
  const char* tips[] = {"Free: the mouse moves the camera (left rotate, right zoom, middle pan, wheel zoom).",
                        "Rotating: the camera turns about the up axis by itself.",
                        "Top: look down the up axis at the whole mesh.", "Side: look from +X at the whole mesh."};
  for (int i = 0; i < 4; ++i) {
    if (i) ImGui::SameLine();
    if (ui::radio(render::to_string(presets[i]), camera_.preset() == presets[i], tips[i])) fit_view(presets[i]);
  }
  if (ui::button("Fit (F)", "Frame the whole mesh without changing the direction of view."))
    fit_view(render::ViewPreset::Free);
  ImGui::SameLine();
  ui::slider_double("rad/s", &camera_.rotation_speed, -2.0, 2.0, "%.2f", "Speed of the Rotating preset.");
}

void App::draw_model_tab() {
  std::vector<std::string> names = panel_names_;
  int current = current_panel_;
  ImGui::BeginDisabled(jobs_.active());
  if (ui::combo("App", &current, names,
                "The application: its parameters appear below; Run applies it to the current mesh in a worker "
                "thread (undo restores the mesh before)."))
    set_current_panel(current);
  ImGui::EndDisabled();
  ImGui::Separator();
  if (Panel* p = panel(current_panel_)) p->draw(*this);
  ImGui::Separator();
  if (jobs_.active()) {
    char text[128];
    std::snprintf(text, sizeof text, "%s %.0f %% %s", jobs_.name().c_str(), 100 * jobs_.fraction(),
                  jobs_.stage().c_str());
    ImGui::ProgressBar(static_cast<float>(jobs_.fraction()), ImVec2(-1, 0), text);
    ui::tooltip("progress", "Fraction of the running job done, and its stage.");
    if (ui::button("Cancel", "Stop the job at its next progress report; the mesh stays as it was.")) jobs_.cancel();
  }
  ImGui::BeginDisabled(!document_ || !document_->can_undo() || jobs_.active());
  if (ui::button("Undo", "Restore the mesh before the last result (Ctrl+Z).")) undo();
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::BeginDisabled(!document_ || !document_->can_redo() || jobs_.active());
  if (ui::button("Redo", "Re-apply the result undone last (Ctrl+Y).")) redo();
  ImGui::EndDisabled();
  if (document_) ImGui::TextWrapped("Current: %s", document_->state()->description().c_str());
}

void App::draw_bottom(int width, int height) {
  ImGui::SetNextWindowPos(ImVec2(0, static_cast<float>(height) - kBottomHeight), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize(ImVec2(static_cast<float>(width), kBottomHeight), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowBgAlpha(0.88f);
  if (ImGui::Begin("Info", nullptr, ImGuiWindowFlags_NoCollapse)) {
    if (ImGui::BeginTabBar("bottom")) {
      if (ImGui::BeginTabItem("Selection Info", nullptr, tab_flags("Selection Info"))) {
        draw_selection_tab();
        ImGui::EndTabItem();
      }
      if (ImGui::BeginTabItem("Log", nullptr, tab_flags("Log"))) {
        draw_log_tab();
        ImGui::EndTabItem();
      }
      ImGui::EndTabBar();
    }
  }
  ImGui::End();
}

void App::draw_selection_tab() {
  if (!document_) {
    ImGui::TextDisabled("No mesh: File > Open.");
    return;
  }
  const MeshStatistics& s = document_->state()->statistics();
  ImGui::Text("V %zu  E %zu  F %zu (%zu triangles)  genus %ld  boundaries %zu (%zu edges)  components %zu", s.vertices,
              s.edges, s.faces, s.triangles, s.genus, s.boundary_loops, s.boundary_edges, s.components);
  ImGui::Text("Mean curvature H = k1 + k2: min %.6g  max %.6g  average %.6g  variance %.6g", s.mean_curvature_min,
              s.mean_curvature_max, s.mean_curvature_average, s.mean_curvature_variance);
  ImGui::Separator();
  if (pending_vertex_) {
    ImGui::TextDisabled("Vertex %d: assembling the Laplacian and gradient matrices...", *pending_vertex_);
    return;
  }
  if (!selection_) {
    ImGui::TextDisabled("Click a vertex (left click without dragging) to inspect it.");
    return;
  }
  const VertexInfo& v = *selection_;
  ImGui::Text("Vertex %d at (%.6g, %.6g, %.6g)", v.vertex, v.position.x(), v.position.y(), v.position.z());
  ImGui::Text("mean curvature %.8g   Gaussian curvature %.8g   area %.8g", v.mean_curvature, v.gaussian_curvature,
              v.area);
  ImGui::TextWrapped("faces: %s", format_ids(v.faces).c_str());
  ImGui::TextWrapped("edges: %s", format_ids(v.edges).c_str());
  ImGui::TextWrapped("vertices: %s", format_ids(v.vertices).c_str());
  ImGui::TextWrapped("Laplacian row (cotangent, D = 1/(2A)): %s", format_row(v.laplacian_row).c_str());
  const char* axis[] = {"x", "y", "z"};
  for (int c = 0; c < 3; ++c)
    ImGui::TextWrapped("gradient row W%s: %s", axis[c], format_row(v.gradient_rows[c]).c_str());
  std::ostringstream op;
  op.precision(8);
  for (Eigen::Index i = 0; i < v.operator_value.size(); ++i) op << (i ? ", " : "") << v.operator_value[i];
  ImGui::TextWrapped("operator %s: (%s), norm %.8g", v.operator_name.c_str(), op.str().c_str(),
                     v.operator_value.norm());
}

void App::draw_log_tab() {
  if (ui::button("Clear", "Empty the Log.")) log_.clear();
  ImGui::BeginChild("log lines");
  for (const Log::Line& l : log_.lines()) {
    const ImVec4 colour = l.level == Log::Level::Error     ? ImVec4(1, 0.45f, 0.4f, 1)
                          : l.level == Log::Level::Warning ? ImVec4(1, 0.85f, 0.4f, 1)
                                                           : ImVec4(0.85f, 0.85f, 0.85f, 1);
    ImGui::TextColored(colour, "%7.2f  %s", l.seconds, l.text.c_str());
  }
  if (ImGui::GetScrollY() >= ImGui::GetScrollMaxY() - 5) ImGui::SetScrollHereY(1.0f);
  ImGui::EndChild();
}

void App::draw_file_dialog() {
  if (dialog_ == Dialog::None) return;
  const char* titles[] = {"", "Open", "Open and repair", "Save As", "Screenshot"};
  const char* title = titles[static_cast<int>(dialog_)];
  if (!dialog_opened_) {
    ImGui::OpenPopup(title);
    dialog_opened_ = true;
    if (dialog_ == Dialog::Screenshot)
      dialog_path_ =
          (std::filesystem::path(dialog_folder_) / ("meshviz-" + std::to_string(++screenshot_counter_) + ".png"))
              .string();
    else if (dialog_ == Dialog::SaveAs && document_)
      dialog_path_ = document_->path();
  }
  ImGui::SetNextWindowSize(ImVec2(560, 380), ImGuiCond_Appearing);
  bool keep_open = true;
  if (!ImGui::BeginPopupModal(title, &keep_open)) {
    if (!keep_open) {
      dialog_ = Dialog::None;
      dialog_opened_ = false;
    }
    return;
  }
  ImGui::TextWrapped("Folder: %s", dialog_folder_.c_str());
  ImGui::BeginChild("entries", ImVec2(0, 250), true);
  namespace fs = std::filesystem;
  std::error_code ec;
  if (ImGui::Selectable("..")) dialog_folder_ = fs::path(dialog_folder_).parent_path().string();
  std::vector<fs::directory_entry> entries;
  for (const auto& e : fs::directory_iterator(dialog_folder_, fs::directory_options::skip_permission_denied, ec))
    entries.push_back(e);
  std::sort(entries.begin(), entries.end(),
            [](const auto& a, const auto& b) { return a.path().filename() < b.path().filename(); });
  for (const auto& e : entries) {
    const std::string name = e.path().filename().string() + (e.is_directory(ec) ? "/" : "");
    if (ImGui::Selectable(name.c_str(), dialog_path_ == e.path().string())) {
      if (e.is_directory(ec))
        dialog_folder_ = e.path().string();
      else
        dialog_path_ = e.path().string();
    }
  }
  ImGui::EndChild();
  ImGui::SetNextItemWidth(-80);
  ui::input_text("path", &dialog_path_, "The file to open or write (type a path or pick one above).");
  const bool go = ui::button(dialog_ == Dialog::Open || dialog_ == Dialog::OpenRepair ? "Open" : "Write",
                             "Do it; problems are reported in the Log.");
  ImGui::SameLine();
  const bool cancel = ui::button("Cancel##dialog", "Close this dialog without doing anything.");
  if (go && !dialog_path_.empty()) {
    switch (dialog_) {
      case Dialog::Open: open(dialog_path_); break;
      case Dialog::OpenRepair: open(dialog_path_, true); break;
      case Dialog::SaveAs: save_as(dialog_path_); break;
      case Dialog::Screenshot: {
        const ImVec2 size = ImGui::GetIO().DisplaySize;
        const ImVec2 scale = ImGui::GetIO().DisplayFramebufferScale;
        screenshot(dialog_path_, static_cast<int>(size.x * scale.x), static_cast<int>(size.y * scale.y));
        break;
      }
      case Dialog::None: break;
    }
  }
  if (go || cancel) {
    ImGui::CloseCurrentPopup();
    dialog_ = Dialog::None;
    dialog_opened_ = false;
  }
  ImGui::EndPopup();
}

}  // namespace fires::meshviz
