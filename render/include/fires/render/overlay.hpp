// fires/render/overlay.hpp — 2-D overlays drawn with Dear ImGui: the colour legend, and an
// ImGui context of its own for headless frames (snapshots) and window screenshots.
//
// Legend layout: a vertical bar at the right of the image, 18 px wide and half the image high
// (centred vertically), its right edge 16 px from the image border; labels on its left. The
// bar is painted row by row: pixel row k of the bar (from the top) has the colour the map gives
// t = 1 − (k + 0.5)/h, i.e. value lo + t (hi − lo) — so the colour of any value can be read
// off the bar, which is what the snapshot tests do.
#pragma once

#include <string>
#include <vector>

#include "fires/render/color_map.hpp"

struct ImDrawList;
struct ImGuiContext;

namespace fires::render {

struct LegendLayout {
  float x = 0, y = 0, w = 0, h = 0;  ///< the bar, pixels from the top-left corner
};
LegendLayout legend_layout(int width, int height);

/// Value at the centre of bar row k (0 = top).
double legend_value_at_row(const LegendLayout& layout, const ScalarRange& range, int row);

/// Draws the bar, five tick labels, and `title` above (with "(fixed)" or "(2-98 %)" / "(constant)").
void draw_legend(ImDrawList* list, const LegendLayout& layout, const ColorMap& map, const ScalarRange& range,
                 const std::string& title);

/// Status lines (e.g. the current ISS tool and the last diagnostic) in the top-left corner of a
/// width × height view, one per line, light text on a dark translucent box. Returns the box
/// (pixels from the top-left corner).
LegendLayout draw_status(ImDrawList* list, const std::vector<std::string>& lines, float x = 10, float y = 10);

/// An ImGui context with the OpenGL3 backend, independent of any window's context.
class ImGuiOverlay {
 public:
  /// Needs a current GL context (the one it will draw into).
  ImGuiOverlay();
  ~ImGuiOverlay();
  ImGuiOverlay(const ImGuiOverlay&) = delete;
  ImGuiOverlay& operator=(const ImGuiOverlay&) = delete;

  /// Starts a frame of this size and returns its foreground draw list (pixels, top-left
  /// origin). The previously current ImGui context is restored by end().
  ImDrawList* begin(int width, int height);
  /// Draws the frame into the bound framebuffer.
  void end();

 private:
  ImGuiContext* context_ = nullptr;
  ImGuiContext* previous_ = nullptr;
};

}  // namespace fires::render
