#include "fires/render/overlay.hpp"

#include <imgui.h>
#include <backends/imgui_impl_opengl3.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace fires::render {

LegendLayout legend_layout(int width, int height) {
  LegendLayout l;
  l.w = 18;
  l.h = std::floor(0.5f * static_cast<float>(height));
  l.x = static_cast<float>(width) - 16 - l.w;
  l.y = std::floor(0.5f * (static_cast<float>(height) - l.h));
  return l;
}

double legend_value_at_row(const LegendLayout& layout, const ScalarRange& range, int row) {
  const double t = 1.0 - (row + 0.5) / layout.h;
  return range.lo + t * (range.hi - range.lo);
}

void draw_legend(ImDrawList* list, const LegendLayout& l, const ColorMap& map, const ScalarRange& range,
                 const std::string& title) {
  const int rows = static_cast<int>(l.h);
  for (int k = 0; k < rows; ++k) {
    const double t = 1.0 - (k + 0.5) / l.h;
    const Color c = map.at(t);
    list->AddRectFilled(ImVec2(l.x, l.y + k), ImVec2(l.x + l.w, l.y + k + 1),
                        ImGui::ColorConvertFloat4ToU32(ImVec4(c.r, c.g, c.b, 1)));
  }
  const ImU32 text = IM_COL32(235, 235, 235, 255);
  const ImU32 shadow = IM_COL32(0, 0, 0, 200);
  char buffer[64];
  for (int i = 0; i <= 4; ++i) {
    const double t = 1.0 - i / 4.0;
    const float y = l.y + static_cast<float>(i) / 4.0f * l.h;
    std::snprintf(buffer, sizeof buffer, "%.4g", range.lo + t * (range.hi - range.lo));
    const ImVec2 size = ImGui::CalcTextSize(buffer);
    const ImVec2 at(l.x - 6 - size.x, y - 0.5f * size.y);
    list->AddLine(ImVec2(l.x - 4, y), ImVec2(l.x, y), text);
    list->AddText(ImVec2(at.x + 1, at.y + 1), shadow, buffer);
    list->AddText(at, text, buffer);
  }
  const std::string how = range.fixed ? "(fixed)" : range.constant ? "(constant)" : "(2-98 %)";
  const ImVec2 t1 = ImGui::CalcTextSize(title.c_str());
  const ImVec2 t2 = ImGui::CalcTextSize(how.c_str());
  const float right = l.x + l.w;
  const float y2 = l.y - 8 - t2.y, y1 = y2 - t1.y - 2;
  list->AddText(ImVec2(right - t1.x + 1, y1 + 1), shadow, title.c_str());
  list->AddText(ImVec2(right - t1.x, y1), text, title.c_str());
  list->AddText(ImVec2(right - t2.x + 1, y2 + 1), shadow, how.c_str());
  list->AddText(ImVec2(right - t2.x, y2), text, how.c_str());
}

LegendLayout draw_status(ImDrawList* list, const std::vector<std::string>& lines, float x, float y) {
  float w = 0, h = 0;
  for (const std::string& l : lines) {
    const ImVec2 size = ImGui::CalcTextSize(l.c_str());
    w = std::max(w, size.x);
    h += size.y + 2;
  }
  LegendLayout box{x, y, w + 12, h + 8};
  if (lines.empty()) return box;
  list->AddRectFilled(ImVec2(box.x, box.y), ImVec2(box.x + box.w, box.y + box.h), IM_COL32(0, 0, 0, 160));
  float at = y + 4;
  for (const std::string& l : lines) {
    list->AddText(ImVec2(x + 6, at), IM_COL32(240, 240, 240, 255), l.c_str());
    at += ImGui::CalcTextSize(l.c_str()).y + 2;
  }
  return box;
}

ImGuiOverlay::ImGuiOverlay() {
  previous_ = ImGui::GetCurrentContext();
  context_ = ImGui::CreateContext();
  ImGui::SetCurrentContext(context_);
  ImGui::GetIO().IniFilename = nullptr;
  ImGui::StyleColorsDark();
  ImGui_ImplOpenGL3_Init("#version 330 core");
  ImGui::SetCurrentContext(previous_);
}

ImGuiOverlay::~ImGuiOverlay() {
  ImGuiContext* current = ImGui::GetCurrentContext();
  ImGui::SetCurrentContext(context_);
  ImGui_ImplOpenGL3_Shutdown();
  ImGui::DestroyContext(context_);
  ImGui::SetCurrentContext(current == context_ ? nullptr : current);
}

ImDrawList* ImGuiOverlay::begin(int width, int height) {
  previous_ = ImGui::GetCurrentContext();
  ImGui::SetCurrentContext(context_);
  ImGuiIO& io = ImGui::GetIO();
  io.DisplaySize = ImVec2(static_cast<float>(width), static_cast<float>(height));
  io.DeltaTime = 1.0f / 60.0f;
  ImGui_ImplOpenGL3_NewFrame();
  ImGui::NewFrame();
  return ImGui::GetForegroundDrawList();
}

void ImGuiOverlay::end() {
  ImGui::Render();
  ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
  ImGui::SetCurrentContext(previous_);
}

}  // namespace fires::render
