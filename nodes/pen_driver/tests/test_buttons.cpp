// The pen's mode buttons → PenEvent kinds (fires/pen_driver/buttons.hpp, docs/interaction.md §3):
// every action of the default binding, short and long presses around the threshold, the actions
// while drawing, the tool cycle over fires.msgs.Tool, custom bindings and their errors.
#include <doctest/doctest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "fires/pen_driver/buttons.hpp"

using namespace fires::pen_driver;
using fires::msgs::PenEventKind;
using fires::msgs::Tool;

namespace {
constexpr std::int64_t kMs = 1'000'000;

/// The kinds of the events, ButtonsChanged left out ("ToolSelected Confirm ...").
std::string kinds(const std::vector<ButtonEvent>& ev) {
  std::string s;
  for (const auto& e : ev)
    if (e.kind != PenEventKind::ButtonsChanged) s += std::string(s.empty() ? "" : " ") + EnumNamePenEventKind(e.kind);
  return s;
}
}  // namespace

TEST_CASE("buttons: the default binding is the one docs/interaction.md §3 documents") {
  CHECK(kDefaultButtonActions == std::vector<std::string>{"stroke", "next_tool/prev_tool",
                                                          "confirm/tool:navigate/mark_sharp", "cancel_or_undo/redo"});
  ButtonMapper m;
  CHECK(m.tool() == Tool::Draw);
  CHECK_FALSE(m.next_deadline());
}

TEST_CASE("buttons: stroke button held while drawing") {
  ButtonMapper m;
  auto ev = m.update(0b0001, 0);
  REQUIRE(ev.size() == 2);
  CHECK(ev[0].kind == PenEventKind::ButtonsChanged);
  CHECK(ev[0].changed == 1);
  CHECK(ev[1].kind == PenEventKind::StrokeBegin);
  CHECK(ev[1].tool == Tool::Draw);
  CHECK(m.drawing());
  CHECK_FALSE(m.next_deadline());                    // the stroke button has no long press
  CHECK(kinds(m.update(0b0001, 10 * kMs)).empty());  // unchanged: nothing
  CHECK(kinds(m.update(0, 3000 * kMs)) == "StrokeEnd");
  CHECK_FALSE(m.drawing());
}

TEST_CASE("buttons: short press of button 1 = next tool at the release, long press = previous tool at 0.5 s") {
  ButtonMapper m;
  // A short press decides at the release (the press could still become long).
  CHECK(kinds(m.update(0b0010, 0)).empty());
  REQUIRE(m.next_deadline());
  CHECK(*m.next_deadline() == 500 * kMs);
  CHECK(kinds(m.tick(499 * kMs)).empty());
  auto ev = m.update(0, 499 * kMs);  // released 1 ms before the threshold: short
  CHECK(kinds(ev) == "ToolSelected");
  CHECK(ev.back().tool == Tool::Insert);  // Draw (nothing chosen) → the cycle's first tool
  CHECK(ev.back().changed == 0b0010);
  CHECK(m.tool() == Tool::Insert);
  CHECK_FALSE(m.next_deadline());
  // Long: fires while held, at the threshold; the release then does nothing.
  m.update(0b0010, 1000 * kMs);
  CHECK(kinds(m.tick(1499 * kMs)).empty());
  ev = m.tick(1500 * kMs);
  CHECK(kinds(ev) == "ToolSelected");
  CHECK(ev.back().tool == Tool::Navigate);   // previous of Insert wraps to the cycle's last
  CHECK(kinds(m.tick(2500 * kMs)).empty());  // once
  CHECK(kinds(m.update(0, 3000 * kMs)).empty());
  // A release packet that arrives after the threshold without a tick in between (late timer):
  // the long press happened first.
  m.update(0b0010, 4000 * kMs);
  ev = m.update(0, 4600 * kMs);
  REQUIRE(ev.size() == 2);
  CHECK(ev[0].kind == PenEventKind::ToolSelected);
  CHECK(ev[0].tool == Tool::Select);  // the previous tool of Navigate
  CHECK(ev[1].kind == PenEventKind::ButtonsChanged);
}

TEST_CASE("buttons: the tool cycle visits every tool of fires.msgs.Tool but None and Draw, both ways") {
  ButtonMapper m;
  std::vector<Tool> seen;
  std::int64_t t = 0;
  for (int i = 0; i < 11; ++i) {
    m.update(0b0010, t);
    const auto ev = m.update(0, t + 100 * kMs);
    REQUIRE(kinds(ev) == "ToolSelected");
    seen.push_back(ev.back().tool);
    t += 200 * kMs;
  }
  const std::vector<Tool> expected{Tool::Insert, Tool::Hole,     Tool::Glue,   Tool::Skin,
                                   Tool::Mirror, Tool::Align,    Tool::Delete, Tool::Sharpness,
                                   Tool::Select, Tool::Navigate, Tool::Insert};
  CHECK(seen == expected);
  for (Tool tl : fires::msgs::EnumValuesTool())
    if (tl != Tool::None && tl != Tool::Draw) CHECK(std::find(seen.begin(), seen.end(), tl) != seen.end());
  // Backwards from Insert, long presses.
  m.update(0b0010, t);
  CHECK(m.tick(t + 500 * kMs).back().tool == Tool::Navigate);
}

TEST_CASE("buttons: button 2 — short confirm, long tool:navigate, mark_sharp while drawing") {
  ButtonMapper m;
  m.update(0b0100, 0);
  CHECK(kinds(m.update(0, 200 * kMs)) == "Confirm");
  m.update(0b0100, 1000 * kMs);
  const auto ev = m.tick(1500 * kMs);
  CHECK(kinds(ev) == "ToolSelected");
  CHECK(ev.back().tool == Tool::Navigate);
  CHECK(m.tool() == Tool::Navigate);
  CHECK(kinds(m.update(0, 1600 * kMs)).empty());
  // While drawing: SharpCorner at the press, at once, and nothing at the release or the threshold.
  m.update(0b0001, 2000 * kMs);
  auto sharp = m.update(0b0101, 2300 * kMs);
  CHECK(kinds(sharp) == "SharpCorner");
  CHECK(sharp.back().changed == 0b0100);
  CHECK(sharp.back().buttons == 0b0101);
  CHECK_FALSE(m.next_deadline());
  CHECK(kinds(m.tick(3000 * kMs)).empty());
  CHECK(kinds(m.update(0b0001, 3100 * kMs)).empty());
  CHECK(kinds(m.update(0, 3200 * kMs)) == "StrokeEnd");
  // Pressed while drawing, released after the stroke: still only the SharpCorner.
  m.update(0b0001, 4000 * kMs);
  CHECK(kinds(m.update(0b0101, 4100 * kMs)) == "SharpCorner");
  CHECK(kinds(m.update(0b0100, 4200 * kMs)) == "StrokeEnd");
  CHECK(kinds(m.update(0, 4300 * kMs)).empty());
}

TEST_CASE("buttons: button 3 — short cancel_or_undo (Cancel), long redo; no DRAWING action: same while drawing") {
  ButtonMapper m;
  m.update(0b1000, 0);
  CHECK(kinds(m.update(0, 100 * kMs)) == "Cancel");
  m.update(0b1000, 1000 * kMs);
  CHECK(kinds(m.tick(1500 * kMs)) == "Redo");
  m.update(0, 1700 * kMs);
  m.update(0b0001, 2000 * kMs);  // drawing
  m.update(0b1001, 2100 * kMs);
  CHECK(kinds(m.update(0b0001, 2200 * kMs)) == "Cancel");
  // Next tool while drawing (button 1 has no DRAWING action either): the tool changes mid-stroke.
  m.update(0b0011, 2300 * kMs);
  CHECK(kinds(m.update(0b0001, 2400 * kMs)) == "ToolSelected");
}

TEST_CASE("buttons: reset forgets held buttons and pending long presses, keeps the tool") {
  ButtonMapper m;
  m.update(0b0010, 0);
  m.update(0, 100 * kMs);
  m.update(0b0011, 200 * kMs);
  REQUIRE(m.next_deadline());
  m.reset_buttons();
  CHECK_FALSE(m.next_deadline());
  CHECK_FALSE(m.drawing());
  CHECK(m.buttons() == 0);
  CHECK(m.tool() == Tool::Insert);
  CHECK(kinds(m.tick(1000 * kMs)).empty());
  CHECK(kinds(m.update(0b0001, 1100 * kMs)) == "StrokeBegin");  // a fresh press
}

TEST_CASE("buttons: custom bindings — every action name, empty slots, long_press, errors") {
  ButtonMapper m({"none", "tool:mirror", "undo/redo", "redo//undo"}, 0.25);
  CHECK(kinds(m.update(0b0001, 0)).empty());
  CHECK(kinds(m.update(0b0011, 0)) == "ToolSelected");  // no long action: on the press
  CHECK(m.tool() == Tool::Mirror);
  CHECK(kinds(m.update(0, 0)).empty());
  m.update(0b0100, 1000 * kMs);
  CHECK(kinds(m.tick(1250 * kMs)) == "Redo");  // long_press 0.25 s
  m.update(0, 1300 * kMs);
  m.update(0b0100, 2000 * kMs);
  CHECK(kinds(m.update(0, 2249 * kMs)) == "Undo");
  CHECK(kinds(m.update(0b1000, 3000 * kMs)) == "Redo");  // "redo//undo": empty LONG, so on the press
  m.update(0, 3100 * kMs);
  ButtonMapper all({"stroke", "confirm", "cancel_or_undo", "tool:draw/mark_sharp"});
  all.update(0b0010, 0);
  all.update(0b0100, 0);
  CHECK(kinds(all.update(0b0000, 0)).empty());
  all.update(0b1000, 0);
  CHECK(kinds(all.tick(500 * kMs)) == "SharpCorner");  // mark_sharp as a LONG action works outside a stroke too
  CHECK(tool_name(Tool::Navigate) == "navigate");
  CHECK(tool_from_name("sharpness") == Tool::Sharpness);
  CHECK_FALSE(tool_from_name("lasso"));

  using doctest::Contains;
  CHECK_THROWS_WITH_AS(ButtonMapper({"stroke", "tool:lasso"}), Contains("unknown tool 'lasso' in 'tool:lasso'"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(ButtonMapper({"jump"}), Contains("unknown action 'jump'"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(ButtonMapper({"confirm/stroke"}), Contains("'stroke' is a button's only action"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(ButtonMapper({"stroke/redo"}), Contains("'stroke' is a button's only action"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(ButtonMapper({"a/b/c/d"}), Contains("more than three actions"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(ButtonMapper({"stroke", "none", "none", "none", "none"}), Contains("4 mode buttons"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(ButtonMapper(kDefaultButtonActions, 0.0), Contains("long_press must be > 0 s"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(ButtonMapper({"tool:none"}), Contains("unknown tool 'none'"), std::invalid_argument);
}
