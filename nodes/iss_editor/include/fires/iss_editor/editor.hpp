// fires/iss_editor/editor.hpp — the iss_editor stage: drawn curves, pen events and commands in,
// edits of the ISS session (fires/geometry/iss/session.hpp) and diagnostics out. Plain structs (only
// the tool is the messages' enum), no ZeroMQ: the node's main converts and wires (docs/interaction.md
// is the contract).
//
// Single-stroke tools (insert, hole, mirror, delete, sharpness, select) act on each curve as it
// arrives. Multi-stroke tools collect first:
//   glue:  curve C1, curve C2, then two picks (one per half)      -> applied at the second pick
//   skin:  closed profiles (>= 2), then two open spines          -> applied at the second spine
//   align: one pick (the reference curve) and one curve (C_obj), either order -> applied at both
// A pick is a tap (a curve shorter than Params::tap_length, at its centroid) or a SelectNear
// command (the renderer sends the tip position when confirm is pressed). Confirm completes a tool
// whose inputs are complete, Cancel drops what was collected, a new tool drops it too, and
// Params::collect_timeout_s without progress drops it with a diagnostic.
//
// Params is the only home of the stage's defaults (the node declares its parameters from it).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "fires/geometry/iss/session.hpp"
#include "fires/msgs/messages.hpp"

namespace fires::iss_editor {

/// The tools are the messages' own enum (msgs/schemas/pen.fbs), so a tool from a PenEvent or a
/// Command is passed on as it is, with no second list to keep in step.
using Tool = msgs::Tool;
const char* tool_name(Tool t);

struct Params {
  double intersect = geometry::iss::IssTolerances{}.intersect;
  double snap = geometry::iss::IssTolerances{}.snap;
  bool snap_mode = geometry::iss::IssTolerances{}.snap_mode;
  double select_radius = geometry::iss::IssTolerances{}.select;
  double tap_length = 0.01;
  double collect_timeout_s = 60.0;
  std::string session;
  std::string autosave = "iss-session.json";
  int history = 200;

  /// Calls v(name, field, doc) for every parameter, in the order the node declares them.
  template <class V>
  void visit(V&& v) {
    v("intersect", intersect, "epsilon_int: a crossing or a curve end meets the network within this, m");
    v("snap", snap, "epsilon_snap: a crossing this close to a vertex is moved onto it (snap mode), m");
    v("snap_mode", snap_mode, "vertex snapping mode of curve insertion (thesis 5.2.1)");
    v("select_radius", select_radius, "a pick selects the nearest curve within this distance, m");
    v("tap_length", tap_length, "a curve shorter than this is a tap: a pick at its centroid, m");
    v("collect_timeout_s", collect_timeout_s, "a multi-stroke tool idle this long drops what it collected, s");
    v("session", session, "session file loaded at start (empty = start with an empty network)");
    v("autosave", autosave, "session file written after every applied edit (empty = never)");
    v("history", history, "undo steps kept (0 = unlimited)");
  }
  /// Throws std::invalid_argument naming the first bad value.
  void validate() const;
  geometry::iss::IssTolerances tolerances() const;
};

/// A smoothed curve as the curve smoother delivers it (SmoothedCurve), world frame, metres.
struct Curve {
  std::uint64_t stroke_id = 0;
  geometry::iss::Points points;
  bool sharp = false;
  Tool tool = Tool::None;
  std::int64_t end_ns = 0;
};

enum class Action { SelectTool, SelectNear, Confirm, Cancel, Undo, Redo, SetSharpness, Save, Load };

/// The Command vocabulary of docs/interaction.md §2 (fires.msgs.Command without transport fields).
struct Command {
  Command(Action a = Action::Confirm, Tool t = Tool::None) : action(a), tool(t) {}
  Action action = Action::Confirm;
  Tool tool = Tool::None;                ///< SelectTool
  std::optional<Eigen::Vector3d> point;  ///< SelectNear, SetSharpness (world frame, m)
  double radius = 0.0;                   ///< SelectNear (0 = Params::select_radius)
  double value = 1.0;                    ///< SetSharpness
  std::string path;                      ///< Save, Load ("" = Params::autosave)
  unsigned steps = 1;                    ///< Undo, Redo
};

enum class Severity { Info, Warning, Error };
struct Diagnostic {
  Severity severity = Severity::Info;
  /// "applied", "rejected:<rule>", "collecting", "cancelled", "timeout", "selected", "saved", "loaded", "ignored",
  /// "save_failed", "load_failed", "autosave_failed".
  std::string code;
  std::string text;
};

struct Outcome {
  bool network_changed = false;
  std::vector<Diagnostic> diagnostics;
};

class Editor {
 public:
  /// Loads Params::session when set. Throws std::invalid_argument (bad params) or
  /// geometry::iss::SessionError (the session file).
  explicit Editor(Params p);

  Outcome on_curve(const Curve& c, std::int64_t now_ns);
  Outcome on_command(const Command& c, std::int64_t now_ns);
  /// A ToolSelected pen event.
  Outcome on_tool_selected(Tool t, std::int64_t now_ns) { return on_command({Action::SelectTool, t}, now_ns); }
  /// The pen's cancel button (PenEvent Cancel): cancels what a multi-stroke tool collected, or
  /// undoes the last edit when nothing is collected (one button for both, docs/interaction.md §3).
  Outcome on_pen_cancel(std::int64_t now_ns) {
    return on_command(Command(collecting().empty() ? Action::Undo : Action::Cancel), now_ns);
  }
  /// Drops a multi-stroke tool's collection idle for collect_timeout_s.
  Outcome on_tick(std::int64_t now_ns);

  const geometry::iss::IssSession& session() const { return session_; }
  /// +1 per change of the network (applied edit, undo, redo, load).
  std::uint64_t revision() const { return revision_; }
  Tool tool() const { return tool_; }
  /// What the current multi-stroke tool holds, e.g. "glue: 2 curves, 1 of 2 halves" ("" = nothing).
  std::string collecting() const;
  std::optional<geometry::CurveId> selected() const { return selected_; }
  const Params& params() const { return p_; }

 private:
  struct Pick {
    Eigen::Vector3d point;
  };
  void clear_collection();
  Outcome apply(const geometry::iss::Operation& op, const std::string& what);
  Outcome on_curve_with(const Curve& c, Tool t, std::int64_t now_ns);
  Outcome collect(const Curve& c, Tool t, bool tap, std::int64_t now_ns);
  Outcome pick(const Eigen::Vector3d& point, double radius, std::int64_t now_ns);
  Outcome try_complete(bool confirmed);
  bool closed(const geometry::iss::Points& pts) const;
  void autosave(Outcome& out);

  Params p_;
  geometry::iss::IssSession session_;
  std::uint64_t revision_ = 0;
  Tool tool_ = Tool::Insert;
  std::optional<geometry::CurveId> selected_;
  // Collection of the current multi-stroke tool.
  std::vector<geometry::iss::CurveInput> curves_, profiles_, spines_;
  std::vector<Eigen::Vector3d> picks_;
  std::int64_t last_progress_ns_ = 0;
};

}  // namespace fires::iss_editor
