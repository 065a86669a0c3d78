// fires/pen_driver/buttons.hpp — the pen's four mode buttons → stroke, tool and editing events
// (docs/interaction.md §3).
//
// Each button has a binding "SHORT[/LONG[/DRAWING]]" of actions:
//   SHORT    on a press shorter than long_press (on the press itself when the binding has no LONG,
//            so it reacts at once; else on the release, which is when a short press is known);
//   LONG     when the button has been held long_press (fired while it is still held);
//   DRAWING  on the press while a stroke button is held (instead of SHORT/LONG; the release then
//            does nothing). Without DRAWING, SHORT/LONG apply while drawing too.
// An empty slot or "none" does nothing. Actions: stroke (held while drawing: press = StrokeBegin,
// release = StrokeEnd; a binding of its own, "stroke" alone), next_tool, prev_tool, tool:NAME
// (ToolSelected), confirm (Confirm), cancel_or_undo (Cancel: the editor cancels what a
// multi-stroke tool collected, else undoes), undo (Undo), redo (Redo), mark_sharp (SharpCorner:
// the stroke being drawn is a crease), none. Tools are fires.msgs.Tool; the cycle of
// next_tool/prev_tool is kToolCycle.
//
// Default: [stroke, next_tool/prev_tool, confirm/tool:navigate/mark_sharp, cancel_or_undo/redo].
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "fires/msgs/pen_generated.h"

namespace fires::pen_driver {

/// The tools next_tool/prev_tool cycle through, in order (docs/interaction.md §3).
inline constexpr msgs::Tool kToolCycle[] = {
    msgs::Tool::Insert, msgs::Tool::Hole,   msgs::Tool::Glue,      msgs::Tool::Skin,   msgs::Tool::Mirror,
    msgs::Tool::Align,  msgs::Tool::Delete, msgs::Tool::Sharpness, msgs::Tool::Select, msgs::Tool::Navigate};

/// Lower-case name of a tool ("insert", "navigate", ...), as tool:NAME spells it.
std::string tool_name(msgs::Tool t);
/// The tool of a lower-case name; std::nullopt for an unknown name.
std::optional<msgs::Tool> tool_from_name(const std::string& name);

/// One event derived from the buttons: kind is ButtonsChanged, StrokeBegin, StrokeEnd,
/// ToolSelected, SharpCorner, Confirm, Cancel, Undo or Redo.
struct ButtonEvent {
  msgs::PenEventKind kind = msgs::PenEventKind::ButtonsChanged;
  std::uint8_t buttons = 0;
  /// The bits that changed (ButtonsChanged) or the button that caused the event.
  std::uint8_t changed = 0;
  /// The current tool after the event.
  msgs::Tool tool = msgs::Tool::Draw;
};

inline const std::vector<std::string> kDefaultButtonActions{"stroke", "next_tool/prev_tool",
                                                            "confirm/tool:navigate/mark_sharp", "cancel_or_undo/redo"};

class ButtonMapper {
 public:
  /// Throws std::invalid_argument naming an unknown action or tool, a misplaced stroke, more than
  /// 4 bindings, or long_press_s ≤ 0.
  explicit ButtonMapper(const std::vector<std::string>& bindings = kDefaultButtonActions, double long_press_s = 0.5,
                        msgs::Tool initial = msgs::Tool::Draw);
  /// New button state at now_ns (CLOCK_MONOTONIC); returns the long presses due by now, then
  /// ButtonsChanged and the events the change causes (nothing when unchanged).
  std::vector<ButtonEvent> update(std::uint8_t buttons, std::int64_t now_ns);
  /// The long presses due by now_ns (buttons held long_press_s without a new packet).
  std::vector<ButtonEvent> tick(std::int64_t now_ns);
  /// When the next long press falls due (a button with a LONG action is held), else nullopt.
  std::optional<std::int64_t> next_deadline() const;
  /// Forget the button state and pending presses (new connection); the tool is kept.
  void reset_buttons();
  msgs::Tool tool() const { return tool_; }
  std::uint8_t buttons() const { return buttons_; }
  bool drawing() const;

 private:
  enum class Act : std::uint8_t { None, Stroke, Next, Prev, Select, Confirm, CancelOrUndo, Undo, Redo, MarkSharp };
  struct Action {
    Act act = Act::None;
    msgs::Tool tool = msgs::Tool::None;  // Select
  };
  struct Binding {
    Action short_press, long_press, drawing;
  };
  struct Press {
    bool held = false;
    bool consumed = false;  // its action already fired (at the press, or the long press)
    std::int64_t deadline_ns = 0;
  };
  static Action parse_action(const std::string& a, const std::string& binding);
  void fire(const Action& a, int button, std::vector<ButtonEvent>& out);

  std::vector<Binding> bindings_;
  std::int64_t long_press_ns_;
  msgs::Tool tool_;
  std::uint8_t buttons_ = 0;
  Press press_[4];
};

}  // namespace fires::pen_driver
