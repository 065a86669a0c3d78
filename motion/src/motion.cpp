// The pen-motion model: segment generators, evaluation, numeric angular rates.
#include "fires/motion/motion.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <stdexcept>

#include "spline.hpp"

namespace fires::motion {

using Eigen::Quaterniond;
using Eigen::Vector3d;

namespace {

constexpr double kTwoPi = 6.283185307179586;
// Step of the central differences of the orientation (see the header).
constexpr double kDiffStep = 1e-4;

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}
bool finite(const Vector3d& v) { return v.allFinite(); }

/// Minimum-jerk (or linear) time warp over a segment of duration D: s(u), s'(u), s''(u).
struct Warp {
  double D = 1;
  bool ease = true;
  void eval(double u, double& s, double& sd, double& sdd) const {
    const double tau = std::clamp(u / D, 0.0, 1.0);
    if (!ease) {
      s = tau;
      sd = 1.0 / D;
      sdd = 0;
      return;
    }
    const double t2 = tau * tau, t3 = t2 * tau;
    s = t3 * (10 - 15 * tau + 6 * t2);
    sd = 30 * t2 * (1 - 2 * tau + t2) / D;
    sdd = 60 * tau * (1 - 3 * tau + 2 * t2) / (D * D);
  }
};

/// Unit vector in the plane ⟂ n from `pref` (or world x, or world z when that is parallel to n).
Vector3d in_plane(const Vector3d& n, const Vector3d& pref) {
  for (const Vector3d& c : {pref, Vector3d(Vector3d::UnitX()), Vector3d(Vector3d::UnitZ())}) {
    const Vector3d p = c - c.dot(n) * n;
    if (p.norm() > 1e-6) return p.normalized();
  }
  return Vector3d::UnitY();
}

/// Rotation vector of a unit quaternion (shortest way).
Vector3d quat_log(Quaterniond q) {
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  const Vector3d v = q.vec();
  const double n = v.norm();
  if (n < 1e-300) return Vector3d::Zero();
  return v * (2.0 * std::atan2(n, q.w()) / n);
}

}  // namespace

// ---- value types ------------------------------------------------------------------------------

Pose pose_from_axis(const Vector3d& tip, const Vector3d& axis, double roll, const Vector3d& up) {
  require(finite(tip) && finite(axis) && std::isfinite(roll) && finite(up), "pose: non-finite tip, axis or roll");
  require(axis.norm() > 1e-12, "pose: the pen axis must not be zero");
  require(up.norm() > 1e-12, "pose: the up direction must not be zero");
  const Vector3d x = axis.normalized();
  Vector3d z0 = up.normalized() - up.normalized().dot(x) * x;
  if (z0.norm() < 1e-9) z0 = in_plane(x, Vector3d(0, 0, -1));  // pen vertical: roll about an arbitrary zero
  z0.normalize();
  const Vector3d y0 = z0.cross(x);
  // Rolling by γ about x: z = cos γ z0 − sin γ y0 keeps (x, y, z) right-handed with
  // pitch/roll read back as atan2(u_y, u_z) = γ (u = up in the pen frame).
  const Vector3d z = std::cos(roll) * z0 - std::sin(roll) * y0;
  const Vector3d y = z.cross(x);
  Eigen::Matrix3d r;
  r.col(0) = x;
  r.col(1) = y;
  r.col(2) = z;
  Pose p;
  p.tip = tip;
  p.orientation = Quaterniond(r).normalized();
  return p;
}

std::array<Vector3d, 4> PenGeometry::leds_pen() const {
  const double l[4] = {0, d1, d1 + d2, d1 + d2 + d3};  // eq. 4.11
  std::array<Vector3d, 4> out;
  for (int i = 0; i < 4; ++i) out[static_cast<std::size_t>(i)] = Vector3d(tip_led_offset + l[i], 0, 0);
  return out;
}

Vector3d PenState::point_velocity(const Vector3d& p_pen) const {
  return velocity + angular_velocity.cross(orientation * p_pen);
}

Vector3d PenState::point_acceleration(const Vector3d& p_pen) const {
  const Vector3d r = orientation * p_pen;
  return acceleration + angular_acceleration.cross(r) + angular_velocity.cross(angular_velocity.cross(r));
}

std::array<Vector3d, 4> PenState::leds(const PenGeometry& g) const {
  auto l = g.leds_pen();
  for (auto& p : l) p = point(p);
  return l;
}

// ---- segments ---------------------------------------------------------------------------------

struct MotionBuilder::Segment {
  double t0 = 0;
  double duration = 0;
  /// Position, velocity, acceleration at local time u ∈ [0, duration].
  std::function<void(double u, Vector3d& p, Vector3d& v, Vector3d& a)> position;
  std::function<Quaterniond(double u)> orientation;
};

struct ButtonOp {
  double t = 0;
  enum Kind { Set, Or, Clear } kind = Set;
  std::uint8_t bits = 0;
};

struct PenMotion::Impl {
  std::vector<std::shared_ptr<const MotionBuilder::Segment>> segments;
  std::vector<ButtonEvent> events;
  Pose start, end;
  double duration = 0;
  double motion_end = 0;  // end of the last segment (≤ duration)
  bool loop = false;

  double map_time(double t) const {
    if (loop && duration > 0) {
      t = std::fmod(t, duration);
      if (t < 0) t += duration;
      return t;
    }
    return t;
  }
  const MotionBuilder::Segment* find(double t) const {
    if (segments.empty()) return nullptr;
    auto it = std::upper_bound(segments.begin(), segments.end(), t, [](double x, const auto& s) { return x < s->t0; });
    if (it == segments.begin()) return nullptr;
    const auto* s = std::prev(it)->get();
    if (t > s->t0 + s->duration) return nullptr;
    return s;
  }
  Quaterniond orientation(double t) const {
    t = map_time(t);
    if (t < 0 || segments.empty()) return start.orientation;
    if (t >= motion_end) return end.orientation;
    const auto* s = find(t);
    return s ? s->orientation(t - s->t0) : end.orientation;
  }
  void position(double t, Vector3d& p, Vector3d& v, Vector3d& a) const {
    t = map_time(t);
    v.setZero();
    a.setZero();
    if (t < 0 || segments.empty()) {
      p = start.tip;
      return;
    }
    if (t >= motion_end) {
      p = end.tip;
      return;
    }
    const auto* s = find(t);
    if (!s) {
      p = end.tip;
      return;
    }
    s->position(t - s->t0, p, v, a);
  }
  std::uint8_t buttons(double t) const {
    t = map_time(t);
    auto it = std::upper_bound(events.begin(), events.end(), t, [](double x, const ButtonEvent& e) { return x < e.t; });
    if (it == events.begin()) return 0;
    return std::prev(it)->buttons;
  }
};

PenMotion::PenMotion() {
  auto impl = std::make_shared<Impl>();
  impl_ = impl;
}

PenMotion::PenMotion(std::shared_ptr<const Impl> impl) : impl_(std::move(impl)) {}

PenState PenMotion::at(double t) const {
  PenState s;
  s.t = t;
  impl_->position(t, s.tip, s.velocity, s.acceleration);
  s.orientation = impl_->orientation(t);
  const double h = kDiffStep;
  // ω from q(t+h) = exp(ω·2h) q(t−h) (world-frame increment); α from ω(t±h).
  auto omega = [&](double tc) {
    return Vector3d(quat_log(impl_->orientation(tc + h) * impl_->orientation(tc - h).conjugate()) / (2 * h));
  };
  s.angular_velocity = omega(t);
  s.angular_acceleration = (omega(t + h) - omega(t - h)) / (2 * h);
  s.buttons = impl_->buttons(t);
  return s;
}

std::uint8_t PenMotion::buttons_at(double t) const { return impl_->buttons(t); }
double PenMotion::duration() const { return impl_->duration; }
bool PenMotion::loops() const { return impl_->loop; }
const std::vector<ButtonEvent>& PenMotion::button_events() const { return impl_->events; }

// ---- builder ----------------------------------------------------------------------------------

MotionBuilder::MotionBuilder(const Pose& start) : end_(start) {
  require(finite(start.tip) && start.orientation.coeffs().allFinite(), "motion: non-finite start pose");
  end_.orientation.normalize();
}

MotionBuilder& MotionBuilder::transit(double seconds) {
  require(std::isfinite(seconds) && seconds > 0, "motion: transit duration must be > 0 s");
  transit_s_ = seconds;
  return *this;
}

double MotionBuilder::end_time() const { return t_end_; }
const Pose& MotionBuilder::end_pose() const { return end_; }

void MotionBuilder::add(Segment seg) {
  seg.t0 = t_end_;
  Vector3d p, v, a;
  seg.position(seg.duration, p, v, a);
  end_.tip = p;
  end_.orientation = seg.orientation(seg.duration).normalized();
  t_end_ += seg.duration;
  segments_.push_back(std::make_shared<const Segment>(std::move(seg)));
}

void MotionBuilder::set_buttons_at(double t, std::uint8_t mask) { ops_.push_back({t, ButtonOp::Level, mask}); }

MotionBuilder& MotionBuilder::hold(double duration_s) {
  require(std::isfinite(duration_s) && duration_s >= 0, "hold: duration must be ≥ 0 s");
  if (duration_s == 0) return *this;
  const Pose p = end_;
  Segment s;
  s.duration = duration_s;
  s.position = [p](double, Vector3d& x, Vector3d& v, Vector3d& a) {
    x = p.tip;
    v.setZero();
    a.setZero();
  };
  s.orientation = [p](double) { return p.orientation; };
  add(std::move(s));
  return *this;
}

MotionBuilder& MotionBuilder::move_to(const Pose& target, double duration_s, bool draw) {
  require(finite(target.tip) && target.orientation.coeffs().allFinite(), "move: non-finite target pose");
  require(std::isfinite(duration_s) && duration_s > 0, "move: duration must be > 0 s");
  const Pose a0 = end_;
  Quaterniond q1 = target.orientation.normalized();
  if (a0.orientation.dot(q1) < 0) q1.coeffs() = -q1.coeffs();
  const Warp w{duration_s, true};
  Segment s;
  s.duration = duration_s;
  const Vector3d d = target.tip - a0.tip;
  s.position = [a0, d, w](double u, Vector3d& x, Vector3d& v, Vector3d& a) {
    double sv, sd, sdd;
    w.eval(u, sv, sd, sdd);
    x = a0.tip + sv * d;
    v = sd * d;
    a = sdd * d;
  };
  s.orientation = [a0, q1, w](double u) {
    double sv, sd, sdd;
    w.eval(u, sv, sd, sdd);
    return a0.orientation.slerp(sv, q1);
  };
  const double t0 = t_end_;
  add(std::move(s));
  if (draw) {
    set_buttons_at(t0, static_cast<std::uint8_t>(buttons_ | 1));
    set_buttons_at(t_end_, buttons_);
  }
  return *this;
}

MotionBuilder& MotionBuilder::line_to(const Vector3d& tip, double duration_s, bool draw) {
  Pose p = end_;
  p.tip = tip;
  return move_to(p, duration_s, draw);
}

void MotionBuilder::transit_to(const Pose& pose) {
  const double dist = (pose.tip - end_.tip).norm();
  const double ang = end_.orientation.angularDistance(pose.orientation);
  if (dist < 1e-9 && ang < 1e-9) return;
  move_to(pose, transit_s_, false);
}

MotionBuilder& MotionBuilder::circle(const CircleSpec& c, bool draw) {
  require(finite(c.center) && finite(c.normal) && finite(c.start_dir),
          "circle: non-finite centre, normal or start_dir");
  require(c.normal.norm() > 1e-12, "circle: the normal must not be zero");
  require(std::isfinite(c.radius) && c.radius > 0, "circle: radius must be > 0 m");
  require(std::isfinite(c.period_s) && c.period_s > 0, "circle: period must be > 0 s");
  require(std::isfinite(c.turns) && c.turns > 0, "circle: turns must be > 0");
  require(std::isfinite(c.phase), "circle: non-finite phase");
  const Vector3d n = c.normal.normalized();
  const Vector3d u = in_plane(n, c.start_dir);
  const Vector3d v = n.cross(u);
  const double D = c.period_s * c.turns;
  const Warp w{D, c.ease};
  const double sweep = kTwoPi * c.turns;
  const Vector3d center = c.center;
  const double r = c.radius, phase = c.phase;
  Pose start = end_;
  start.tip = center + r * (std::cos(phase) * u + std::sin(phase) * v);
  transit_to(start);
  const Quaterniond q = end_.orientation;
  Segment s;
  s.duration = D;
  s.position = [=](double t, Vector3d& x, Vector3d& vel, Vector3d& acc) {
    double sv, sd, sdd;
    w.eval(t, sv, sd, sdd);
    const double phi = phase + sweep * sv;
    const Vector3d radial = std::cos(phi) * u + std::sin(phi) * v;
    const Vector3d tangent = -std::sin(phi) * u + std::cos(phi) * v;
    const double phid = sweep * sd, phidd = sweep * sdd;
    x = center + r * radial;
    vel = r * phid * tangent;
    acc = r * phidd * tangent - r * phid * phid * radial;
  };
  s.orientation = [q](double) { return q; };
  const double t0 = t_end_;
  add(std::move(s));
  if (draw) {
    set_buttons_at(t0, static_cast<std::uint8_t>(buttons_ | 1));
    set_buttons_at(t_end_, buttons_);
  }
  return *this;
}

MotionBuilder& MotionBuilder::figure_eight(const FigureEightSpec& f, bool draw) {
  require(finite(f.center) && finite(f.normal) && finite(f.start_dir),
          "figure-eight: non-finite centre, normal or start_dir");
  require(f.normal.norm() > 1e-12, "figure-eight: the normal must not be zero");
  require(std::isfinite(f.width) && f.width > 0 && std::isfinite(f.height) && f.height > 0,
          "figure-eight: width and height must be > 0 m");
  require(std::isfinite(f.period_s) && f.period_s > 0, "figure-eight: period must be > 0 s");
  require(std::isfinite(f.turns) && f.turns > 0, "figure-eight: turns must be > 0");
  const Vector3d n = f.normal.normalized();
  const Vector3d u = in_plane(n, f.start_dir);
  const Vector3d v = n.cross(u);
  const double D = f.period_s * f.turns;
  const Warp w{D, f.ease};
  const double sweep = kTwoPi * f.turns;
  const double a = f.width / 2, b = f.height / 2;
  const Vector3d c = f.center;
  Pose start = end_;
  start.tip = c;
  transit_to(start);
  const Quaterniond q = end_.orientation;
  Segment s;
  s.duration = D;
  s.position = [=](double t, Vector3d& x, Vector3d& vel, Vector3d& acc) {
    double sv, sd, sdd;
    w.eval(t, sv, sd, sdd);
    const double phi = sweep * sv, phid = sweep * sd, phidd = sweep * sdd;
    // p(φ) = c + a sin φ u + b sin 2φ v
    const Vector3d p1 = a * std::cos(phi) * u + 2 * b * std::cos(2 * phi) * v;   // dp/dφ
    const Vector3d p2 = -a * std::sin(phi) * u - 4 * b * std::sin(2 * phi) * v;  // d²p/dφ²
    x = c + a * std::sin(phi) * u + b * std::sin(2 * phi) * v;
    vel = p1 * phid;
    acc = p2 * phid * phid + p1 * phidd;
  };
  s.orientation = [q](double) { return q; };
  const double t0 = t_end_;
  add(std::move(s));
  if (draw) {
    set_buttons_at(t0, static_cast<std::uint8_t>(buttons_ | 1));
    set_buttons_at(t_end_, buttons_);
  }
  return *this;
}

MotionBuilder& MotionBuilder::polyline(const std::vector<Vector3d>& points, double speed, bool draw) {
  require(!points.empty(), "polyline: needs at least one point");
  require(std::isfinite(speed) && speed > 0, "polyline: speed must be > 0 m/s");
  for (const auto& p : points) require(finite(p), "polyline: non-finite point");
  Pose start = end_;
  start.tip = points.front();
  transit_to(start);
  const double t0 = t_end_;
  for (std::size_t i = 1; i < points.size(); ++i) {
    const double len = (points[i] - end_.tip).norm();
    if (len < 1e-12) continue;
    line_to(points[i], std::max(len / speed, 0.05), false);
  }
  if (draw) {
    set_buttons_at(t0, static_cast<std::uint8_t>(buttons_ | 1));
    set_buttons_at(t_end_, buttons_);
  }
  return *this;
}

MotionBuilder& MotionBuilder::strokes(const std::vector<std::vector<Vector3d>>& strokes, double speed) {
  require(!strokes.empty(), "strokes: needs at least one stroke");
  for (const auto& s : strokes) polyline(s, speed, true);
  return *this;
}

MotionBuilder& MotionBuilder::spin(const Vector3d& axis, double rate, double duration_s) {
  require(finite(axis) && axis.norm() > 1e-12, "spin: the axis must be finite and non-zero");
  require(std::isfinite(rate), "spin: non-finite rate");
  require(std::isfinite(duration_s) && duration_s > 0, "spin: duration must be > 0 s");
  const Vector3d k = axis.normalized();
  const Pose p = end_;
  Segment s;
  s.duration = duration_s;
  s.position = [p](double, Vector3d& x, Vector3d& v, Vector3d& a) {
    x = p.tip;
    v.setZero();
    a.setZero();
  };
  s.orientation = [p, k, rate](double u) { return Quaterniond(Eigen::AngleAxisd(rate * u, k)) * p.orientation; };
  add(std::move(s));
  return *this;
}

MotionBuilder& MotionBuilder::keyframes(const std::vector<Keyframe>& keys) {
  require(!keys.empty(), "keyframes: needs at least one keyframe");
  require(keys.front().t == 0, "keyframes: the first keyframe must be at t = 0 (segment-relative)");
  for (std::size_t i = 0; i < keys.size(); ++i) {
    require(std::isfinite(keys[i].t) && finite(keys[i].pose.tip) && keys[i].pose.orientation.coeffs().allFinite(),
            "keyframes: non-finite value in keyframe " + std::to_string(i));
    require(keys[i].pose.orientation.norm() > 1e-9, "keyframes: zero quaternion in keyframe " + std::to_string(i));
    if (i)
      require(keys[i].t > keys[i - 1].t,
              "keyframes: times must increase strictly (keyframe " + std::to_string(i) + ")");
  }
  Pose first = keys.front().pose;
  first.orientation.normalize();
  transit_to(first);
  const double t0 = t_end_;
  if (keys.size() == 1) {
    if (keys[0].buttons >= 0) set_buttons_at(t0, static_cast<std::uint8_t>(keys[0].buttons));
    return *this;
  }
  std::vector<double> t;
  std::vector<std::array<double, 7>> y;
  Quaterniond prev = first.orientation;
  for (const auto& k : keys) {
    Quaterniond q = k.pose.orientation.normalized();
    if (q.dot(prev) < 0) q.coeffs() = -q.coeffs();  // keep the quaternion path continuous
    prev = q;
    t.push_back(k.t);
    y.push_back({k.pose.tip.x(), k.pose.tip.y(), k.pose.tip.z(), q.w(), q.x(), q.y(), q.z()});
  }
  auto spline = std::make_shared<const detail::NaturalSpline<7>>(t, y);
  Segment s;
  s.duration = t.back();
  s.position = [spline](double u, Vector3d& x, Vector3d& v, Vector3d& a) {
    std::array<double, 7> f, d1, d2;
    spline->eval(u, f, d1, d2);
    x = {f[0], f[1], f[2]};
    v = {d1[0], d1[1], d1[2]};
    a = {d2[0], d2[1], d2[2]};
  };
  s.orientation = [spline](double u) {
    std::array<double, 7> f, d1, d2;
    spline->eval(u, f, d1, d2);
    return Quaterniond(f[3], f[4], f[5], f[6]).normalized();
  };
  add(std::move(s));
  for (const auto& k : keys)
    if (k.buttons >= 0) set_buttons_at(t0 + k.t, static_cast<std::uint8_t>(k.buttons));
  return *this;
}

MotionBuilder& MotionBuilder::buttons(std::uint8_t mask) {
  require(mask <= 0x0F, "buttons: the pen has four mode buttons (mask 0..15)");
  buttons_ = mask;
  set_buttons_at(t_end_, mask);
  return *this;
}

MotionBuilder& MotionBuilder::click(std::uint8_t mask, double hold_s) {
  require(std::isfinite(hold_s) && hold_s > 0, "click: hold time must be > 0 s");
  require(mask > 0 && mask <= 0x0F, "click: the pen has four mode buttons (mask 1..15)");
  ops_.push_back({t_end_, ButtonOp::Press, mask});
  ops_.push_back({t_end_ + hold_s, ButtonOp::Release, mask});
  return *this;
}

MotionBuilder& MotionBuilder::loop(bool on) {
  loop_ = on;
  return *this;
}

PenMotion MotionBuilder::build() const {
  auto impl = std::make_shared<PenMotion::Impl>();
  impl->segments = segments_;
  impl->loop = loop_;
  impl->start = segments_.empty() ? end_ : Pose{};
  if (!segments_.empty()) {
    Vector3d p, v, a;
    segments_.front()->position(0, p, v, a);
    impl->start.tip = p;
    impl->start.orientation = segments_.front()->orientation(0).normalized();
  }
  impl->end = end_;
  impl->motion_end = t_end_;
  // Integrate the button script in time order (stable: same-time ops keep their order). Level
  // ops carry the stroke-managed bits; clicks OR/clear their bits on top, so a click overlapping
  // a drawn stroke neither ends nor starts the stroke.
  auto ops = ops_;
  std::stable_sort(ops.begin(), ops.end(), [](const ButtonOp& a, const ButtonOp& b) { return a.t < b.t; });
  std::uint8_t level = 0, clicked = 0;
  double last_t = 0;
  std::vector<ButtonEvent> ev;
  for (const auto& op : ops) {
    if (op.kind == ButtonOp::Level)
      level = op.bits;
    else if (op.kind == ButtonOp::Press)
      clicked = static_cast<std::uint8_t>(clicked | op.bits);
    else
      clicked = static_cast<std::uint8_t>(clicked & ~op.bits);
    const auto b = static_cast<std::uint8_t>(level | clicked);
    if (!ev.empty() && ev.back().t == op.t)
      ev.back().buttons = b;  // same instant: last op wins
    else
      ev.push_back({op.t, b});
    last_t = std::max(last_t, op.t);
  }
  std::uint8_t cur = 0;
  for (const auto& e : ev) {  // keep only real changes
    if (e.buttons == cur) continue;
    impl->events.push_back(e);
    cur = e.buttons;
  }
  impl->duration = std::max(t_end_, last_t);
  return PenMotion(std::move(impl));
}

}  // namespace fires::motion
