// fires/pen_driver/buttons.hpp — the pen's four mode buttons → stroke and tool events.
//
// Each button has an action: "stroke" (held while drawing: press = stroke begins, release =
// stroke ends), "next_tool" / "prev_tool" (cycle through the ISS tools of thesis §5 on press),
// "tool:NAME" (select NAME on press), "none". Default: [stroke, next_tool, prev_tool, tool:draw].
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace fires::pen_driver {

/// ISS tools (values match fires.msgs.Tool).
enum class Tool : std::uint8_t { None = 0, Draw = 1, Insert = 2, Hole = 3, Glue = 4, Skin = 5, Mirror = 6, Align = 7 };
const char* to_string(Tool t);

enum class ButtonEventKind : std::uint8_t { ButtonsChanged = 0, StrokeBegin = 1, StrokeEnd = 2, ToolSelected = 3 };

struct ButtonEvent {
  ButtonEventKind kind = ButtonEventKind::ButtonsChanged;
  std::uint8_t buttons = 0;
  std::uint8_t changed = 0;
  Tool tool = Tool::Draw;
};

class ButtonMapper {
 public:
  /// Throws std::invalid_argument naming an unknown action or tool, or more than 4 actions.
  explicit ButtonMapper(const std::vector<std::string>& actions = {"stroke", "next_tool", "prev_tool", "tool:draw"},
                        Tool initial = Tool::Draw);
  /// New button state; returns ButtonsChanged followed by the derived events (none when unchanged).
  std::vector<ButtonEvent> update(std::uint8_t buttons);
  /// Forget the button state (new connection); the tool is kept.
  void reset_buttons() { buttons_ = 0; }
  Tool tool() const { return tool_; }
  std::uint8_t buttons() const { return buttons_; }

 private:
  enum class Action { None, Stroke, Next, Prev, Select };
  struct Binding {
    Action action = Action::None;
    Tool tool = Tool::None;
  };
  std::vector<Binding> bindings_;
  Tool tool_;
  std::uint8_t buttons_ = 0;
};

}  // namespace fires::pen_driver
