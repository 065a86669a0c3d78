// fires/geometry/iss/session.hpp — an ISS work session: the network, its thresholds, every tool
// as a transactional operation, undo/redo, and versioned JSON session files.
//
// apply() runs one operation: applied whole (the network replaced, the previous one pushed on
// the undo stack, the redo stack cleared) or rejected with a rule code and a sentence, the
// network untouched. Undo/redo restore the exact previous networks (snapshots), so undoing any
// sequence gives the initial session file byte for byte and redo replays it.
//
// Session file (JSON, `version` 1): {"format": "fires-iss-session", "version": 1,
// "tolerances": {...every IssTolerances field...}, "network": {"next_curve_id", "curves":
// [{"id", "sharpness", "kind"}], "vertices": [{"p": [x, y, z], "corner"}], "edges": [{"v": [a, b],
// "curve", "points": [[x, y, z], ...], "params": [...]}], "faces": [[entry, ...]]}} with face
// entries i (edge i forwards) or -(i+1) (backwards). Doubles are written in their shortest
// round-trip form, so save → load → save is byte-identical and lossless. The undo history is not
// saved: a loaded session starts without one. Loading checks the format, refuses newer versions,
// and validates the network (invariants 1–4 of §3.3): every problem is one SessionError sentence
// naming the file.
#pragma once

#include <cstdint>
#include <deque>
#include <optional>
#include <stdexcept>
#include <string>
#include <variant>

#include "fires/geometry/iss/align.hpp"
#include "fires/geometry/iss/glue.hpp"
#include "fires/geometry/iss/insert.hpp"
#include "fires/geometry/iss/skin.hpp"
#include "fires/geometry/polyline_mesh.hpp"

namespace fires::geometry::iss {

inline constexpr int kSessionFormatVersion = 1;

/// A bad, unreadable or future-version session file; what() is one sentence naming the file.
class SessionError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// ---- operations (what a script entry or an editor command carries) ---------------------------
struct InsertOp {
  CurveInput curve;
  std::optional<bool> snap;
};
struct HoleOp {
  CurveInput curve;
  std::optional<bool> snap;
};
struct MirrorOp {
  CurveInput curve;  ///< the half curve
  std::optional<bool> snap;
};
struct DeleteOp {
  Eigen::Vector3d near = Eigen::Vector3d::Zero();  ///< selects the nearest curve
};
struct SharpnessOp {
  Eigen::Vector3d near = Eigen::Vector3d::Zero();
  double value = 1.0;
};
struct GlueOp {
  GlueInput input;
  std::optional<bool> snap;
};
struct SkinOp {
  SkinInput input;
};
struct AlignOp {
  Eigen::Vector3d reference_near = Eigen::Vector3d::Zero();  ///< selects C_ref
  Points points;                                             ///< C_obj
};
struct UndoOp {};
struct RedoOp {};
using Operation =
    std::variant<InsertOp, HoleOp, MirrorOp, DeleteOp, SharpnessOp, GlueOp, SkinOp, AlignOp, UndoOp, RedoOp>;

/// "insert", "hole", "mirror", "delete", "sharpness", "glue", "skin", "align", "undo", "redo".
const char* operation_name(const Operation& op);

struct OpOutcome {
  bool applied = false;
  std::string op;
  /// Rejected: the rule code (rejection.hpp) and the sentence; applied: rule empty, text a
  /// one-line summary of what changed.
  std::string rule;
  std::string text;
  /// The curve the operation created or changed (0 when none).
  CurveId curve = 0;
  /// Alignment: the result's numbers (the network in it is not kept).
  std::optional<AlignResult> alignment;
};

class IssSession {
 public:
  explicit IssSession(IssTolerances tolerances = {});
  /// Throws SessionError when the tolerances fail IssTolerances::check().
  IssSession(PolylineMesh network, IssTolerances tolerances);

  const PolylineMesh& network() const { return network_; }
  const IssTolerances& tolerances() const { return tolerances_; }
  /// +1 per applied operation (undo and redo included); not saved in the session file.
  std::uint64_t revision() const { return revision_; }

  OpOutcome apply(const Operation& op);

  bool can_undo() const { return !undo_.empty(); }
  bool can_redo() const { return !redo_.empty(); }
  std::size_t undo_depth() const { return undo_.size(); }
  /// At most this many undo steps are kept (oldest dropped); 0 = unlimited. Default 200.
  void set_history_limit(std::size_t limit);

  /// The session file text (see above); deterministic.
  std::string to_json() const;
  /// Parses a session file's text; `source` names it in errors ("FILE: ..."). Throws SessionError.
  static IssSession from_json(const std::string& text, const std::string& source);
  /// Atomic write (temporary file + rename). Throws SessionError naming the path.
  void save(const std::string& path) const;
  /// Throws SessionError: missing or unreadable file, not JSON, wrong format, newer version,
  /// missing or ill-typed fields, a network that fails validate().
  static IssSession load(const std::string& path);

 private:
  PolylineMesh network_;
  IssTolerances tolerances_;
  std::deque<PolylineMesh> undo_, redo_;
  std::size_t history_limit_ = 200;
  std::uint64_t revision_ = 0;
};

}  // namespace fires::geometry::iss
