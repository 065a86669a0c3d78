#include "fires/pen_driver/buttons.hpp"

#include <cctype>
#include <cmath>
#include <stdexcept>

namespace fires::pen_driver {

namespace m = fires::msgs;

namespace {
constexpr int kCycleSize = static_cast<int>(sizeof kToolCycle / sizeof kToolCycle[0]);

std::vector<std::string> split_slots(const std::string& s) {
  std::vector<std::string> out(1);
  for (char c : s) {
    if (c == '/')
      out.emplace_back();
    else if (!std::isspace(static_cast<unsigned char>(c)))
      out.back() += c;
  }
  return out;
}

std::string tool_names() {
  std::string names;
  for (const auto t : m::EnumValuesTool())
    if (t != m::Tool::None) names += (names.empty() ? "" : ", ") + tool_name(t);
  return names;
}
}  // namespace

std::string tool_name(m::Tool t) {
  std::string s = m::EnumNameTool(t);
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s.empty() ? "?" : s;
}

std::optional<m::Tool> tool_from_name(const std::string& name) {
  for (const auto t : m::EnumValuesTool())
    if (tool_name(t) == name) return t;
  return std::nullopt;
}

ButtonMapper::Action ButtonMapper::parse_action(const std::string& a, const std::string& binding) {
  if (a.empty() || a == "none") return {};
  if (a == "stroke") return {Act::Stroke};
  if (a == "next_tool") return {Act::Next};
  if (a == "prev_tool") return {Act::Prev};
  if (a == "confirm") return {Act::Confirm};
  if (a == "cancel_or_undo") return {Act::CancelOrUndo};
  if (a == "undo") return {Act::Undo};
  if (a == "redo") return {Act::Redo};
  if (a == "mark_sharp") return {Act::MarkSharp};
  if (a.rfind("tool:", 0) == 0) {
    const auto t = tool_from_name(a.substr(5));
    if (!t || *t == m::Tool::None)
      throw std::invalid_argument("button_actions: unknown tool '" + a.substr(5) + "' in '" + binding + "' (" +
                                  tool_names() + ")");
    return {Act::Select, *t};
  }
  throw std::invalid_argument("button_actions: unknown action '" + a + "' in '" + binding +
                              "' (stroke, next_tool, prev_tool, tool:NAME, confirm, cancel_or_undo, undo, redo, "
                              "mark_sharp, none)");
}

ButtonMapper::ButtonMapper(const std::vector<std::string>& bindings, double long_press_s, m::Tool initial)
    : long_press_ns_(std::llround(long_press_s * 1e9)), tool_(initial) {
  if (bindings.size() > 4)
    throw std::invalid_argument("button_actions: the pen has 4 mode buttons, got " + std::to_string(bindings.size()) +
                                " bindings");
  if (!(long_press_s > 0) || !std::isfinite(long_press_s)) throw std::invalid_argument("long_press must be > 0 s");
  for (const auto& text : bindings) {
    const auto slots = split_slots(text);
    if (slots.size() > 3)
      throw std::invalid_argument("button_actions: '" + text + "' has more than three actions (SHORT/LONG/DRAWING)");
    Binding b;
    Action* slot[3] = {&b.short_press, &b.long_press, &b.drawing};
    for (std::size_t i = 0; i < slots.size(); ++i) *slot[i] = parse_action(slots[i], text);
    const bool stroke_elsewhere = b.long_press.act == Act::Stroke || b.drawing.act == Act::Stroke;
    if (stroke_elsewhere || (b.short_press.act == Act::Stroke && slots.size() > 1))
      throw std::invalid_argument(
          "button_actions: 'stroke' is a button's only action (the button is held while "
          "drawing), not '" +
          text + "'");
    bindings_.push_back(b);
  }
}

bool ButtonMapper::drawing() const {
  for (std::size_t i = 0; i < bindings_.size(); ++i)
    if (bindings_[i].short_press.act == Act::Stroke && press_[i].held) return true;
  return false;
}

void ButtonMapper::reset_buttons() {
  buttons_ = 0;
  for (auto& p : press_) p = {};
}

void ButtonMapper::fire(const Action& a, int button, std::vector<ButtonEvent>& out) {
  const auto bit = static_cast<std::uint8_t>(1u << button);
  auto emit = [&](m::PenEventKind k) { out.push_back({k, buttons_, bit, tool_}); };
  auto cycle = [&](int step) {
    int at = -1;
    for (int k = 0; k < kCycleSize; ++k)
      if (kToolCycle[k] == tool_) at = k;
    // A tool outside the cycle (Draw: nothing chosen yet) goes to the cycle's first or last tool.
    const int next = at < 0 ? (step > 0 ? 0 : kCycleSize - 1) : (at + step + kCycleSize) % kCycleSize;
    tool_ = kToolCycle[next];
    emit(m::PenEventKind::ToolSelected);
  };
  switch (a.act) {
    case Act::None:
    case Act::Stroke: break;  // handled by update()
    case Act::Next: cycle(+1); break;
    case Act::Prev: cycle(-1); break;
    case Act::Select:
      tool_ = a.tool;
      emit(m::PenEventKind::ToolSelected);
      break;
    case Act::Confirm: emit(m::PenEventKind::Confirm); break;
    case Act::CancelOrUndo: emit(m::PenEventKind::Cancel); break;
    case Act::Undo: emit(m::PenEventKind::Undo); break;
    case Act::Redo: emit(m::PenEventKind::Redo); break;
    case Act::MarkSharp: emit(m::PenEventKind::SharpCorner); break;
  }
}

std::vector<ButtonEvent> ButtonMapper::tick(std::int64_t now_ns) {
  std::vector<ButtonEvent> out;
  for (std::size_t i = 0; i < bindings_.size(); ++i) {
    Press& p = press_[i];
    if (p.held && !p.consumed && bindings_[i].long_press.act != Act::None && now_ns >= p.deadline_ns) {
      p.consumed = true;
      fire(bindings_[i].long_press, static_cast<int>(i), out);
    }
  }
  return out;
}

std::optional<std::int64_t> ButtonMapper::next_deadline() const {
  std::optional<std::int64_t> due;
  for (std::size_t i = 0; i < bindings_.size(); ++i) {
    const Press& p = press_[i];
    if (p.held && !p.consumed && bindings_[i].long_press.act != Act::None && (!due || p.deadline_ns < *due))
      due = p.deadline_ns;
  }
  return due;
}

std::vector<ButtonEvent> ButtonMapper::update(std::uint8_t buttons, std::int64_t now_ns) {
  // A long press that fell due before this packet happened before its change (the timer may be late).
  std::vector<ButtonEvent> out = tick(now_ns);
  const auto changed = static_cast<std::uint8_t>(buttons ^ buttons_);
  if (!changed) return out;
  buttons_ = buttons;
  out.push_back({m::PenEventKind::ButtonsChanged, buttons, changed, tool_});
  const bool was_drawing = drawing();
  for (std::size_t i = 0; i < bindings_.size(); ++i) {
    const auto bit = static_cast<std::uint8_t>(1u << i);
    if (!(changed & bit)) continue;
    const bool down = buttons & bit;
    const Binding& b = bindings_[i];
    Press& p = press_[i];
    const int button = static_cast<int>(i);
    if (b.short_press.act == Act::Stroke) {
      p.held = down;
      out.push_back({down ? m::PenEventKind::StrokeBegin : m::PenEventKind::StrokeEnd, buttons, bit, tool_});
      continue;
    }
    if (down) {
      p = {true, false, now_ns + long_press_ns_};
      if (was_drawing && b.drawing.act != Act::None) {
        p.consumed = true;
        fire(b.drawing, button, out);
      } else if (b.long_press.act == Act::None) {
        p.consumed = true;  // no long action to wait for: act on the press
        fire(b.short_press, button, out);
      }
    } else {
      if (p.held && !p.consumed) fire(b.short_press, button, out);
      p = {};
    }
  }
  return out;
}

}  // namespace fires::pen_driver
