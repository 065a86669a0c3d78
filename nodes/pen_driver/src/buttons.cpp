#include "fires/pen_driver/buttons.hpp"

#include <stdexcept>

namespace fires::pen_driver {

namespace {
constexpr Tool kCycle[] = {Tool::Draw, Tool::Insert, Tool::Hole, Tool::Glue, Tool::Skin, Tool::Mirror, Tool::Align};
constexpr int kTools = 7;
}  // namespace

const char* to_string(Tool t) {
  switch (t) {
    case Tool::None: return "none";
    case Tool::Draw: return "draw";
    case Tool::Insert: return "insert";
    case Tool::Hole: return "hole";
    case Tool::Glue: return "glue";
    case Tool::Skin: return "skin";
    case Tool::Mirror: return "mirror";
    case Tool::Align: return "align";
  }
  return "?";
}

ButtonMapper::ButtonMapper(const std::vector<std::string>& actions, Tool initial) : tool_(initial) {
  if (actions.size() > 4)
    throw std::invalid_argument("button_actions: the pen has 4 mode buttons, got " + std::to_string(actions.size()) +
                                " actions");
  for (const auto& a : actions) {
    Binding b;
    if (a == "none")
      b.action = Action::None;
    else if (a == "stroke")
      b.action = Action::Stroke;
    else if (a == "next_tool")
      b.action = Action::Next;
    else if (a == "prev_tool")
      b.action = Action::Prev;
    else if (a.rfind("tool:", 0) == 0) {
      b.action = Action::Select;
      const auto name = a.substr(5);
      bool found = false;
      for (Tool t : kCycle)
        if (name == to_string(t)) {
          b.tool = t;
          found = true;
        }
      if (!found)
        throw std::invalid_argument("button_actions: unknown tool '" + name +
                                    "' (draw, insert, hole, glue, skin, mirror, align)");
    } else {
      throw std::invalid_argument("button_actions: unknown action '" + a +
                                  "' (stroke, next_tool, prev_tool, tool:NAME, none)");
    }
    bindings_.push_back(b);
  }
}

std::vector<ButtonEvent> ButtonMapper::update(std::uint8_t buttons) {
  std::vector<ButtonEvent> out;
  const auto changed = static_cast<std::uint8_t>(buttons ^ buttons_);
  if (!changed) return out;
  const auto pressed = static_cast<std::uint8_t>(changed & buttons);
  buttons_ = buttons;
  out.push_back({ButtonEventKind::ButtonsChanged, buttons, changed, tool_});
  for (std::size_t i = 0; i < bindings_.size(); ++i) {
    const auto bit = static_cast<std::uint8_t>(1u << i);
    if (!(changed & bit)) continue;
    const bool down = pressed & bit;
    const Binding& b = bindings_[i];
    auto index_of = [&] {
      for (int k = 0; k < kTools; ++k)
        if (kCycle[k] == tool_) return k;
      return 0;
    };
    switch (b.action) {
      case Action::Stroke:
        out.push_back({down ? ButtonEventKind::StrokeBegin : ButtonEventKind::StrokeEnd, buttons, changed, tool_});
        break;
      case Action::Next:
        if (down) {
          tool_ = kCycle[(index_of() + 1) % kTools];
          out.push_back({ButtonEventKind::ToolSelected, buttons, changed, tool_});
        }
        break;
      case Action::Prev:
        if (down) {
          tool_ = kCycle[(index_of() + kTools - 1) % kTools];
          out.push_back({ButtonEventKind::ToolSelected, buttons, changed, tool_});
        }
        break;
      case Action::Select:
        if (down) {
          tool_ = b.tool;
          out.push_back({ButtonEventKind::ToolSelected, buttons, changed, tool_});
        }
        break;
      case Action::None: break;
    }
  }
  return out;
}

}  // namespace fires::pen_driver
