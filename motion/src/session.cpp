// Drawing sessions: the analytic objects, the hand model and the compilation into a PenMotion
// (fires/motion/session.hpp). No I/O here; the file format is session_file.cpp.
#include "fires/motion/session.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <stdexcept>

namespace fires::motion {

using Eigen::Vector3d;

namespace {

constexpr double kPi = 3.141592653589793;

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

class RoundedBox final : public TruthShape {
 public:
  RoundedBox(const Vector3d& c, const Vector3d& h, double r, const Vector3d& n, double offset)
      : c_(c), h_(h), r_(r), offset_(offset) {
    require(h.minCoeff() > 0 && r > 0 && h.allFinite() && c.allFinite() && std::isfinite(r),
            "rounded_box: half extents and radius must be > 0 m");
    require(n.norm() > 1e-12, "rounded_box: the enclosed normal must not be zero");
    n_ = n.normalized();
  }
  double signed_distance(const Vector3d& p) const override {
    const Vector3d q = (p - c_).cwiseAbs() - h_;
    return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0) - r_;
  }
  Vector3d closest_point(const Vector3d& p) const override {
    const Vector3d l = p - c_;
    const Vector3d k = l.cwiseMax(-h_).cwiseMin(h_);  // closest point of the inner box
    const Vector3d d = l - k;
    if (d.norm() > 1e-12) return c_ + k + r_ * d.normalized();
    // Inside the inner box: out through the nearest face.
    int axis = 0;
    double best = -1e300;
    for (int i = 0; i < 3; ++i) {
      const double s = std::abs(l[i]) - h_[i];
      if (s > best) best = s, axis = i;
    }
    Vector3d out = l;
    out[axis] = (l[axis] >= 0 ? 1 : -1) * (h_[axis] + r_);
    return c_ + out;
  }
  Vector3d normal(const Vector3d& p) const override {
    const Vector3d l = closest_point(p) - c_;
    const Vector3d k = l.cwiseMax(-h_).cwiseMin(h_);
    return (l - k).normalized();
  }
  bool enclosed(const Vector3d& p) const override { return (p - c_).dot(n_) >= offset_ - 1e-9; }
  TruthMesh enclosed_mesh(double spacing) const override {
    require(spacing > 0, "enclosed_mesh: spacing must be > 0 m");
    // A grid on each face of the outer box (half extents h + r), projected onto the surface; an
    // even cell count puts the mid planes on grid lines, so a half cut through the centre is clean.
    TruthMesh m;
    const Vector3d H = h_ + Vector3d::Constant(r_);
    for (int axis = 0; axis < 3; ++axis) {
      for (int side : {-1, 1}) {
        const int u = (axis + 1) % 3, v = (axis + 2) % 3;
        const int nu = 2 * std::max(1, static_cast<int>(std::ceil(H[u] / spacing)));
        const int nv = 2 * std::max(1, static_cast<int>(std::ceil(H[v] / spacing)));
        const int base = static_cast<int>(m.vertices.size());
        for (int j = 0; j <= nv; ++j)
          for (int i = 0; i <= nu; ++i) {
            Vector3d l;
            l[axis] = side * H[axis];
            l[u] = -H[u] + 2 * H[u] * i / nu;
            l[v] = -H[v] + 2 * H[v] * j / nv;
            m.vertices.push_back(closest_point(c_ + l));
          }
        auto id = [&](int i, int j) { return base + j * (nu + 1) + i; };
        for (int j = 0; j < nv; ++j)
          for (int i = 0; i < nu; ++i) {
            const int a = id(i, j), b = id(i + 1, j), cc = id(i + 1, j + 1), d = id(i, j + 1);
            for (const auto& t : {std::array<int, 3>{a, b, cc}, std::array<int, 3>{a, cc, d}}) {
              if (enclosed(m.vertices[t[0]]) && enclosed(m.vertices[t[1]]) && enclosed(m.vertices[t[2]]))
                m.triangles.push_back(side > 0 ? t : std::array<int, 3>{t[0], t[2], t[1]});
            }
          }
      }
    }
    return weld(std::move(m));
  }

 private:
  /// Merges the vertices the face grids share along the outer box's edges (identical coordinates)
  /// and drops the unused ones, so the mesh is one connected surface.
  static TruthMesh weld(TruthMesh m) {
    std::map<std::array<long long, 3>, int> index;
    std::vector<int> remap(m.vertices.size(), -1);
    std::vector<char> used(m.vertices.size(), 0);
    for (const auto& t : m.triangles)
      for (int k : t) used[k] = 1;
    TruthMesh out;
    for (std::size_t i = 0; i < m.vertices.size(); ++i) {
      if (!used[i]) continue;
      const Vector3d& p = m.vertices[i];
      const std::array<long long, 3> key{std::llround(p.x() * 1e9), std::llround(p.y() * 1e9),
                                         std::llround(p.z() * 1e9)};
      const auto [it, fresh] = index.emplace(key, static_cast<int>(out.vertices.size()));
      if (fresh) out.vertices.push_back(p);
      remap[i] = it->second;
    }
    for (const auto& t : m.triangles) {
      const std::array<int, 3> r{remap[t[0]], remap[t[1]], remap[t[2]]};
      if (r[0] != r[1] && r[1] != r[2] && r[0] != r[2]) out.triangles.push_back(r);
    }
    return out;
  }

  Vector3d c_, h_, n_;
  double r_, offset_;
};

/// Minimum-jerk profile s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ on [0, 1].
double min_jerk(double tau) {
  tau = std::clamp(tau, 0.0, 1.0);
  return tau * tau * tau * (10 - 15 * tau + 6 * tau * tau);
}

/// A polyline parametrised by arc length.
struct ArcPath {
  std::vector<Vector3d> p;
  std::vector<double> s;
  double length() const { return s.back(); }
  Vector3d at(double x) const {
    if (x <= 0) return p.front();
    if (x >= s.back()) return p.back();
    const auto it = std::upper_bound(s.begin(), s.end(), x);
    const std::size_t i = static_cast<std::size_t>(it - s.begin());
    const double w = (x - s[i - 1]) / std::max(s[i] - s[i - 1], 1e-15);
    return p[i - 1] + w * (p[i] - p[i - 1]);
  }
  static ArcPath of(std::vector<Vector3d> pts) {
    ArcPath a;
    a.p = std::move(pts);
    a.s.assign(a.p.size(), 0.0);
    for (std::size_t i = 1; i < a.p.size(); ++i) a.s[i] = a.s[i - 1] + (a.p[i] - a.p[i - 1]).norm();
    return a;
  }
};

/// The aimed path of a stroke: the waypoints joined by straight lines, densely projected onto the
/// surface, then resampled at `step` metres of arc length.
std::vector<Vector3d> aimed_path(const TruthShape& truth, const SessionStroke& st, double step) {
  std::vector<Vector3d> w = st.through;
  if (st.closed) w.push_back(w.front());
  std::vector<Vector3d> dense;
  for (std::size_t i = 0; i + 1 < w.size(); ++i) {
    const double len = (w[i + 1] - w[i]).norm();
    const int n = std::max(1, static_cast<int>(std::ceil(len / (step * 0.25))));
    for (int k = 0; k < n; ++k) dense.push_back(truth.closest_point(w[i] + (w[i + 1] - w[i]) * (double(k) / n)));
  }
  dense.push_back(truth.closest_point(w.back()));
  const ArcPath a = ArcPath::of(dense);
  if (st.tap)
    require(a.length() >= 0.005 && a.length() <= 0.01,
            "stroke '" + st.name + "': a tap is 5 mm to 1 cm long (docs/interaction.md §1), this one " +
                std::to_string(a.length()) + " m");
  else
    require(a.length() > 10 * step, "stroke '" + st.name + "': the path is shorter than " + std::to_string(10 * step) +
                                        " m (needs two distinct waypoints)");
  const int n = std::max(2, static_cast<int>(std::ceil(a.length() / step)));
  std::vector<Vector3d> out;
  for (int i = 0; i <= n; ++i) out.push_back(a.at(a.length() * i / n));
  return out;
}

Vector3d random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  for (;;) {
    Vector3d v(g(rng), g(rng), g(rng));
    if (v.norm() > 1e-6) return v.normalized();
  }
}

double uniform(std::mt19937_64& rng, double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); }

/// A unit vector ⟂ n in a random direction.
Vector3d random_tangent(const Vector3d& n, std::mt19937_64& rng) {
  for (;;) {
    const Vector3d v = random_unit(rng);
    const Vector3d t = v - v.dot(n) * n;
    if (t.norm() > 1e-3) return t.normalized();
  }
}

}  // namespace

std::shared_ptr<const TruthShape> make_rounded_box(const Vector3d& center, const Vector3d& half_extents, double radius,
                                                   const Vector3d& enclosed_normal, double enclosed_offset) {
  return std::make_shared<RoundedBox>(center, half_extents, radius, enclosed_normal, enclosed_offset);
}

const char* pen_action_name(PenAction a) {
  switch (a) {
    case PenAction::NextTool: return "next_tool";
    case PenAction::PrevTool: return "prev_tool";
    case PenAction::Confirm: return "confirm";
    case PenAction::CancelOrUndo: return "cancel_or_undo";
    case PenAction::Redo: return "redo";
    case PenAction::MarkSharp: return "mark_sharp";
  }
  return "?";
}

ButtonPress button_for(PenAction a) {
  switch (a) {
    case PenAction::NextTool: return {1, false};
    case PenAction::PrevTool: return {1, true};
    case PenAction::Confirm: return {2, false};
    case PenAction::CancelOrUndo: return {3, false};
    case PenAction::Redo: return {3, true};
    case PenAction::MarkSharp: return {2, false};
  }
  return {};
}

const char* pen_tool_name(PenTool t) {
  switch (t) {
    case PenTool::Draw: return "draw";
    case PenTool::Insert: return "insert";
    case PenTool::Hole: return "hole";
    case PenTool::Glue: return "glue";
    case PenTool::Skin: return "skin";
    case PenTool::Mirror: return "mirror";
    case PenTool::Align: return "align";
    case PenTool::Delete: return "delete";
    case PenTool::Sharpness: return "sharpness";
    case PenTool::Select: return "select";
    case PenTool::Navigate: return "navigate";
  }
  return "?";
}

PenTool next_pen_tool(PenTool t, bool forward) {
  constexpr int kCycle = 10;  // Insert .. Navigate; Draw is outside the cycle
  const int i = static_cast<int>(t) - 1;
  const int j = t == PenTool::Draw ? (forward ? 0 : kCycle - 1) : (i + (forward ? 1 : kCycle - 1)) % kCycle;
  return static_cast<PenTool>(j + 1);
}

std::vector<PenAction> tool_presses(PenTool from, PenTool to) {
  std::vector<PenAction> out;
  if (from == to || to == PenTool::Draw) return out;
  int forward = 0, backward = 0;
  for (PenTool t = from; t != to; t = next_pen_tool(t, true)) ++forward;
  for (PenTool t = from; t != to; t = next_pen_tool(t, false)) ++backward;
  const bool fwd = forward * 0.35 <= backward * 0.9;
  out.assign(static_cast<std::size_t>(fwd ? forward : backward), fwd ? PenAction::NextTool : PenAction::PrevTool);
  return out;
}

Vector3d Tremor::at(double t) const {
  Vector3d x = Vector3d::Zero();
  for (const auto& c : components) x += c.amplitude * std::sin(2 * kPi * c.frequency_hz * t + c.phase) * c.direction;
  return x;
}

double Tremor::bound() const {
  double b = 0;
  for (const auto& c : components) b += c.amplitude;
  return b;
}

Tremor Tremor::make(double rms, const std::array<double, 2>& band, std::mt19937_64& rng) {
  Tremor tr;
  constexpr int kComponents = 3;
  // RMS of Σ a d sin(...) over time with distinct frequencies: sqrt(Σ a²/2); equal amplitudes.
  const double a = rms * std::sqrt(2.0 / kComponents);
  for (int k = 0; k < kComponents; ++k)
    tr.components.push_back({random_unit(rng), a, uniform(rng, band[0], band[1]), uniform(rng, 0, 2 * kPi)});
  return tr;
}

CompiledSession compile_session(const Session& s) {
  require(s.truth != nullptr, "session '" + s.name + "' has no object");
  require(!s.strokes.empty(), "session '" + s.name + "' has no stroke");
  const HandModel& h = s.hand;
  require(h.axis.norm() > 1e-9, "hand: axis must not be zero");
  require(h.speed > 0 && h.lift > 0 && h.dwell >= 0 && h.hover >= 0, "hand: speed and lift must be > 0");
  std::mt19937_64 rng(s.seed);
  CompiledSession out;
  out.tremor = Tremor::make(h.tremor_rms, h.tremor_hz, rng);
  const double dt = 1.0 / out.rate_hz;
  const Vector3d axis0 = h.axis.normalized();
  // Slow wobble of the axis: two perpendicular directions at 0.1–0.3 Hz.
  const Vector3d w1 = random_tangent(axis0, rng), w2 = axis0.cross(w1);
  const double f1 = uniform(rng, 0.1, 0.3), f2 = uniform(rng, 0.1, 0.3), p1 = uniform(rng, 0, 2 * kPi),
               p2 = uniform(rng, 0, 2 * kPi);
  auto axis_at = [&](double t) {
    return (axis0 + h.wobble * (std::sin(2 * kPi * f1 * t + p1) * w1 + std::sin(2 * kPi * f2 * t + p2) * w2))
        .normalized();
  };

  // The tremor-free tip as a function of time, built piece by piece: each piece maps its local
  // time to a position; the timeline is then sampled at rate_hz.
  struct Piece {
    double t0, duration;
    std::function<Vector3d(double)> tip;  // local time → tip (no tremor)
  };
  std::vector<Piece> pieces;
  std::vector<std::pair<double, std::uint8_t>> button_changes;  // (time, new mask), applied in order
  double t = 0;
  Vector3d cur = s.start_tip;
  auto hold = [&](double d) {
    const Vector3d p = cur;
    pieces.push_back({t, d, [p](double) { return p; }});
    t += d;
  };
  auto move = [&](const Vector3d& to, double d, double bulge) {
    // Minimum-jerk along a quadratic Bézier bulging away from the object, so the pen-up travel
    // passes outside it.
    const Vector3d a = cur, b = to;
    Vector3d ctrl = 0.5 * (a + b);
    const double need = std::min(bulge, 0.8 * std::min(s.truth->signed_distance(a), s.truth->signed_distance(b)));
    for (int it = 0; it < 40 && need > 0; ++it) {
      bool clear = true;
      for (int k = 1; k < 20 && clear; ++k) {
        const double u = k / 20.0;
        const Vector3d q = (1 - u) * (1 - u) * a + 2 * u * (1 - u) * ctrl + u * u * b;
        if (s.truth->signed_distance(q) < need) clear = false;
      }
      if (clear) break;
      ctrl += 0.01 * axis0;
    }
    pieces.push_back({t, d, [a, b, ctrl, d](double u) {
                        const double x = min_jerk(u / d);
                        return Vector3d((1 - x) * (1 - x) * a + 2 * x * (1 - x) * ctrl + x * x * b);
                      }});
    t += d;
    cur = to;
  };
  // Approach and retreat direction: between the pen axis and the surface normal, so the lifted tip
  // is outside the object on walls the axis runs along.
  auto lift_dir = [&](const Vector3d& p) { return Vector3d((axis0 + s.truth->normal(p)).normalized()); };
  std::uint8_t buttons = 0;
  auto set_buttons = [&](double when, std::uint8_t mask) { button_changes.push_back({when, mask}); };
  auto click = [&](PenAction a, double when) {
    const ButtonPress bp = button_for(a);
    const double hold_s = bp.long_press ? 0.7 : 0.15;
    set_buttons(when, static_cast<std::uint8_t>(buttons | (1u << bp.button)));
    set_buttons(when + hold_s, buttons);
    return hold_s;
  };

  PenTool tool = PenTool::Draw;  // the pen driver's, as its presses change it
  auto track = [&tool](PenAction a) {
    if (a == PenAction::NextTool || a == PenAction::PrevTool) tool = next_pen_tool(tool, a == PenAction::NextTool);
  };
  hold(s.lead_in);
  for (const auto& st : s.strokes) {
    CompiledStroke cs;
    cs.tap = st.tap;
    cs.true_curve = aimed_path(*s.truth, st, 0.001);
    const ArcPath aimed = ArcPath::of(cs.true_curve);
    cs.aimed_start = cs.true_curve.front();
    cs.aimed_end = cs.true_curve.back();
    // End offsets along the surface, blended over 20 mm (or a third of the stroke).
    const double blend = std::min(0.02, aimed.length() / 3);
    const Vector3d off_s =
        uniform(rng, h.end_offset[0], h.end_offset[1]) * random_tangent(s.truth->normal(cs.aimed_start), rng);
    const Vector3d off_e =
        uniform(rng, h.end_offset[0], h.end_offset[1]) * random_tangent(s.truth->normal(cs.aimed_end), rng);
    auto truth = s.truth;
    const double L = aimed.length();
    const bool tap = st.tap;
    auto on_path = [aimed, off_s, off_e, blend, L, truth, tap](double x) {
      const Vector3d p = aimed.at(x);
      if (tap) return truth->closest_point(p + off_s);  // a flick is placed as a whole
      const double ws = 1 - min_jerk(x / blend), we = min_jerk((x - (L - blend)) / blend);
      const Vector3d q = p + ws * off_s + we * off_e;
      // Back onto the surface; the offset is tangential, so this only removes its curvature error.
      return truth->closest_point(q);
    };
    cs.start = on_path(0);
    cs.end = on_path(L);
    // Approach: above the start along the axis, then down to it.
    const Vector3d above = cs.start + h.lift * lift_dir(cs.start);
    move(above, std::clamp((above - cur).norm() / 0.25, 0.6, 2.0), 0.5 * h.lift);
    double hover_t = t;
    hold(h.hover);
    std::vector<PenAction> presses = st.tool ? tool_presses(tool, *st.tool) : std::vector<PenAction>{};
    presses.insert(presses.end(), st.before.begin(), st.before.end());
    for (const auto a : presses) {
      hover_t += click(a, hover_t) + 0.2;
      track(a);
      if (hover_t > t) hold(hover_t - t);
    }
    cs.tool = tool;
    move(cs.start, 0.35, 0.0);
    hold(h.dwell);
    buttons = 1;
    set_buttons(t, buttons);
    cs.press_t = t;
    hold(h.dwell);  // pressed at rest on the start point before moving, as at the end before releasing
    const double T = std::max(0.5, L / h.speed);
    {
      const double t0 = t;
      pieces.push_back({t0, T, [on_path, L, T](double u) { return on_path(L * min_jerk(u / T)); }});
      for (std::size_t k = 0; k < st.during.size(); ++k) click(st.during[k], t0 + T * (k + 1) / (st.during.size() + 1));
      t += T;
      cur = cs.end;
    }
    hold(h.dwell);
    buttons = 0;
    set_buttons(t, buttons);
    cs.release_t = t;
    for (double x = 0; x <= T + 1e-12; x += dt) cs.drawn_path.push_back(on_path(L * min_jerk(x / T)));
    // Retreat along the axis; after-presses happen while retreating/hovering.
    double after_t = t + 0.1;
    move(cur + h.lift * lift_dir(cur), 0.35, 0.0);
    for (const auto a : st.after) after_t += click(a, after_t) + 0.2, track(a);
    if (after_t > t) hold(after_t - t);
    out.strokes.push_back(std::move(cs));
  }
  move(s.start_tip, 1.0, 0.5 * h.lift);
  hold(s.lead_out);

  // Sample the timeline: position = piece tip + tremor, orientation from the wobbling axis.
  std::vector<Keyframe> keys;
  std::size_t pi = 0;
  const double total = t;
  const int n = static_cast<int>(std::floor(total / dt));
  for (int i = 0; i <= n; ++i) {
    const double ti = i * dt;
    while (pi + 1 < pieces.size() && ti >= pieces[pi].t0 + pieces[pi].duration) ++pi;
    const Piece& p = pieces[pi];
    const Vector3d tip = p.tip(std::clamp(ti - p.t0, 0.0, p.duration)) + out.tremor.at(ti);
    Keyframe k;
    k.t = ti;
    k.pose = pose_from_axis(tip, axis_at(ti), 0.0);
    keys.push_back(k);
  }
  // Buttons: each change at its keyframe (the next sample at or after its time).
  std::stable_sort(button_changes.begin(), button_changes.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& [when, mask] : button_changes) {
    const auto i = std::min<std::size_t>(keys.size() - 1, static_cast<std::size_t>(std::ceil(when / dt - 1e-9)));
    keys[i].buttons = mask;
  }
  MotionBuilder b(keys.front().pose);
  b.keyframes(keys);
  out.motion = b.build();
  return out;
}

}  // namespace fires::motion
