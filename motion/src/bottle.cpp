// The bottle of revolution with an optional toroidal handle (fires/motion/session.hpp,
// make_bottle): the analytic ground truth of the `bottle` session (thesis Figs. 7.4, 7.5, 7.10).
// The solid is the union of the body — the points of the meridian half-plane (ρ, h) with
// 0 ≤ h ≤ H and ρ ≤ r(h), r the monotone cubic Hermite interpolant of the profile knots, revolved
// about the axis — and the handle, a torus whose centre circle lies in the plane of the axis and
// `handle_direction`. Distances are computed in the meridian plane against the profile sampled
// every 0.25 mm (chord sag ≤ 1 µm for the profile curvatures a bottle has) and analytically for
// the torus.
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "fires/motion/session.hpp"

namespace fires::motion {

using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {

constexpr double kPi = 3.141592653589793;

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

/// Monotone piecewise cubic Hermite interpolation (Fritsch–Carlson): C¹, no overshoot between
/// knots, so a flat stretch of the profile stays flat.
class Pchip {
 public:
  explicit Pchip(const std::vector<std::array<double, 2>>& knots) {
    for (const auto& k : knots) x_.push_back(k[0]), y_.push_back(k[1]);
    const std::size_t n = x_.size();
    std::vector<double> delta(n - 1);
    for (std::size_t i = 0; i + 1 < n; ++i) delta[i] = (y_[i + 1] - y_[i]) / (x_[i + 1] - x_[i]);
    m_.assign(n, 0.0);
    m_[0] = delta[0];
    m_[n - 1] = delta[n - 2];
    for (std::size_t i = 1; i + 1 < n; ++i) {
      if (delta[i - 1] * delta[i] <= 0) continue;  // a local extremum or a flat side: horizontal tangent
      const double h0 = x_[i] - x_[i - 1], h1 = x_[i + 1] - x_[i];
      const double w1 = 2 * h1 + h0, w2 = h1 + 2 * h0;
      m_[i] = (w1 + w2) / (w1 / delta[i - 1] + w2 / delta[i]);  // weighted harmonic mean
    }
    if (n > 2 && delta[0] * m_[1] <= 0) m_[0] = 0;
  }
  double operator()(double x) const {
    x = std::clamp(x, x_.front(), x_.back());
    std::size_t i = static_cast<std::size_t>(std::upper_bound(x_.begin(), x_.end(), x) - x_.begin());
    i = std::clamp<std::size_t>(i, 1, x_.size() - 1) - 1;
    const double h = x_[i + 1] - x_[i], t = (x - x_[i]) / h;
    const double t2 = t * t, t3 = t2 * t;
    return (2 * t3 - 3 * t2 + 1) * y_[i] + (t3 - 2 * t2 + t) * h * m_[i] + (-2 * t3 + 3 * t2) * y_[i + 1] +
           (t3 - t2) * h * m_[i + 1];
  }
  double front() const { return x_.front(); }
  double back() const { return x_.back(); }

 private:
  std::vector<double> x_, y_, m_;
};

class Bottle final : public TruthShape {
 public:
  explicit Bottle(const BottleSpec& s) : spec_(s), r_(check(s)) {
    a_ = s.axis.normalized();
    e1_ = (s.handle_direction - s.handle_direction.dot(a_) * a_).normalized();
    e2_ = a_.cross(e1_);
    height_ = s.profile.back()[0];
    // The meridian boundary: bottom cap, the profile every 0.25 mm, top cap (not the axis).
    meridian_.push_back({0.0, 0.0});
    const int n = std::max(8, static_cast<int>(std::ceil(height_ / 0.00025)));
    for (int i = 0; i <= n; ++i) {
      const double h = height_ * i / n;
      meridian_.push_back({r_(h), h});
    }
    meridian_.push_back({0.0, height_});
    double rmax = 0;
    for (const auto& p : meridian_) rmax = std::max(rmax, p.x());
    rmax_ = rmax;
    if (s.handle) {
      torus_center_ = s.base + s.handle_height * a_ + s.handle_offset * e1_;
    }
  }

  double signed_distance(const Vector3d& p) const override {
    const double b = body_distance(p);
    return spec_.handle ? std::min(b, torus_distance(p)) : b;
  }
  Vector3d closest_point(const Vector3d& p) const override {
    const Vector3d qb = body_closest(p);
    if (!spec_.handle) return qb;
    const Vector3d qt = torus_closest(p);
    // The union's surface: the closest point of each part that is not inside the other part.
    const bool b_ok = torus_distance(qb) >= -1e-9, t_ok = body_distance(qt) >= -1e-9;
    const double db = (p - qb).norm(), dt = (p - qt).norm();
    if (b_ok && (!t_ok || db <= dt)) return qb;
    if (t_ok) return qt;
    return db <= dt ? qb : qt;  // in the crease where the parts meet: either is (almost) on it
  }
  Vector3d normal(const Vector3d& p) const override {
    const Vector3d q = closest_point(p);
    if (spec_.handle && std::abs(torus_distance(q)) < std::abs(body_distance(q))) return torus_normal(q);
    return body_normal(q);
  }
  bool enclosed(const Vector3d& p) const override {
    const double b = body_distance(p);
    const double t = spec_.handle ? torus_distance(p) : std::numeric_limits<double>::infinity();
    if (std::abs(b) <= 1e-6 && t >= -1e-6) {
      const double h = (p - spec_.base).dot(a_);
      return h >= spec_.enclosed_heights[0] - 1e-9 && h <= spec_.enclosed_heights[1] + 1e-9;
    }
    return std::abs(t) <= 1e-6 && b >= -1e-6;
  }
  TruthMesh enclosed_mesh(double spacing) const override {
    require(spacing > 0, "enclosed_mesh: spacing must be > 0 m");
    TruthMesh m;
    // The body's side between the enclosed heights: rings every `spacing` of profile arc length.
    const double h0 = spec_.enclosed_heights[0], h1 = spec_.enclosed_heights[1];
    std::vector<double> hs{h0};
    {
      const int fine = 2000;
      double arc = 0, next = spacing;
      double hp = h0, rp = r_(h0);
      for (int i = 1; i <= fine; ++i) {
        const double h = h0 + (h1 - h0) * i / fine, r = r_(h);
        arc += std::hypot(h - hp, r - rp);
        hp = h, rp = r;
        if (arc >= next && h < h1 - 0.5 * spacing) hs.push_back(h), next += spacing;
      }
      hs.push_back(h1);
    }
    const int nu = std::max(12, static_cast<int>(std::ceil(2 * kPi * rmax_ / spacing)));
    grid(
        m, static_cast<int>(hs.size()), nu,
        [&](int j, int i) {
          const double th = 2 * kPi * i / nu, h = hs[static_cast<std::size_t>(j)];
          return Vector3d(spec_.base + h * a_ + r_(h) * (std::cos(th) * e1_ + std::sin(th) * e2_));
        },
        [&](const Vector3d& q) { return !spec_.handle || torus_distance(q) >= -1e-9; });
    if (spec_.handle) {
      const double R = spec_.handle_radius, rt = spec_.tube_radius;
      const int nbig = std::max(12, static_cast<int>(std::ceil(2 * kPi * (R + rt) / spacing)));
      const int nsmall = std::max(8, static_cast<int>(std::ceil(2 * kPi * rt / spacing)));
      // Rows around the tube's circle (closed), columns around its cross-section (closed).
      grid(
          m, nbig + 1, nsmall,
          [&](int j, int i) {
            const double phi = 2 * kPi * j / nbig, psi = 2 * kPi * i / nsmall;
            const Vector3d radial = std::cos(phi) * e1_ + std::sin(phi) * a_;
            return Vector3d(torus_center_ + (R + rt * std::cos(psi)) * radial + rt * std::sin(psi) * e2_);
          },
          [&](const Vector3d& q) { return body_distance(q) >= -1e-9; });
    }
    return m;
  }

 private:
  static Pchip check(const BottleSpec& s) {
    require(s.base.allFinite() && s.axis.allFinite() && s.handle_direction.allFinite(), "bottle: non-finite vector");
    require(s.axis.norm() > 1e-12, "bottle: the axis must not be zero");
    require((s.handle_direction - s.handle_direction.dot(s.axis.normalized()) * s.axis.normalized()).norm() > 1e-6,
            "bottle: the handle direction must not be parallel to the axis");
    require(s.profile.size() >= 2, "bottle: the profile needs at least two [height, radius] knots");
    require(s.profile.front()[0] == 0.0, "bottle: the profile starts at height 0 (the base)");
    for (std::size_t i = 0; i < s.profile.size(); ++i) {
      require(s.profile[i][1] > 0, "bottle: profile radii must be > 0 m");
      if (i > 0) require(s.profile[i][0] > s.profile[i - 1][0], "bottle: profile heights must increase");
    }
    require(s.enclosed_heights[0] >= 0 && s.enclosed_heights[0] < s.enclosed_heights[1] &&
                s.enclosed_heights[1] <= s.profile.back()[0],
            "bottle: the enclosed heights must be increasing and within the profile");
    if (s.handle)
      require(s.handle_radius > 0 && s.tube_radius > 0 && s.tube_radius < s.handle_radius,
              "bottle: the handle needs 0 < tube_radius < radius");
    return Pchip(s.profile);
  }

  /// Meridian coordinates (ρ, h) of p and the unit radial direction of its half-plane.
  Vector2d meridian(const Vector3d& p, Vector3d& radial) const {
    const Vector3d l = p - spec_.base;
    const double h = l.dot(a_);
    const Vector3d r = l - h * a_;
    const double rho = r.norm();
    radial = rho > 1e-12 ? Vector3d(r / rho) : e1_;
    return {rho, h};
  }
  /// The closest point of the meridian boundary to q, and its segment. The profile's samples are
  /// uniform in height, so only the segments within the best distance found so far (in height)
  /// can hold a nearer point: the caps and the sample at q's height bound the search.
  Vector2d meridian_closest(const Vector2d& q, std::size_t& seg) const {
    double best = std::numeric_limits<double>::infinity();
    Vector2d out = meridian_.front();
    seg = 0;
    auto visit = [&](std::size_t i) {
      const Vector2d a = meridian_[i], d = meridian_[i + 1] - a;
      const double t = std::clamp((q - a).dot(d) / std::max(d.squaredNorm(), 1e-30), 0.0, 1.0);
      const Vector2d c = a + t * d;
      const double dist = (q - c).squaredNorm();
      if (dist < best) best = dist, out = c, seg = i;
    };
    const std::size_t caps_top = meridian_.size() - 2;  // segment (r(H), H) → (0, H)
    visit(0);
    visit(caps_top);
    // Profile segments 1 .. caps_top − 1: segment k runs from height (k − 1)·dh to k·dh.
    const std::size_t n = caps_top - 1;
    const double dh = height_ / static_cast<double>(n);
    auto index_at = [&](double h) {
      return std::clamp<std::size_t>(static_cast<std::size_t>(std::max(0.0, std::floor(h / dh))) + 1, 1, n);
    };
    visit(index_at(q.y()));
    const double reach = std::sqrt(best) + dh;
    const std::size_t lo = index_at(q.y() - reach), hi = index_at(q.y() + reach);
    for (std::size_t k = lo; k <= hi; ++k) visit(k);
    return out;
  }
  bool inside_body(const Vector2d& q) const { return q.y() > 0 && q.y() < height_ && q.x() < r_(q.y()); }
  double body_distance(const Vector3d& p) const {
    Vector3d radial;
    const Vector2d q = meridian(p, radial);
    std::size_t seg;
    const double d = (q - meridian_closest(q, seg)).norm();
    return inside_body(q) ? -d : d;
  }
  Vector3d body_closest(const Vector3d& p) const {
    Vector3d radial;
    const Vector2d q = meridian(p, radial);
    std::size_t seg;
    const Vector2d c = meridian_closest(q, seg);
    return spec_.base + c.y() * a_ + c.x() * radial;
  }
  Vector3d body_normal(const Vector3d& p) const {
    Vector3d radial;
    const Vector2d q = meridian(p, radial);
    std::size_t seg;
    meridian_closest(q, seg);
    const Vector2d d = meridian_[seg + 1] - meridian_[seg];
    const Vector2d n = Vector2d(d.y(), -d.x()).normalized();  // the boundary runs counter-clockwise: out is right
    return (n.x() * radial + n.y() * a_).normalized();
  }
  /// The torus: the centre circle's point nearest p and the distance to it.
  Vector3d ring_point(const Vector3d& p) const {
    const Vector3d w = p - torus_center_;
    Vector3d v = w - w.dot(e2_) * e2_;
    if (v.norm() < 1e-12) v = e1_;
    return torus_center_ + spec_.handle_radius * v.normalized();
  }
  double torus_distance(const Vector3d& p) const { return (p - ring_point(p)).norm() - spec_.tube_radius; }
  Vector3d torus_normal(const Vector3d& p) const {
    const Vector3d c = ring_point(p);
    const Vector3d d = p - c;
    return d.norm() > 1e-12 ? Vector3d(d.normalized()) : e2_;
  }
  Vector3d torus_closest(const Vector3d& p) const { return ring_point(p) + spec_.tube_radius * torus_normal(p); }

  /// Appends a grid of rows j (open: rows 0..nj−1) × columns i (closed: i = nu wraps to 0), keeping
  /// the triangles whose three vertices `keep`.
  template <class At, class Keep>
  static void grid(TruthMesh& m, int nj, int nu, At at, Keep keep) {
    const int base = static_cast<int>(m.vertices.size());
    std::vector<char> kept;
    for (int j = 0; j < nj; ++j)
      for (int i = 0; i < nu; ++i) {
        m.vertices.push_back(at(j, i));
        kept.push_back(keep(m.vertices.back()) ? 1 : 0);
      }
    auto id = [&](int i, int j) { return j * nu + (i % nu); };
    for (int j = 0; j + 1 < nj; ++j)
      for (int i = 0; i < nu; ++i) {
        const int a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
        for (const auto& t : {std::array<int, 3>{a, b, c}, std::array<int, 3>{a, c, d}})
          if (kept[t[0]] && kept[t[1]] && kept[t[2]]) m.triangles.push_back({base + t[0], base + t[1], base + t[2]});
      }
  }

  BottleSpec spec_;
  Pchip r_;
  Vector3d a_, e1_, e2_, torus_center_ = Vector3d::Zero();
  double height_ = 0, rmax_ = 0;
  std::vector<Vector2d> meridian_;
};

}  // namespace

double BottleSpec::radius_at(double h) const { return Pchip(profile)(h); }

std::shared_ptr<const TruthShape> make_bottle(const BottleSpec& spec) { return std::make_shared<Bottle>(spec); }

}  // namespace fires::motion
