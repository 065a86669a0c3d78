// ImGui controls that always carry a tooltip (App. A: "leaving the mouse for a couple seconds on
// a control shows a tooltip"). The tooltip appears after the pointer rests 1 s on the control.
// Every control of meshviz goes through these, and the counters let a test check that each
// control drawn in a frame had a tooltip.
#pragma once

#include <string>
#include <vector>

namespace fires::meshviz::ui {

struct Counters {
  int controls = 0;
  int tooltips = 0;
  std::vector<std::string> without_tooltip;  ///< labels of controls drawn with an empty tooltip
};
/// Counters of the current frame (reset by reset_counters()).
Counters& counters();
void reset_counters();

/// Shows `tip` for the last item after a 1 s hover, and counts the control.
void tooltip(const char* label, const char* tip);

bool button(const char* label, const char* tip);
bool checkbox(const char* label, bool* value, const char* tip);
bool slider_int(const char* label, int* value, int lo, int hi, const char* tip);
bool slider_double(const char* label, double* value, double lo, double hi, const char* format, const char* tip,
                   bool logarithmic = false);
bool input_double(const char* label, double* value, const char* format, const char* tip);
bool input_text(const char* label, std::string* value, const char* tip);
/// A combo over `items`; returns true when the selection changed.
bool combo(const char* label, int* index, const std::vector<std::string>& items, const char* tip);
bool radio(const char* label, bool active, const char* tip);
bool menu_item(const char* label, const char* shortcut, bool enabled, const char* tip);

}  // namespace fires::meshviz::ui
