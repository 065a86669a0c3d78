#include "fires/iss_editor/editor.hpp"

#include <cmath>
#include <stdexcept>

#include "fires/geometry/iss/select.hpp"

namespace fires::iss_editor {
namespace iss = geometry::iss;

const char* tool_name(Tool t) {
  switch (t) {
    case Tool::None: return "none";
    case Tool::Draw: return "draw";
    case Tool::Insert: return "insert";
    case Tool::Hole: return "hole";
    case Tool::Glue: return "glue";
    case Tool::Skin: return "skin";
    case Tool::Mirror: return "mirror";
    case Tool::Align: return "align";
    case Tool::Delete: return "delete";
    case Tool::Sharpness: return "sharpness";
    case Tool::Select: return "select";
    case Tool::Navigate: return "navigate";
  }
  return "unknown";
}

void Params::validate() const {
  const std::string t = tolerances().check();
  if (!t.empty()) throw std::invalid_argument(t);
  if (!(tap_length >= 0.0) || !std::isfinite(tap_length)) throw std::invalid_argument("tap_length must be >= 0 m");
  if (!(collect_timeout_s > 0.0)) throw std::invalid_argument("collect_timeout_s must be > 0 s");
  if (history < 0) throw std::invalid_argument("history must be >= 0");
}

iss::IssTolerances Params::tolerances() const {
  iss::IssTolerances t;
  t.intersect = intersect;
  t.snap = snap;
  t.snap_mode = snap_mode;
  t.select = select_radius;
  return t;
}

namespace {
double length(const iss::Points& p) {
  double l = 0;
  for (std::size_t i = 1; i < p.size(); ++i) l += (p[i] - p[i - 1]).norm();
  return l;
}
Eigen::Vector3d centroid(const iss::Points& p) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& x : p) c += x;
  return p.empty() ? c : Eigen::Vector3d(c / static_cast<double>(p.size()));
}
Diagnostic info(std::string code, std::string text) { return {Severity::Info, std::move(code), std::move(text)}; }
Diagnostic warn(std::string code, std::string text) { return {Severity::Warning, std::move(code), std::move(text)}; }
std::string num(std::size_t n) { return std::to_string(n); }
}  // namespace

Editor::Editor(Params p) : p_(std::move(p)) {
  p_.validate();
  session_ = p_.session.empty() ? iss::IssSession(p_.tolerances()) : iss::IssSession::load(p_.session);
  session_.set_history_limit(static_cast<std::size_t>(p_.history));
}

bool Editor::closed(const iss::Points& pts) const {
  return pts.size() >= 3 && (pts.front() - pts.back()).norm() <= p_.intersect && length(pts) >= 6 * p_.intersect;
}

void Editor::clear_collection() {
  curves_.clear();
  profiles_.clear();
  spines_.clear();
  picks_.clear();
}

std::string Editor::collecting() const {
  switch (tool_) {
    case Tool::Glue:
      if (curves_.empty() && picks_.empty()) return "";
      return "glue: " + num(curves_.size()) + " of 2 curves, " + num(picks_.size()) + " of 2 halves";
    case Tool::Skin:
      if (profiles_.empty() && spines_.empty()) return "";
      return "skin: " + num(profiles_.size()) + " profiles, " + num(spines_.size()) + " of 2 spines";
    case Tool::Align:
      if (curves_.empty() && picks_.empty()) return "";
      return std::string("align: ") + (picks_.empty() ? "no" : "a") + " reference curve, " +
             (curves_.empty() ? "no" : "the") + " objective curve";
    default: return "";
  }
}

void Editor::autosave(Outcome& out) {
  if (!out.network_changed || p_.autosave.empty()) return;
  try {
    session_.save(p_.autosave);
  } catch (const std::exception& e) {
    out.diagnostics.push_back({Severity::Error, "autosave_failed", e.what()});
  }
}

Outcome Editor::apply(const iss::Operation& op, const std::string& what) {
  Outcome out;
  const iss::OpOutcome r = session_.apply(op);
  if (r.applied) {
    ++revision_;
    out.network_changed = true;
    const auto& n = session_.network();
    out.diagnostics.push_back(info("applied", what + ": " + r.text + " (now " + num(n.n_vertices()) + " vertices, " +
                                                  num(n.n_edges()) + " edges, " + num(n.n_faces()) + " faces)"));
    autosave(out);
  } else {
    out.diagnostics.push_back(warn("rejected:" + r.rule, what + " not applied: " + r.text));
  }
  return out;
}

Outcome Editor::on_curve(const Curve& c, std::int64_t now_ns) {
  const Tool t = (c.tool == Tool::None || c.tool == Tool::Draw) ? tool_ : c.tool;
  if (t == tool_) return on_curve_with(c, t, now_ns);
  // The stroke carries a tool the pen selected: it becomes the current one.
  const std::string dropped = collecting();
  clear_collection();
  tool_ = t;
  Outcome out = on_curve_with(c, t, now_ns);
  if (!dropped.empty()) out.diagnostics.insert(out.diagnostics.begin(), warn("cancelled", "dropped " + dropped));
  return out;
}

Outcome Editor::on_curve_with(const Curve& c, Tool t, std::int64_t now_ns) {
  const bool tap = length(c.points) < p_.tap_length;
  if (c.points.empty()) return {false, {warn("ignored", "an empty curve arrived; draw it again")}};
  const iss::CurveInput in(c.points, c.sharp);
  switch (t) {
    case Tool::Navigate: return {};
    case Tool::None:
    case Tool::Draw:
    case Tool::Insert:
    case Tool::Hole:
    case Tool::Mirror: {
      if (tap)
        return {false,
                {warn("ignored", std::string(tool_name(t)) + " needs a drawn curve; this stroke was a tap " +
                                     "(shorter than " + std::to_string(p_.tap_length * 1000) + " mm)")}};
      if (t == Tool::Hole) return apply(iss::HoleOp{in, {}}, "hole");
      if (t == Tool::Mirror) return apply(iss::MirrorOp{in, {}}, "mirror");
      return apply(iss::InsertOp{in, {}}, "insert");
    }
    case Tool::Delete:
    case Tool::Sharpness:
    case Tool::Select: {
      // A tap picks at its centroid, a drawn stroke at its middle point.
      const Eigen::Vector3d at = tap ? centroid(c.points) : c.points[c.points.size() / 2];
      if (t == Tool::Select) return pick(at, 0.0, now_ns);
      if (t == Tool::Delete) return apply(iss::DeleteOp{at}, "delete");
      double value = 1.0;
      try {
        const auto s = iss::select_curve(session_.network(), at, session_.tolerances());
        value = session_.network().curve(s.curve).sharpness > 0.5f ? 0.0 : 1.0;
      } catch (const iss::IssRejection&) {
      }
      return apply(iss::SharpnessOp{at, value}, value > 0.5 ? "mark sharp" : "mark smooth");
    }
    case Tool::Glue:
    case Tool::Skin:
    case Tool::Align:
      if (tap) return pick(centroid(c.points), 0.0, now_ns);
      return collect(c, t, tap, now_ns);
  }
  return {};
}

Outcome Editor::collect(const Curve& c, Tool t, bool, std::int64_t now_ns) {
  last_progress_ns_ = now_ns;
  const iss::CurveInput in(c.points, c.sharp);
  Outcome out;
  if (t == Tool::Glue) {
    if (curves_.size() == 2)
      return {false, {warn("ignored", "glue already has its two curves; tap (or point and confirm) near each half")}};
    curves_.push_back(in);
    out.diagnostics.push_back(
        info("collecting", curves_.size() == 1 ? "glue: curve C1 kept; draw C2, the curve that separates the halves"
                                               : "glue: C2 kept; now tap near the border piece of each half"));
  } else if (t == Tool::Skin) {
    if (closed(c.points)) {
      if (!spines_.empty()) {
        clear_collection();
        return {false,
                {warn("cancelled",
                      "skin: a profile after a spine; draw the profiles first, then two spines — "
                      "start again")}};
      }
      profiles_.push_back(in);
      out.diagnostics.push_back(
          info("collecting", "skin: profile " + num(profiles_.size()) + " kept; draw another profile or the spines"));
    } else {
      if (profiles_.size() < 2) {
        out.diagnostics.push_back(
            warn("ignored", "skin: draw at least two closed profiles before the spines (this curve is open)"));
        return out;
      }
      spines_.push_back(in);
      if (spines_.size() < 2)
        out.diagnostics.push_back(info("collecting", "skin: spine 1 kept; draw the second spine"));
    }
  } else {  // Align
    curves_.assign(1, in);
    out.diagnostics.push_back(
        info("collecting", picks_.empty() ? "align: objective curve kept; tap near the network curve it matches"
                                          : "align: objective curve kept"));
  }
  auto done = try_complete(false);
  out.network_changed = done.network_changed;
  for (auto& d : done.diagnostics) out.diagnostics.push_back(std::move(d));
  return out;
}

Outcome Editor::pick(const Eigen::Vector3d& point, double radius, std::int64_t now_ns) {
  iss::IssTolerances tol = session_.tolerances();
  if (radius > 0) tol.select = radius;
  iss::Selection s;
  try {
    s = iss::select_curve(session_.network(), point, tol);
  } catch (const iss::IssRejection& e) {
    return {false, {warn("rejected:" + e.rule(), std::string("pick: ") + e.what())}};
  }
  selected_ = s.curve;
  if (tool_ == Tool::Glue || tool_ == Tool::Align) {
    if (tool_ == Tool::Glue && curves_.size() < 2)
      return {false, {warn("ignored", "glue: draw C1 and C2 before picking the halves")}};
    last_progress_ns_ = now_ns;
    if (tool_ == Tool::Align)
      picks_.assign(1, point);
    else
      picks_.push_back(point);
    Outcome out;
    out.diagnostics.push_back(info("selected", "picked curve " + std::to_string(s.curve) + " (" +
                                                   std::to_string(std::lround(s.distance * 1000)) + " mm away)"));
    auto done = try_complete(false);
    out.network_changed = done.network_changed;
    for (auto& d : done.diagnostics) out.diagnostics.push_back(std::move(d));
    return out;
  }
  return {false, {info("selected", "selected curve " + std::to_string(s.curve))}};
}

Outcome Editor::try_complete(bool confirmed) {
  Outcome out;
  if (tool_ == Tool::Glue && curves_.size() == 2 && picks_.size() == 2) {
    iss::GlueOp op;
    op.input.c1 = curves_[0];
    op.input.c2 = curves_[1];
    op.input.halves = {picks_[0], picks_[1]};
    clear_collection();
    return apply(op, "glue");
  }
  if (tool_ == Tool::Skin && spines_.size() == 2) {
    iss::SkinOp op;
    op.input.profiles = profiles_;
    op.input.spines = {spines_[0], spines_[1]};
    clear_collection();
    return apply(op, "skin");
  }
  if (tool_ == Tool::Align && curves_.size() == 1 && picks_.size() == 1) {
    iss::AlignOp op{picks_[0], curves_[0].points};
    clear_collection();
    return apply(op, "align");
  }
  if (confirmed) {
    const std::string c = collecting();
    out.diagnostics.push_back(warn("ignored", c.empty() ? std::string("nothing to confirm with ") + tool_name(tool_)
                                                        : "not complete yet (" + c + ")"));
  }
  return out;
}

Outcome Editor::on_command(const Command& c, std::int64_t now_ns) {
  switch (c.action) {
    case Action::SelectTool: {
      Outcome out;
      const std::string dropped = collecting();
      clear_collection();
      if (!dropped.empty()) out.diagnostics.push_back(warn("cancelled", "dropped " + dropped));
      tool_ = (c.tool == Tool::None || c.tool == Tool::Draw) ? Tool::Insert : c.tool;
      out.diagnostics.push_back(info("tool", std::string("tool: ") + tool_name(tool_)));
      return out;
    }
    case Action::SelectNear:
      if (!c.point) return {false, {warn("ignored", "select_near needs a point")}};
      return pick(*c.point, c.radius, now_ns);
    case Action::Confirm: return try_complete(true);
    case Action::Cancel: {
      const std::string dropped = collecting();
      clear_collection();
      return {false, {info("cancelled", dropped.empty() ? "nothing to cancel" : "cancelled " + dropped)}};
    }
    case Action::Undo:
    case Action::Redo: {
      Outcome out;
      const unsigned steps = c.steps == 0 ? 1 : c.steps;
      const bool undo = c.action == Action::Undo;
      for (unsigned i = 0; i < steps; ++i) {
        auto r = undo ? apply(iss::UndoOp{}, "undo") : apply(iss::RedoOp{}, "redo");
        out.network_changed |= r.network_changed;
        for (auto& d : r.diagnostics) out.diagnostics.push_back(std::move(d));
        if (!r.network_changed) break;
      }
      return out;
    }
    case Action::SetSharpness: {
      Eigen::Vector3d at = Eigen::Vector3d::Zero();
      if (c.point) {
        at = *c.point;
      } else if (selected_ && session_.network().curves().count(*selected_)) {
        // The point of the selected curve: its first edge's middle polyline point.
        const auto& n = session_.network();
        for (geometry::EdgeIndex e = 0; e < n.n_edges(); ++e)
          if (n.edge(e).curve == *selected_) {
            const auto& pts = n.edge_polyline(e).points;
            at = pts[pts.size() / 2];
            break;
          }
      } else {
        return {false, {warn("ignored", "set_sharpness: select a curve first or give a point")}};
      }
      if (!(c.value >= 0.0 && c.value <= 1.0))
        return {false, {warn("ignored", "set_sharpness: the value must be between 0 and 1")}};
      return apply(iss::SharpnessOp{at, c.value}, "sharpness");
    }
    case Action::Save: {
      const std::string path = c.path.empty() ? p_.autosave : c.path;
      if (path.empty()) return {false, {warn("save_failed", "save: no path given and no autosave file configured")}};
      try {
        session_.save(path);
      } catch (const std::exception& e) {
        return {false, {{Severity::Error, "save_failed", e.what()}}};
      }
      return {false, {info("saved", "session saved to " + path)}};
    }
    case Action::Load: {
      const std::string path = c.path.empty() ? p_.autosave : c.path;
      try {
        auto s = iss::IssSession::load(path);
        s.set_history_limit(static_cast<std::size_t>(p_.history));
        session_ = std::move(s);
      } catch (const std::exception& e) {
        return {false, {{Severity::Error, "load_failed", e.what()}}};
      }
      clear_collection();
      selected_.reset();
      ++revision_;
      return {true, {info("loaded", "session loaded from " + path)}};
    }
  }
  return {};
}

Outcome Editor::on_tick(std::int64_t now_ns) {
  const std::string c = collecting();
  if (c.empty() || static_cast<double>(now_ns - last_progress_ns_) * 1e-9 < p_.collect_timeout_s) return {};
  clear_collection();
  return {false,
          {warn("timeout", "dropped " + c + " after " + std::to_string(std::lround(p_.collect_timeout_s)) +
                               " s without a new stroke; start the tool again")}};
}

}  // namespace fires::iss_editor
