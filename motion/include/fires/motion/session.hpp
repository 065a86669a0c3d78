// fires/motion/session.hpp — a scripted drawing session: strokes a person draws with the smart pen
// on the surface of a known object, compiled into the PenMotion the pen simulator and the
// synthetic cameras play (thesis §3.2, §7.2: the object is acquired by drawing style lines on it).
//
// A session file (YAML, docs/sessions.md) names the object (its analytic ground truth), the hand
// (pen tilt, tremor, end offsets, speed, lift), a fixed stroke budget and the strokes: per stroke
// the waypoints of the aimed path in the object frame (projected onto the surface, so a stroke is
// a curve on the object) and the pen's button actions by their docs/interaction.md names.
//
//   using namespace fires::motion;
//   Session s = Session::load("config/sessions/charger.yaml");
//   CompiledSession c = compile_session(s);          // c.motion plays it; c.strokes[i] times it
//   PenMotion m = PenMotion::from_spec("config/sessions/charger.yaml");   // the same motion
//
// The hand model (all seeded by `seed`, so a session is one fixed motion):
// - the pen is tilted: its axis (tip → LEDs) is `hand.axis`, wobbling by up to `hand.wobble`
//   radians at 0.1–0.3 Hz;
// - between strokes it retreats `hand.lift` metres along its axis, travels above the object
//   (pen up) and approaches the next start along its axis;
// - physiological tremor: three sinusoids of random direction and phase with frequencies in
//   `hand.tremor_hz` (8–12 Hz), together `hand.tremor_rms` metres RMS, added to the tip all the time;
// - each stroke starts and ends `hand.end_offset` (1–3 mm) off the aimed point, in a random direction
//   along the surface, blended over the first/last 20 mm of the stroke;
// - strokes follow a minimum-jerk time law at `hand.speed` m/s on average (at rest at both ends).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "fires/motion/motion.hpp"

namespace fires::motion {

/// A triangle mesh of plain arrays (vertices in metres, world frame).
struct TruthMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int, 3>> triangles;
};

/// The analytic ground truth of a session's object, in the world frame.
class TruthShape {
 public:
  virtual ~TruthShape() = default;
  /// Signed distance to the object's surface (negative inside), m.
  virtual double signed_distance(const Eigen::Vector3d& p) const = 0;
  /// The closest point of the surface to p.
  virtual Eigen::Vector3d closest_point(const Eigen::Vector3d& p) const = 0;
  /// Outward unit normal at a surface point (or the gradient direction of the distance near it).
  virtual Eigen::Vector3d normal(const Eigen::Vector3d& p) const = 0;
  /// A dense triangulation of the part of the surface the session encloses, edges ≈ `spacing` m.
  virtual TruthMesh enclosed_mesh(double spacing) const = 0;
  /// Whether a surface point belongs to the enclosed part.
  virtual bool enclosed(const Eigen::Vector3d& p) const = 0;
};

/// A box with rounded edges and corners: the points at distance `radius` from the inner box of
/// half extents `half_extents` centred on `center` (axis-aligned in the world frame). The enclosed
/// part is the half-space side (p − center)·n ≥ enclosed_offset, n = the unit enclosed_normal (e.g.
/// the upper part above a cut). Throws std::invalid_argument for non-positive sizes or a zero normal.
std::shared_ptr<const TruthShape> make_rounded_box(const Eigen::Vector3d& center, const Eigen::Vector3d& half_extents,
                                                   double radius, const Eigen::Vector3d& enclosed_normal,
                                                   double enclosed_offset = 0.0);

/// A bottle of revolution, optionally with a handle (thesis Figs. 7.4, 7.5, 7.10). The body: the
/// points at distance ≤ r(h) from the axis through `base` along the unit `axis` (up), for heights
/// 0 ≤ h ≤ H (flat caps at both ends), r the monotone cubic (Fritsch–Carlson) interpolant of the
/// `profile` knots [h, r] (h from 0 up to H, increasing; r > 0). The handle: a torus whose centre
/// circle (radius `handle_radius`) lies in the plane of the axis and `handle_direction`, centred at
/// height `handle_height` and distance `handle_offset` from the axis, tube radius `tube_radius`;
/// the object is the union. The enclosed part: the body's side for h in `enclosed_heights`, outside
/// the handle, and the handle's surface outside the body.
struct BottleSpec {
  Eigen::Vector3d base = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis = {0, -1, 0};
  std::vector<std::array<double, 2>> profile;
  std::array<double, 2> enclosed_heights = {0, 0};
  bool handle = false;
  Eigen::Vector3d handle_direction = {1, 0, 0};
  double handle_height = 0, handle_offset = 0, handle_radius = 0, tube_radius = 0;
  /// r(h), m (the interpolant the shape uses).
  double radius_at(double h) const;
};
/// Throws std::invalid_argument for a bad profile (fewer than 2 knots, not from height 0,
/// heights not increasing, radii ≤ 0), enclosed heights outside it, or a bad handle.
std::shared_ptr<const TruthShape> make_bottle(const BottleSpec& spec);

/// The hand holding the pen.
struct HandModel {
  Eigen::Vector3d axis = {0.15, -0.85, -0.5};         ///< pen axis tip → LEDs, world (normalised on use)
  double wobble = 0.05;                               ///< slow axis wobble amplitude, rad
  double tremor_rms = 0.0002;                         ///< m (physiological: 0.1–0.3 mm)
  std::array<double, 2> tremor_hz = {8, 12};          ///< frequency band of the tremor components
  std::array<double, 2> end_offset = {0.001, 0.003};  ///< stroke ends this far off the aimed point, m
  double speed = 0.12;                                ///< mean drawing speed, m/s
  double lift = 0.03;                                 ///< retreat/approach distance along the axis, m
  double dwell = 0.15;                                ///< rest on the surface before pressing / after releasing, s
  double hover = 0.3;                                 ///< rest above the next start (button presses happen here), s
};

/// A pen action by its docs/interaction.md name.
enum class PenAction { NextTool, PrevTool, Confirm, CancelOrUndo, Redo, MarkSharp };
/// "next_tool", "prev_tool", "confirm", "cancel_or_undo", "redo", "mark_sharp".
const char* pen_action_name(PenAction a);

/// The button mapping of docs/interaction.md §3: which mode button an action presses and whether
/// it is a long press (≥ 0.5 s). mark_sharp is button 2 pressed while drawing.
struct ButtonPress {
  int button = 0;
  bool long_press = false;
};
ButtonPress button_for(PenAction a);

/// The pen driver's tool (docs/interaction.md §1, §3): Draw at start ("no choice on the pen"), then
/// the cycle next_tool/prev_tool walk: Insert, Hole, Glue, Skin, Mirror, Align, Delete, Sharpness,
/// Select, Navigate (and round).
enum class PenTool { Draw, Insert, Hole, Glue, Skin, Mirror, Align, Delete, Sharpness, Select, Navigate };
/// "draw", "insert", ..., "navigate" (docs/interaction.md §1's names in lower case).
const char* pen_tool_name(PenTool t);
/// The driver's tool after a next_tool (forward) or prev_tool press.
PenTool next_pen_tool(PenTool t, bool forward);
/// The presses that take the driver from `from` to `to`: next_tool (short) or prev_tool (long)
/// presses, whichever way round the cycle takes less time (a short press and its gap 0.35 s, a long
/// one 0.9 s); empty when from == to.
std::vector<PenAction> tool_presses(PenTool from, PenTool to);

/// One stroke of a session.
struct SessionStroke {
  std::string name;
  /// Waypoints of the aimed path, world frame (projected onto the surface densely).
  std::vector<Eigen::Vector3d> through;
  /// A closed stroke ends where it started (its first waypoint is appended at the end).
  bool closed = false;
  /// Pressed while hovering before the stroke (e.g. next_tool), in order.
  std::vector<PenAction> before;
  /// Pressed while drawing (mark_sharp), at mid-stroke.
  std::vector<PenAction> during;
  /// Pressed after the release, while retreating (e.g. confirm).
  std::vector<PenAction> after;
  /// The tool this stroke is drawn with: when set and not the driver's tool already, the presses of
  /// tool_presses() are made while hovering, before `before`.
  std::optional<PenTool> tool;
  /// A tap (docs/interaction.md §1: a pick at the stroke's centroid): a short flick, 5 mm to 1 cm
  /// along its waypoints; the hand's placement error shifts it whole (one offset for both ends).
  bool tap = false;
};

/// A whole session.
struct Session {
  std::string name;
  std::string description;
  std::uint64_t seed = 1;
  /// The number of strokes the session may use, stated in the file; strokes.size() must equal it.
  int stroke_budget = 0;
  std::shared_ptr<const TruthShape> truth;
  HandModel hand;
  /// Pen start pose (tip), world; the pen waits there `lead_in` s before the first approach.
  Eigen::Vector3d start_tip = {0, -0.05, 0.5};
  double lead_in = 2.0;
  double lead_out = 1.5;
  std::vector<SessionStroke> strokes;

  /// Parses a session file's text; `name` is used in errors ("NAME:LINE: problem").
  /// Throws std::invalid_argument for invalid files (unknown keys, wrong budget, bad values).
  static Session parse_yaml(const std::string& text, const std::string& name = "<session>");
  static Session load(const std::string& path);
  /// Whether YAML text is a session file (has a top-level `session:` key).
  static bool looks_like_session(const std::string& text);
};

/// Timing and geometry of one compiled stroke.
struct CompiledStroke {
  double press_t = 0;    ///< draw button pressed, motion time s
  double release_t = 0;  ///< draw button released
  /// The aimed path on the surface (arc-length resampled, ≈ 1 mm): the stroke's true curve.
  std::vector<Eigen::Vector3d> true_curve;
  /// The tip path without tremor while the draw button is held (the aimed path with its end
  /// offsets), sampled at the keyframe rate.
  std::vector<Eigen::Vector3d> drawn_path;
  /// The drawn path's ends (tremor-free) and the aimed ends.
  Eigen::Vector3d start, end, aimed_start, aimed_end;
  /// The pen driver's tool while the stroke is drawn (what the smoother stamps on its curve).
  PenTool tool = PenTool::Draw;
  bool tap = false;
};

/// Tremor: sum of sinusoids; amplitude(t) = Σ a_k d_k sin(2π f_k t + φ_k).
struct Tremor {
  struct Component {
    Eigen::Vector3d direction;
    double amplitude = 0, frequency_hz = 0, phase = 0;
  };
  std::vector<Component> components;
  Eigen::Vector3d at(double t) const;
  /// Σ a_k: the largest displacement the tremor can reach.
  double bound() const;
  /// Seeded: three components, frequencies uniform in the band, RMS `rms` (sqrt(Σ a_k²/2)).
  static Tremor make(double rms, const std::array<double, 2>& band_hz, std::mt19937_64& rng);
};

struct CompiledSession {
  PenMotion motion;
  std::vector<CompiledStroke> strokes;
  Tremor tremor;
  /// Keyframe rate of the motion, Hz.
  double rate_hz = 250;
};

/// Compiles a session into a PenMotion (deterministic for a given session and seed).
/// Throws std::invalid_argument when a stroke is degenerate (fewer than two distinct waypoints).
CompiledSession compile_session(const Session& s);

}  // namespace fires::motion
