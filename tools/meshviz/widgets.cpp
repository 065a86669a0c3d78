#include "widgets.hpp"

#include <imgui.h>
#include <imgui_internal.h>
#include <imgui_stdlib.h>

namespace fires::meshviz::ui {

Counters& counters() {
  static Counters c;
  return c;
}

void reset_counters() { counters() = Counters{}; }

void tooltip(const char* label, const char* tip) {
  Counters& c = counters();
  ++c.controls;
  if (tip && *tip) {
    ++c.tooltips;
  } else {
    c.without_tooltip.push_back(label);
    return;
  }
  if (ImGui::IsItemHovered(ImGuiHoveredFlags_AllowWhenDisabled) && GImGui->HoveredIdTimer > 1.0f) {
    ImGui::BeginTooltip();
    ImGui::PushTextWrapPos(ImGui::GetFontSize() * 30.0f);
    ImGui::TextUnformatted(tip);
    ImGui::PopTextWrapPos();
    ImGui::EndTooltip();
  }
}

bool button(const char* label, const char* tip) {
  const bool r = ImGui::Button(label);
  tooltip(label, tip);
  return r;
}

bool checkbox(const char* label, bool* value, const char* tip) {
  const bool r = ImGui::Checkbox(label, value);
  tooltip(label, tip);
  return r;
}

bool slider_int(const char* label, int* value, int lo, int hi, const char* tip) {
  const bool r = ImGui::SliderInt(label, value, lo, hi);
  tooltip(label, tip);
  return r;
}

bool slider_double(const char* label, double* value, double lo, double hi, const char* format, const char* tip,
                   bool logarithmic) {
  const bool r = ImGui::SliderScalar(label, ImGuiDataType_Double, value, &lo, &hi, format,
                                     logarithmic ? ImGuiSliderFlags_Logarithmic : 0);
  tooltip(label, tip);
  return r;
}

bool input_double(const char* label, double* value, const char* format, const char* tip) {
  const bool r = ImGui::InputDouble(label, value, 0, 0, format);
  tooltip(label, tip);
  return r;
}

bool input_text(const char* label, std::string* value, const char* tip) {
  const bool r = ImGui::InputText(label, value);
  tooltip(label, tip);
  return r;
}

bool combo(const char* label, int* index, const std::vector<std::string>& items, const char* tip) {
  bool changed = false;
  const char* preview = (*index >= 0 && *index < static_cast<int>(items.size())) ? items[*index].c_str() : "";
  if (ImGui::BeginCombo(label, preview)) {
    for (int i = 0; i < static_cast<int>(items.size()); ++i) {
      const bool selected = i == *index;
      if (ImGui::Selectable(items[i].c_str(), selected)) {
        changed = *index != i;
        *index = i;
      }
      if (selected) ImGui::SetItemDefaultFocus();
    }
    ImGui::EndCombo();
  }
  tooltip(label, tip);
  return changed;
}

bool radio(const char* label, bool active, const char* tip) {
  const bool r = ImGui::RadioButton(label, active);
  tooltip(label, tip);
  return r;
}

bool menu_item(const char* label, const char* shortcut, bool enabled, const char* tip) {
  const bool r = ImGui::MenuItem(label, shortcut, false, enabled);
  tooltip(label, tip);
  return r;
}

}  // namespace fires::meshviz::ui
