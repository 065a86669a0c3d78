// The iss_editor stage without messages: single-stroke tools apply per curve (revision +1 per
// applied edit, rejected ones leave the network and revision alone), the multi-stroke state
// machines of docs/interaction.md (glue halves picked by taps or SelectNear, skin completing at
// the second spine, confirm/cancel/tool switch/timeout), undo/redo, sharpness, autosave and load.
#include <doctest/doctest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "fires/geometry/iss/select.hpp"
#include "fires/iss_editor/editor.hpp"

using namespace fires;
using namespace fires::iss_editor;
using Eigen::Vector3d;
using Pts = geometry::iss::Points;

namespace {
Pts path(const std::vector<Vector3d>& corners, double step = 0.002) {
  Pts out{corners.front()};
  for (std::size_t i = 1; i < corners.size(); ++i) {
    const int n = std::max(1, static_cast<int>(std::ceil((corners[i] - corners[i - 1]).norm() / step)));
    for (int k = 1; k <= n; ++k) out.push_back(corners[i - 1] + (corners[i] - corners[i - 1]) * (double(k) / n));
  }
  return out;
}
Pts circle(const Vector3d& c, double r, const Vector3d& a, const Vector3d& b) {
  Pts out;
  for (int k = 0; k <= 300; ++k) {
    const double t = 2 * M_PI * k / 300;
    out.push_back(c + r * (std::cos(t) * a + std::sin(t) * b));
  }
  return out;
}
Curve curve(Pts p, Tool t = Tool::Draw) { return Curve{1, std::move(p), false, t, 0}; }
Curve tap(const Vector3d& at, Tool t = Tool::Draw) { return curve({at, at + Vector3d(0.001, 0, 0)}, t); }
std::string codes(const Outcome& o) {
  std::string s;
  for (const auto& d : o.diagnostics) s += d.code + ";";
  return s;
}
struct Counts {
  std::size_t v, e, f;
  bool operator==(const Counts&) const = default;
};
Counts counts(const Editor& ed) {
  const auto& n = ed.session().network();
  REQUIRE(n.validate().ok);
  return {n.n_vertices(), n.n_edges(), n.n_faces()};
}
Params no_autosave() {
  Params p;
  p.autosave.clear();
  return p;
}
}  // namespace

TEST_CASE("Params: defaults from the ISS tolerances, every field documented, bad values refused") {
  Params p;
  std::vector<std::string> names;
  p.visit([&](const char* name, auto&, const char* doc) {
    CHECK(std::string(doc).size() > 10);
    names.emplace_back(name);
  });
  CHECK(names.size() == 9);
  CHECK(p.intersect == geometry::iss::IssTolerances{}.intersect);
  p.intersect = -1;
  CHECK_THROWS_AS(p.validate(), std::invalid_argument);
  CHECK_THROWS_AS(Editor{p}, std::invalid_argument);
}

TEST_CASE("insert: a boundary and two crossing curves, revision +1 per applied edit; a rule 1 violation is refused") {
  Editor ed(no_autosave());
  CHECK(ed.tool() == Tool::Insert);
  auto o = ed.on_curve(curve(path({{0, 0, 0.8}, {0.2, 0, 0.8}, {0.2, 0.2, 0.8}, {0, 0.2, 0.8}, {0, 0, 0.8}})), 0);
  CHECK(o.network_changed);
  CHECK(ed.revision() == 1);
  CHECK(counts(ed) == Counts{4, 4, 1});
  o = ed.on_curve(curve(path({{0, 0.1, 0.8}, {0.2, 0.1, 0.8}})), 0);
  CHECK(codes(o) == "applied;");
  CHECK(counts(ed) == Counts{6, 7, 2});
  o = ed.on_curve(curve(path({{0.1, 0, 0.8}, {0.1, 0.2, 0.8}})), 0);
  CHECK(ed.revision() == 3);
  CHECK(counts(ed) == Counts{9, 12, 4});
  // Both ends on the bottom side (rule 1): refused with the rule named, nothing changes.
  const std::string before = ed.session().to_json();
  const Pts arc = circle({0.05, 0, 0.8}, 0.03, {-1, 0, 0}, {0, 1, 0});
  o = ed.on_curve(curve(Pts(arc.begin(), arc.begin() + 151)), 0);
  CHECK_FALSE(o.network_changed);
  REQUIRE(o.diagnostics.size() == 1);
  CHECK(o.diagnostics[0].code == "rejected:rule1");
  CHECK(o.diagnostics[0].severity == Severity::Warning);
  CHECK(o.diagnostics[0].text.find("insert not applied") == 0);
  CHECK(ed.revision() == 3);
  CHECK(ed.session().to_json() == before);
  // Undo twice, redo once: each a new revision.
  Command undo2{Action::Undo};
  undo2.steps = 2;
  o = ed.on_command(undo2, 0);
  CHECK(codes(o) == "applied;applied;");
  CHECK(counts(ed) == Counts{4, 4, 1});
  ed.on_command({Action::Redo}, 0);
  CHECK(counts(ed) == Counts{6, 7, 2});
  CHECK(ed.revision() == 6);
  // A tap with insert does nothing; navigate ignores strokes.
  CHECK(codes(ed.on_curve(tap({0.1, 0.1, 0.8}), 0)) == "ignored;");
  CHECK(ed.on_curve(curve(path({{0, 0.05, 0.8}, {0.2, 0.05, 0.8}}), Tool::Navigate), 0).diagnostics.empty());
  CHECK(ed.tool() == Tool::Navigate);
  CHECK(ed.revision() == 6);
}

TEST_CASE("sharpness and select: a tap toggles the nearest curve; set_sharpness acts on the selected curve") {
  Editor ed(no_autosave());
  ed.on_curve(curve(path({{0, 0, 0}, {0.2, 0, 0}, {0.2, 0.2, 0}, {0, 0.2, 0}, {0, 0, 0}})), 0);
  ed.on_curve(curve(path({{0, 0.1, 0}, {0.2, 0.1, 0}})), 0);
  const auto id_of = [&](const Vector3d& p) {
    return geometry::iss::select_curve(ed.session().network(), p, ed.session().tolerances()).curve;
  };
  const auto mid = id_of({0.1, 0.1, 0});
  auto o = ed.on_curve(tap({0.1, 0.103, 0}, Tool::Sharpness), 0);
  CHECK(codes(o) == "applied;");
  CHECK(ed.session().network().curve(mid).sharpness == 1.0f);
  ed.on_curve(tap({0.1, 0.103, 0}, Tool::Sharpness), 0);
  CHECK(ed.session().network().curve(mid).sharpness == 0.0f);
  CHECK(codes(ed.on_command({Action::SelectTool, Tool::Select}, 0)) == "tool;");
  CHECK(codes(ed.on_curve(tap({0.1, 0.1, 0}), 0)) == "selected;");
  REQUIRE(ed.selected());
  CHECK(*ed.selected() == mid);
  Command c{Action::SetSharpness};
  c.value = 0.5;
  CHECK(codes(ed.on_command(c, 0)) == "applied;");
  CHECK(ed.session().network().curve(mid).sharpness == 0.5f);
  c.value = 2;
  CHECK(codes(ed.on_command(c, 0)) == "ignored;");
  // Delete by a tap: the middle curve goes, the faces merge.
  ed.on_command({Action::SelectTool, Tool::Delete}, 0);
  CHECK(codes(ed.on_curve(tap({0.1, 0.1, 0}), 0)) == "applied;");
  CHECK(ed.session().network().n_faces() == 1);
  CHECK_FALSE(ed.session().network().has_curve(mid));
}

TEST_CASE(
    "glue state machine: C1, C2, two halves picked by a tap and by SelectNear -> applied; confirm, cancel, "
    "timeout") {
  Editor ed(no_autosave());
  ed.on_curve(curve(circle({0, 0, 0}, 0.06, {1, 0, 0}, {0, 1, 0})), 0);
  ed.on_curve(curve(circle({0, 0, 0.15}, 0.06, {0, 1, 0}, {1, 0, 0})), 0);
  REQUIRE(ed.revision() == 2);
  ed.on_command({Action::SelectTool, Tool::Glue}, 0);
  const Curve c1 = curve(path({{0.06, 0, 0}, {0.06, 0, 0.15}}));
  const Curve c2 = curve(path({{-0.06, 0, 0}, {-0.06, 0, 0.15}}));
  // A pick before the curves is refused; confirm before completion says what is missing.
  CHECK(codes(ed.on_curve(tap({0, 0.06, 0}), 0)) == "ignored;");
  CHECK(codes(ed.on_curve(c1, 1'000'000'000)) == "collecting;");
  auto o = ed.on_command({Action::Confirm}, 0);
  REQUIRE(o.diagnostics.size() == 1);
  CHECK(o.diagnostics[0].text == "not complete yet (glue: 1 of 2 curves, 0 of 2 halves)");
  // Cancel drops the collection; a timeout does too.
  CHECK(codes(ed.on_command({Action::Cancel}, 0)) == "cancelled;");
  CHECK(ed.collecting().empty());
  ed.on_curve(c1, 0);
  CHECK(ed.on_tick(30'000'000'000).diagnostics.empty());
  CHECK(codes(ed.on_tick(61'000'000'000)) == "timeout;");
  CHECK(ed.collecting().empty());
  // Switching tools drops it as well.
  ed.on_curve(c1, 0);
  CHECK(codes(ed.on_command({Action::SelectTool, Tool::Insert}, 0)) == "cancelled;tool;");
  ed.on_command({Action::SelectTool, Tool::Glue}, 0);
  // The whole glue: curves, then a tap for the lower half and a SelectNear for the upper one.
  ed.on_curve(c1, 0);
  CHECK(codes(ed.on_curve(c2, 0)) == "collecting;");
  CHECK(codes(ed.on_curve(tap({0, 0.062, 0}), 0)) == "selected;");
  CHECK(ed.revision() == 2);
  Command near{Action::SelectNear};
  near.point = Vector3d(0, 0.063, 0.15);
  o = ed.on_command(near, 0);
  CHECK(codes(o) == "selected;applied;");
  CHECK(o.network_changed);
  CHECK(ed.revision() == 3);
  const auto st = ed.session().network().stats();
  CHECK(st.components == 1);
  CHECK(st.boundary_loops == 0);
  CHECK(st.euler_characteristic == 2);
  CHECK(ed.collecting().empty());
  // The pen's cancel button with nothing collected undoes: the two disks are back.
  CHECK(codes(ed.on_pen_cancel(0)) == "applied;");
  CHECK(ed.session().network().stats().components == 2);
  // With something collected it cancels instead.
  ed.on_curve(c1, 0);
  CHECK(codes(ed.on_pen_cancel(0)) == "cancelled;");
  CHECK(ed.session().network().stats().components == 2);
  // A curve stamped with another tool by the pen switches to it and drops the collection.
  ed.on_curve(c1, 0);
  CHECK(codes(ed.on_curve(tap({0, 0.06, 0}, Tool::Delete), 0)) == "cancelled;applied;");
  CHECK(ed.tool() == Tool::Delete);
  CHECK(ed.session().network().stats().components == 1);  // the lower disk is gone
}

TEST_CASE("skin state machine: closed profiles, then two open spines -> a tube at the second spine") {
  Editor ed(no_autosave());
  ed.on_command({Action::SelectTool, Tool::Skin}, 0);
  CHECK(codes(ed.on_curve(curve(path({{0.05, 0, 0}, {0.05, 0, 0.2}})), 0)) == "ignored;");  // spine too early
  for (double z : {0.0, 0.1, 0.2}) {
    CHECK(codes(ed.on_curve(curve(circle({0, 0, z}, 0.05, {1, 0, 0}, {0, 1, 0})), 0)) == "collecting;");
  }
  CHECK(ed.collecting() == "skin: 3 profiles, 0 of 2 spines");
  CHECK(codes(ed.on_curve(curve(path({{0.05, 0, -0.02}, {0.05, 0, 0.22}})), 0)) == "collecting;");
  const auto o = ed.on_curve(curve(path({{-0.05, 0, 0.23}, {-0.05, 0, -0.01}})), 0);
  CHECK(codes(o) == "applied;");
  const auto st = ed.session().network().stats();
  CHECK(st.boundary_loops == 2);
  CHECK(st.euler_characteristic == 0);
  CHECK(ed.revision() == 1);
}

TEST_CASE("autosave after every applied edit; a new editor loads it; save/load commands; bad file named") {
  const auto dir = std::filesystem::temp_directory_path() / ("iss_editor_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  Params p;
  p.autosave = (dir / "auto.json").string();
  {
    Editor ed(p);
    ed.on_curve(curve(path({{0, 0, 0}, {0.2, 0, 0}, {0.2, 0.2, 0}, {0, 0.2, 0}, {0, 0, 0}})), 0);
    ed.on_curve(curve(path({{0, 0.1, 0}, {0.2, 0.1, 0}})), 0);
    REQUIRE(std::filesystem::exists(p.autosave));
    Command save{Action::Save};
    save.path = (dir / "copy.json").string();
    CHECK(codes(ed.on_command(save, 0)) == "saved;");
  }
  Params q = no_autosave();
  q.session = p.autosave;
  Editor again(q);
  CHECK(counts(again) == Counts{6, 7, 2});
  Editor empty(no_autosave());
  Command load{Action::Load};
  load.path = (dir / "copy.json").string();
  auto o = empty.on_command(load, 0);
  CHECK(o.network_changed);
  CHECK(empty.revision() == 1);
  CHECK(counts(empty) == Counts{6, 7, 2});
  load.path = (dir / "missing.json").string();
  o = empty.on_command(load, 0);
  REQUIRE(o.diagnostics.size() == 1);
  CHECK(o.diagnostics[0].severity == Severity::Error);
  CHECK(o.diagnostics[0].text.find("missing.json") != std::string::npos);
  CHECK(counts(empty) == Counts{6, 7, 2});
  std::filesystem::remove_all(dir);
}
