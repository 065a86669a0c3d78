// Curve geometry for the ISS tools (see the header).
#include "fires/geometry/iss/curve_geometry.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>

#include "fires/geometry/iss/tolerances.hpp"

namespace fires::geometry::iss {

std::string IssTolerances::check() const {
  auto positive = [](double x) { return std::isfinite(x) && x > 0.0; };
  if (!positive(intersect)) return "tolerance 'intersect' must be a positive length.";
  if (!positive(snap)) return "tolerance 'snap' must be a positive length.";
  if (!positive(merge)) return "tolerance 'merge' must be a positive length.";
  if (!positive(spacing)) return "tolerance 'spacing' must be a positive length.";
  if (!positive(span)) return "tolerance 'span' must be a positive length.";
  if (!positive(corner_arm)) return "tolerance 'corner_arm' must be a positive length.";
  if (!(corner_angle > 0.0 && corner_angle < M_PI))
    return "tolerance 'corner_angle' must lie between 0 and 180 degrees.";
  if (!positive(max_contact)) return "tolerance 'max_contact' must be a positive length.";
  if (!positive(select)) return "tolerance 'select' must be a positive length.";
  if (!(std::isfinite(closure_ratio) && closure_ratio >= 1.0)) return "tolerance 'closure_ratio' must be at least 1.";
  if (!positive(closure_flatness)) return "tolerance 'closure_flatness' must be positive.";
  if (!positive(align_max_rms)) return "tolerance 'align_max_rms' must be a positive length.";
  if (merge > intersect) return "tolerance 'merge' must not exceed 'intersect'.";
  return "";
}

double polyline_length(const Points& p) {
  double l = 0.0;
  for (std::size_t i = 1; i < p.size(); ++i) l += (p[i] - p[i - 1]).norm();
  return l;
}

std::vector<double> arc_lengths(const Points& p) {
  std::vector<double> s(p.size(), 0.0);
  for (std::size_t i = 1; i < p.size(); ++i) s[i] = s[i - 1] + (p[i] - p[i - 1]).norm();
  return s;
}

Eigen::Vector3d point_at_arc_length(const Points& p, const std::vector<double>& arc, double s) {
  if (p.size() == 1 || s <= 0.0) return p.front();
  if (s >= arc.back()) return p.back();
  const auto it = std::upper_bound(arc.begin(), arc.end(), s);
  const std::size_t j = static_cast<std::size_t>(it - arc.begin());  // arc[j-1] <= s < arc[j]
  const double l = arc[j] - arc[j - 1];
  const double a = l > 0.0 ? (s - arc[j - 1]) / l : 0.0;
  return p[j - 1] + a * (p[j] - p[j - 1]);
}

Points drop_close_points(const Points& p, double min_gap) {
  Points out;
  for (const auto& q : p)
    if (out.empty() || (q - out.back()).norm() >= min_gap) out.push_back(q);
  // The last input point always ends the result.
  if (!p.empty() && out.back() != p.back()) {
    if (out.size() >= 2)
      out.back() = p.back();
    else
      out.push_back(p.back());
  }
  return out;
}

Points resample(const Points& p, double spacing) {
  if (p.size() < 2) return p;
  const auto arc = arc_lengths(p);
  const double total = arc.back();
  const std::size_t n = std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(total / spacing - 1e-9)));
  Points out;
  out.reserve(n + 1);
  out.push_back(p.front());
  for (std::size_t k = 1; k < n; ++k) out.push_back(point_at_arc_length(p, arc, total * static_cast<double>(k) / n));
  out.push_back(p.back());
  return out;
}

PolylinePoint closest_on_polyline(const Points& poly, const Eigen::Vector3d& p) {
  PolylinePoint best;
  best.distance = (poly.front() - p).norm();
  best.point = poly.front();
  for (std::size_t i = 0; i + 1 < poly.size(); ++i) {
    const Eigen::Vector3d d = poly[i + 1] - poly[i];
    const double l2 = d.squaredNorm();
    const double t = l2 > 0.0 ? std::clamp((p - poly[i]).dot(d) / l2, 0.0, 1.0) : 0.0;
    const Eigen::Vector3d q = poly[i] + t * d;
    const double dist = (q - p).norm();
    if (dist < best.distance) best = {dist, i, t, q};
  }
  return best;
}

double segment_segment(const Eigen::Vector3d& p1, const Eigen::Vector3d& q1, const Eigen::Vector3d& p2,
                       const Eigen::Vector3d& q2, double* s_out, double* t_out) {
  // Closest points of two segments (the standard clamped solution).
  const Eigen::Vector3d d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0.0, t = 0.0;
  constexpr double eps = 1e-30;
  if (a <= eps && e <= eps) {
    s = t = 0.0;
  } else if (a <= eps) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= eps) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > eps ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  if (s_out) *s_out = s;
  if (t_out) *t_out = t;
  return ((p1 + s * d1) - (p2 + t * d2)).norm();
}

Plane fit_plane(const Points& pts) {
  Plane pl;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : pts) c += p;
  c /= static_cast<double>(std::max<std::size_t>(1, pts.size()));
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) cov += (p - c) * (p - c).transpose();
  cov /= static_cast<double>(std::max<std::size_t>(1, pts.size()));
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  pl.origin = c;
  pl.normal = es.eigenvectors().col(0).normalized();
  pl.u = es.eigenvectors().col(2).normalized();
  pl.v = pl.normal.cross(pl.u).normalized();
  pl.spread = Eigen::Vector3d(es.eigenvalues()(2), es.eigenvalues()(1), es.eigenvalues()(0));
  return pl;
}

Eigen::Vector3d vector_area(const Points& loop) {
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  if (loop.empty()) return a;
  const Eigen::Vector3d o = loop.front();
  for (std::size_t i = 0; i < loop.size(); ++i) a += (loop[i] - o).cross(loop[(i + 1) % loop.size()] - o);
  return 0.5 * a;
}

std::vector<std::size_t> find_corners(const Points& p, bool closed, double arm, double angle) {
  const std::size_t n = p.size();
  std::vector<std::size_t> out;
  if (n < 3) return out;
  Points q = p;
  if (closed) q.push_back(p.front());
  const auto arc = arc_lengths(q);
  const double total = arc.back();
  if (closed ? total < 4 * arm : total < 2 * arm) return out;
  auto at = [&](double s) {
    if (closed) {
      s = std::fmod(s, total);
      if (s < 0) s += total;
    }
    return point_at_arc_length(q, arc, s);
  };
  std::vector<double> turn(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    if (!closed && (arc[i] < arm || arc[i] > total - arm)) continue;
    const Eigen::Vector3d a = at(arc[i] - arm) - p[i], b = at(arc[i] + arm) - p[i];
    const double na = a.norm(), nb = b.norm();
    if (na <= 0 || nb <= 0) continue;
    turn[i] = M_PI - std::acos(std::clamp(a.dot(b) / (na * nb), -1.0, 1.0));
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (turn[i] <= angle) continue;
    bool is_max = true;
    for (std::size_t j = 0; j < n && is_max; ++j) {
      if (j == i) continue;
      double d = std::abs(arc[j] - arc[i]);
      if (closed) d = std::min(d, total - d);
      if (d > arm) continue;
      if (turn[j] > turn[i] || (turn[j] == turn[i] && j < i)) is_max = false;
    }
    if (is_max) out.push_back(i);
  }
  return out;
}

namespace {

// Non-zero cubic B-spline basis values at u for the clamped uniform knot vector of `spans`
// spans: returns the first control point index k (values for k..k+3).
std::size_t cubic_basis(double u, std::size_t spans, double* N) {
  const double x = std::clamp(u, 0.0, 1.0) * static_cast<double>(spans);
  std::size_t span = std::min<std::size_t>(static_cast<std::size_t>(x), spans - 1);
  // Knots: t_j for j = 0..spans+6 with t_0..t_3 = 0, t_{spans+3}..t_{spans+6} = spans.
  auto knot = [&](long j) { return static_cast<double>(std::clamp<long>(j - 3, 0, static_cast<long>(spans))); };
  const long s = static_cast<long>(span) + 3;  // knot interval [t_s, t_{s+1})
  double left[4], right[4];
  N[0] = 1.0;
  for (int j = 1; j <= 3; ++j) {
    left[j] = x - knot(s + 1 - j);
    right[j] = knot(s + j) - x;
    double saved = 0.0;
    for (int r = 0; r < j; ++r) {
      const double den = right[r + 1] + left[j - r];
      const double temp = den != 0.0 ? N[r] / den : 0.0;
      N[r] = saved + right[r + 1] * temp;
      saved = left[j - r] * temp;
    }
    N[j] = saved;
  }
  return span;  // control points span .. span+3
}

}  // namespace

Points fit_constrained_spline(const Points& samples, const Eigen::Vector3d& start, const Eigen::Vector3d& end,
                              double span_length, double spacing, double taper_start, double taper_end) {
  Points chain;
  chain.reserve(samples.size() + 2);
  chain.push_back(start);
  for (const auto& s : samples)
    if ((s - chain.back()).norm() > 1e-12) chain.push_back(s);
  if ((end - chain.back()).norm() > 1e-12 || chain.size() == 1) chain.push_back(end);
  const auto arc = arc_lengths(chain);
  const double total = arc.back();
  Points out;
  if (chain.size() <= 2 || !(total > 0.0)) {
    out = resample(Points{start, end}, spacing);
  } else {
    const std::size_t spans = std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(total / span_length)));
    const std::size_t nc = spans + 3, ni = nc - 2;
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(static_cast<long>(ni), static_cast<long>(ni));
    Eigen::MatrixXd B = Eigen::MatrixXd::Zero(static_cast<long>(ni), 3);
    double wsum = 0.0;
    for (std::size_t i = 1; i + 1 < chain.size(); ++i) {
      const double u = arc[i] / total;
      const double r0 = taper_start > 0.0 ? std::min(1.0, arc[i] / taper_start) : 1.0;
      const double r1 = taper_end > 0.0 ? std::min(1.0, (total - arc[i]) / taper_end) : 1.0;
      const double r = std::min(r0, r1);
      const double w = 0.01 + 0.99 * r * r;
      double N[4];
      const std::size_t k0 = cubic_basis(u, spans, N);
      Eigen::RowVector3d rhs = chain[i].transpose();
      for (int a = 0; a < 4; ++a) {
        const std::size_t ka = k0 + static_cast<std::size_t>(a);
        if (ka == 0) rhs -= N[a] * start.transpose();
        if (ka == nc - 1) rhs -= N[a] * end.transpose();
      }
      for (int a = 0; a < 4; ++a) {
        const std::size_t ka = k0 + static_cast<std::size_t>(a);
        if (ka == 0 || ka == nc - 1) continue;
        B.row(static_cast<long>(ka - 1)) += w * N[a] * rhs;
        for (int b = 0; b < 4; ++b) {
          const std::size_t kb = k0 + static_cast<std::size_t>(b);
          if (kb == 0 || kb == nc - 1) continue;
          A(static_cast<long>(ka - 1), static_cast<long>(kb - 1)) += w * N[a] * N[b];
        }
      }
      wsum += w;
    }
    // Second differences of the control points (fixed ends included), weight λ.
    const double lambda = 1e-4 * wsum / static_cast<double>(nc);
    for (std::size_t k = 1; k + 1 < nc; ++k) {
      const std::size_t idx[3] = {k - 1, k, k + 1};
      const double coef[3] = {1.0, -2.0, 1.0};
      for (int a = 0; a < 3; ++a) {
        if (idx[a] == 0 || idx[a] == nc - 1) continue;
        Eigen::RowVector3d rhs = Eigen::RowVector3d::Zero();
        for (int b = 0; b < 3; ++b) {
          if (idx[b] == 0)
            rhs -= coef[b] * start.transpose();
          else if (idx[b] == nc - 1)
            rhs -= coef[b] * end.transpose();
          else
            A(static_cast<long>(idx[a] - 1), static_cast<long>(idx[b] - 1)) += lambda * coef[a] * coef[b];
        }
        B.row(static_cast<long>(idx[a] - 1)) += lambda * coef[a] * rhs;
      }
    }
    const Eigen::MatrixXd C = A.ldlt().solve(B);
    std::vector<Eigen::Vector3d> ctrl(nc);
    ctrl.front() = start;
    ctrl.back() = end;
    for (std::size_t k = 1; k + 1 < nc; ++k) ctrl[k] = C.row(static_cast<long>(k - 1)).transpose();
    bool finite = true;
    for (const auto& c : ctrl) finite = finite && c.allFinite();
    if (!finite) {
      out = resample(chain, spacing);
    } else {
      // Dense evaluation, then equal arc-length steps.
      const std::size_t m = std::max<std::size_t>(64, 16 * spans);
      Points dense;
      dense.reserve(m + 1);
      for (std::size_t j = 0; j <= m; ++j) {
        const double u = static_cast<double>(j) / static_cast<double>(m);
        double N[4];
        const std::size_t k0 = cubic_basis(u, spans, N);
        Eigen::Vector3d p = Eigen::Vector3d::Zero();
        for (int a = 0; a < 4; ++a) p += N[a] * ctrl[k0 + static_cast<std::size_t>(a)];
        dense.push_back(p);
      }
      dense.front() = start;
      dense.back() = end;
      out = resample(dense, spacing);
    }
  }
  out.front() = start;
  out.back() = end;
  // No coincident consecutive points.
  Points clean;
  for (const auto& p : out)
    if (clean.empty() || (p - clean.back()).norm() > 1e-12) clean.push_back(p);
  if (clean.size() < 2) clean = {start, end};
  clean.back() = end;
  return clean;
}

bool point_in_polygon(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p) {
  int winding = 0;
  const std::size_t n = poly.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& a = poly[i];
    const Eigen::Vector2d& b = poly[(i + 1) % n];
    const double cross = (b.x() - a.x()) * (p.y() - a.y()) - (p.x() - a.x()) * (b.y() - a.y());
    if (a.y() <= p.y()) {
      if (b.y() > p.y() && cross > 0) ++winding;
    } else if (b.y() <= p.y() && cross < 0) {
      --winding;
    }
  }
  return winding != 0;
}

double signed_distance_to_polygon(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p) {
  double best = std::numeric_limits<double>::infinity();
  const std::size_t n = poly.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d a = poly[i], d = poly[(i + 1) % n] - a;
    const double l2 = d.squaredNorm();
    const double t = l2 > 0 ? std::clamp((p - a).dot(d) / l2, 0.0, 1.0) : 0.0;
    best = std::min(best, (a + t * d - p).norm());
  }
  return point_in_polygon(poly, p) ? best : -best;
}

bool segments_cross_2d(const Eigen::Vector2d& a0, const Eigen::Vector2d& a1, const Eigen::Vector2d& b0,
                       const Eigen::Vector2d& b1, double* s, double* t) {
  const Eigen::Vector2d r = a1 - a0, q = b1 - b0, w = b0 - a0;
  const double den = r.x() * q.y() - r.y() * q.x();
  if (std::abs(den) < 1e-300) return false;
  const double ss = (w.x() * q.y() - w.y() * q.x()) / den;
  const double tt = (w.x() * r.y() - w.y() * r.x()) / den;
  if (ss < 0.0 || ss > 1.0 || tt < 0.0 || tt > 1.0) return false;
  if (s) *s = ss;
  if (t) *t = tt;
  return true;
}

}  // namespace fires::geometry::iss
