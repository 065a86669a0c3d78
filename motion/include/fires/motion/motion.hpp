// fires/motion/motion.hpp — the scripted pen motion shared by the firmware simulator (IMU) and the
// synthetic stereo cameras (images), so both describe one and the same movement.
//
// A PenMotion is a timeline of segments (hold, minimum-jerk line, circle, figure-eight,
// "draw this polyline", strokes, spin about the tip, keyframes from a CSV file) plus a timeline of
// mode-button states. Evaluating it at a motion time t gives the full kinematic state of the pen:
// tip pose, velocity, acceleration, angular velocity and angular acceleration, and the buttons.
//
// Frames and units (docs/architecture.md §4, §7): world = left camera frame (x right, y down, z forward),
// metres, seconds, radians. Pen frame: origin at the tip, +x along the pen axis toward the LEDs.
// `orientation` rotates pen-frame vectors into the world frame.
//
//   using namespace fires::motion;
//   PenMotion m = MotionBuilder(pose_from_axis({0, 0, 0.5}, {0.2, -0.9, -0.4}, 0.0))
//                     .hold(0.5)
//                     .circle({.center = {0, 0, 0.5}, .radius = 0.05, .normal = {0, 0, 1}, .period_s = 2}, true)
//                     .build();
//   PenState s = m.at(1.3);            // s.tip, s.velocity, s.angular_velocity, s.buttons ...
//   PenMotion f = PenMotion::load("config/motions/square.yaml");   // or a .csv of keyframes
//
// Continuity: every segment starts where the previous one ended. Segments with an absolute
// start (circle, figure-eight, keyframes, move_to) are preceded by an automatic minimum-jerk
// transit (pen up, `transit_s` seconds) when the pen is not already there. Lines, polylines and
// moves use the minimum-jerk profile s(τ) = 10τ³ − 15τ⁴ + 6τ⁵, so velocity and acceleration are
// zero at their ends (a polyline stops at each vertex: its corners stay sharp and the
// acceleration stays bounded). Circles and figure-eights run at constant rate unless `ease`.
//
// Derivatives: tip velocity and acceleration are analytic. Angular velocity and angular
// acceleration are central differences of the orientation (h = 1e-4 s; error < 1e-7 rad/s for
// the motions here), which keeps every segment type, keyframes included, on one code path.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace fires::motion {

/// Standard gravity, m/s².
inline constexpr double kStandardGravity = 9.80665;

/// A pen pose: tip position (world, m) and orientation (pen frame → world).
struct Pose {
  Eigen::Vector3d tip = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
};

/// The world "up" the generators use to define roll: −y (the camera's y axis points down).
inline Eigen::Vector3d default_world_up() { return {0, -1, 0}; }

/// Pose whose pen axis (+x, tip → LEDs) points along `axis` (need not be unit) and which is
/// rolled by `roll` radians about that axis. Roll 0: the pen's +z axis lies in the vertical plane
/// through the axis, on the `up` side (so fires::pen_driver pitch/roll read back (asin(axis·up), roll)).
/// Throws std::invalid_argument when `axis` or `up` is zero.
Pose pose_from_axis(const Eigen::Vector3d& tip, const Eigen::Vector3d& axis, double roll,
                    const Eigen::Vector3d& up = default_world_up());

/// Pen geometry (docs/architecture.md §7, thesis eq. 4.11): four collinear LEDs on the pen axis.
struct PenGeometry {
  /// Distance from the tip to the tip LED (LED 1), m.
  double tip_led_offset = 0.0;
  /// LED spacings d1 (LED1–LED2), d2 (LED2–LED3), d3 (LED3–LED4), m.
  double d1 = 0.070, d2 = 0.040, d3 = 0.050;
  /// LED positions in the pen frame, LED 1..4: (tip_led_offset + l_i, 0, 0), l = 0, d1, d1+d2, d1+d2+d3.
  std::array<Eigen::Vector3d, 4> leds_pen() const;
};

/// Kinematic state of the pen at one instant (world frame, SI units).
struct PenState {
  /// Motion time, s.
  double t = 0;
  Eigen::Vector3d tip = Eigen::Vector3d::Zero();
  /// Pen frame → world.
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  /// Tip velocity, m/s.
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  /// Tip acceleration, kinematic (gravity not included), m/s².
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();
  /// Angular velocity, world frame, rad/s.
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();
  /// Angular acceleration, world frame, rad/s².
  Eigen::Vector3d angular_acceleration = Eigen::Vector3d::Zero();
  /// Mode-button bitmask (bit 0 = draw button).
  std::uint8_t buttons = 0;

  /// Unit pen axis (+x of the pen frame) in the world frame.
  Eigen::Vector3d axis() const { return orientation * Eigen::Vector3d::UnitX(); }
  /// Angular velocity in the pen frame (what a gyroscope on the pen measures), rad/s.
  Eigen::Vector3d angular_velocity_pen() const { return orientation.conjugate() * angular_velocity; }
  /// World position of a point given in the pen frame.
  Eigen::Vector3d point(const Eigen::Vector3d& p_pen) const { return tip + orientation * p_pen; }
  /// World velocity of a point fixed in the pen frame: v + ω × r.
  Eigen::Vector3d point_velocity(const Eigen::Vector3d& p_pen) const;
  /// World acceleration of a point fixed in the pen frame: a + α × r + ω × (ω × r).
  Eigen::Vector3d point_acceleration(const Eigen::Vector3d& p_pen) const;
  /// LED centres in the world frame, LED 1..4.
  std::array<Eigen::Vector3d, 4> leds(const PenGeometry& g = {}) const;
};

/// The mode buttons change to `buttons` at motion time `t`.
struct ButtonEvent {
  double t = 0;
  std::uint8_t buttons = 0;
};

/// A scripted pen motion (immutable; cheap to copy; safe to evaluate from several threads).
class PenMotion {
 public:
  /// A motion that holds the identity pose at the origin forever.
  PenMotion();

  /// State at motion time t. Before 0 and after duration() the pen holds its first/last pose at
  /// rest (velocities zero), unless the motion loops, in which case t wraps modulo duration().
  PenState at(double t) const;
  /// Mode buttons at time t (same clamping/looping as at()).
  std::uint8_t buttons_at(double t) const;
  /// Length of the scripted part, s (≥ the last button event).
  double duration() const;
  bool loops() const;
  /// Button changes, sorted by time (only real changes).
  const std::vector<ButtonEvent>& button_events() const;

  /// Loads a trajectory file: `.yaml`/`.yml` (segments, see firmware-sim/README.md) or `.csv`
  /// (keyframes: header `t,x,y,z,qw,qx,qy,qz[,buttons]`). Throws std::invalid_argument
  /// "FILE:LINE: problem" for unreadable or invalid files.
  static PenMotion load(const std::string& path);
  /// Parses YAML text; `name` is used in error messages, relative CSV paths resolve against `base_dir`.
  static PenMotion parse_yaml(const std::string& text, const std::string& name = "<yaml>",
                              const std::string& base_dir = ".");
  /// Parses CSV keyframes text.
  static PenMotion parse_csv(const std::string& text, const std::string& name = "<csv>");
  /// A built-in demo motion by name: "static", "line", "circle", "figure-eight", "strokes",
  /// "spin", "tour" (all of them in turn). Throws std::invalid_argument for an unknown name.
  static PenMotion builtin(const std::string& name);
  /// Names accepted by builtin().
  static std::vector<std::string> builtin_names();
  /// builtin(spec) when spec names a built-in motion, else load(spec).
  static PenMotion from_spec(const std::string& spec);

  struct Impl;

 private:
  explicit PenMotion(std::shared_ptr<const Impl> impl);
  friend class MotionBuilder;
  std::shared_ptr<const Impl> impl_;
};

/// Circle of radius `radius` about `center` in the plane ⟂ `normal`, counter-clockwise about
/// `normal`, starting at angle `phase` from `start_dir` (default: world x projected into the
/// plane, or world z when the normal is along x).
struct CircleSpec {
  Eigen::Vector3d center = {0, 0, 0.5};
  double radius = 0.05;
  Eigen::Vector3d normal = {0, 0, 1};
  double period_s = 2.0;
  double turns = 1.0;
  double phase = 0.0;
  Eigen::Vector3d start_dir = Eigen::Vector3d::Zero();
  /// Minimum-jerk time warp over the whole segment (starts and ends at rest).
  bool ease = false;
};

/// Figure-eight (lemniscate of Gerono) centred on `center`: p(φ) = c + (w/2) sin φ u + (h/2) sin 2φ v,
/// φ = 2π·turns·s, so it starts and ends at the centre. u, v as for CircleSpec.
struct FigureEightSpec {
  Eigen::Vector3d center = {0, 0, 0.5};
  double width = 0.12;
  double height = 0.06;
  Eigen::Vector3d normal = {0, 0, 1};
  double period_s = 4.0;
  double turns = 1.0;
  Eigen::Vector3d start_dir = Eigen::Vector3d::Zero();
  bool ease = false;
};

/// A keyframe of a recorded or hand-written trajectory.
struct Keyframe {
  double t = 0;
  Pose pose;
  /// Mode buttons from this keyframe on; -1 = unchanged.
  int buttons = -1;
};

/// Builds a PenMotion segment by segment. Every method throws std::invalid_argument for
/// non-finite or out-of-range arguments (negative durations, zero normals, speed ≤ 0 ...).
class MotionBuilder {
 public:
  explicit MotionBuilder(const Pose& start = pose_from_axis({0, 0, 0.5}, {0.2, -0.9, -0.4}, 0.0));

  /// Duration of the automatic transit before absolute segments (default 0.5 s).
  MotionBuilder& transit(double seconds);
  /// Stay at the current pose.
  MotionBuilder& hold(double duration_s);
  /// Minimum-jerk straight line to `tip`, orientation unchanged.
  MotionBuilder& line_to(const Eigen::Vector3d& tip, double duration_s, bool draw = false);
  /// Minimum-jerk line plus slerp to `pose`.
  MotionBuilder& move_to(const Pose& pose, double duration_s, bool draw = false);
  MotionBuilder& circle(const CircleSpec& spec, bool draw = false);
  MotionBuilder& figure_eight(const FigureEightSpec& spec, bool draw = false);
  /// "Draw this polyline": transit to points[0] (pen up), then a minimum-jerk line per edge at
  /// average speed `speed` m/s (at least 0.05 s per edge), draw button held when `draw`.
  MotionBuilder& polyline(const std::vector<Eigen::Vector3d>& points, double speed, bool draw = true);
  /// Several polylines, each drawn with the draw button held and reached with the pen up.
  MotionBuilder& strokes(const std::vector<std::vector<Eigen::Vector3d>>& strokes, double speed);
  /// Pure rotation about the world axis `axis` through the tip at `rate` rad/s (constant).
  MotionBuilder& spin(const Eigen::Vector3d& axis, double rate, double duration_s);
  /// Keyframes (times relative to the segment start, strictly increasing from 0): positions and
  /// quaternion components follow natural cubic splines (C², passing through every key).
  MotionBuilder& keyframes(const std::vector<Keyframe>& keys);
  /// Sets the mode buttons (bits 0..3) from the current end time on.
  MotionBuilder& buttons(std::uint8_t mask);
  /// Presses `mask` (OR-ed into the current buttons) now and releases it after `hold_s`,
  /// without moving the pen (time does not advance; follow with hold() to wait).
  MotionBuilder& click(std::uint8_t mask, double hold_s);
  /// Loop the motion when evaluated past its end.
  MotionBuilder& loop(bool on = true);

  /// End time of the timeline so far, s.
  double end_time() const;
  /// Pose at the end of the timeline so far.
  const Pose& end_pose() const;

  PenMotion build() const;

  struct Segment;

 private:
  void add(Segment seg);
  void transit_to(const Pose& pose);
  void set_buttons_at(double t, std::uint8_t mask);
  /// Button script: kind Level sets the stroke-managed level, Press/Release OR/clear click bits.
  struct ButtonOp {
    double t = 0;
    enum Kind { Level, Press, Release } kind = Level;
    std::uint8_t bits = 0;
  };
  std::vector<std::shared_ptr<const Segment>> segments_;
  std::vector<ButtonOp> ops_;
  Pose end_;
  double t_end_ = 0;
  double transit_s_ = 0.5;
  std::uint8_t buttons_ = 0;
  bool loop_ = false;
};

/// Maps CLOCK_MONOTONIC nanoseconds to motion time: t = (ns − origin_ns)·1e-9·time_scale.
/// The IMU simulator and the synthetic cameras given the same clock see the same motion.
struct MotionClock {
  std::int64_t origin_ns = 0;
  double time_scale = 1.0;
  double at(std::int64_t ns) const { return static_cast<double>(ns - origin_ns) * 1e-9 * time_scale; }
  std::int64_t to_ns(double t) const { return origin_ns + static_cast<std::int64_t>(t / time_scale * 1e9); }
};

}  // namespace fires::motion
