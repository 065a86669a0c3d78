#include "fires/curve_smoother/bspline.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Cholesky>

namespace fires::curve_smoother {

namespace {

// Knot span index of u (Piegl & Tiller, A2.1) for a clamped knot vector.
int find_span(const std::vector<double>& U, int p, int n_ctrl, double u) {
  const int n = n_ctrl - 1;
  if (u >= U[static_cast<std::size_t>(n + 1)]) return n;
  if (u <= U[static_cast<std::size_t>(p)]) return p;
  const auto it = std::upper_bound(U.begin() + p, U.begin() + n + 2, u);
  return static_cast<int>(it - U.begin()) - 1;
}

// Non-zero basis functions N_{span−p..span, p}(u) and their first derivatives (A2.3, order 1).
void basis(const std::vector<double>& U, int p, int span, double u, double* N, double* dN) {
  double left[8], right[8], ndu[8][8];
  ndu[0][0] = 1.0;
  for (int j = 1; j <= p; ++j) {
    left[j] = u - U[static_cast<std::size_t>(span + 1 - j)];
    right[j] = U[static_cast<std::size_t>(span + j)] - u;
    double saved = 0.0;
    for (int r = 0; r < j; ++r) {
      ndu[j][r] = right[r + 1] + left[j - r];
      const double tmp = ndu[r][j - 1] / ndu[j][r];
      ndu[r][j] = saved + right[r + 1] * tmp;
      saved = left[j - r] * tmp;
    }
    ndu[j][j] = saved;
  }
  for (int j = 0; j <= p; ++j) N[j] = ndu[j][p];
  if (!dN) return;
  for (int r = 0; r <= p; ++r) {
    double d = 0;
    if (r >= 1) d += ndu[r - 1][p - 1] / ndu[p][r - 1];
    if (r <= p - 1) d -= ndu[r][p - 1] / ndu[p][r];
    dN[r] = p * d;
  }
}

}  // namespace

Eigen::Vector3d BSpline::eval(double u) const {
  u = std::clamp(u, 0.0, 1.0);
  const int n = static_cast<int>(control_points.size());
  const int span = find_span(knots, degree, n, u);
  double N[8];
  basis(knots, degree, span, u, N, nullptr);
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int j = 0; j <= degree; ++j) c += N[j] * control_points[static_cast<std::size_t>(span - degree + j)];
  return c;
}

Eigen::Vector3d BSpline::derivative(double u) const {
  u = std::clamp(u, 0.0, 1.0);
  const int n = static_cast<int>(control_points.size());
  const int span = find_span(knots, degree, n, u);
  double N[8], dN[8];
  basis(knots, degree, span, u, N, dN);
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int j = 0; j <= degree; ++j) c += dN[j] * control_points[static_cast<std::size_t>(span - degree + j)];
  return c;
}

FitResult fit_bspline(const std::vector<Eigen::Vector3d>& points, const std::vector<double>& weights,
                      const FitParams& params) {
  const int m = static_cast<int>(points.size());
  if (m < 2) throw std::invalid_argument("B-spline fit needs at least 2 points");
  if (!weights.empty() && weights.size() != points.size())
    throw std::invalid_argument("B-spline fit: one weight per point expected");
  for (double w : weights)
    if (!(w >= 0) || !std::isfinite(w)) throw std::invalid_argument("B-spline fit: weights must be finite and >= 0");
  if (!(params.span_length > 0)) throw std::invalid_argument("B-spline fit: span length must be > 0");

  FitResult out;
  // Chord-length parameters over the points that carry weight (a zero-weight point must not
  // bend the parameterisation either; it takes its predecessor's parameter).
  auto weight_of = [&](int k) { return weights.empty() ? 1.0 : weights[static_cast<std::size_t>(k)]; };
  out.params.assign(static_cast<std::size_t>(m), 0.0);
  int last = -1;
  for (int k = 0; k < m; ++k) {
    const bool counts = weight_of(k) > 0 || k == 0 || k == m - 1;
    double u = last >= 0 ? out.params[static_cast<std::size_t>(last)] : 0.0;
    if (counts && last >= 0) u += (points[static_cast<std::size_t>(k)] - points[static_cast<std::size_t>(last)]).norm();
    out.params[static_cast<std::size_t>(k)] = u;
    if (counts) last = k;
  }
  const double L = out.params.back();
  if (!(L > 0)) throw std::invalid_argument("B-spline fit: the points have zero length");
  for (double& u : out.params) u /= L;

  const int p = 3;
  // At least ~3 samples per span: a span with fewer is held only by the regulariser and rings.
  const int spans =
      std::max(1, std::min(static_cast<int>(std::lround(L / params.span_length)), std::max(1, (m - 1) / 3)));
  const int n = spans + p;  // control points
  BSpline& s = out.spline;
  s.degree = p;
  s.knots.assign(static_cast<std::size_t>(n + p + 1), 0.0);
  // Interior knots at quantiles of the samples' parameters (each span holds about as many
  // samples; a gap in the samples falls inside a span with data on both sides instead of
  // leaving spans held only by the regulariser, where the fit can swing), uniform when the
  // quantiles do not increase strictly.
  std::vector<double> used;
  for (int k = 0; k < m; ++k)
    if (weight_of(k) > 0) used.push_back(out.params[static_cast<std::size_t>(k)]);
  for (int i = 0; i <= spans; ++i) s.knots[static_cast<std::size_t>(p + i)] = static_cast<double>(i) / spans;
  if (params.knots_at_quantiles && used.size() >= static_cast<std::size_t>(spans + 1)) {
    std::vector<double> q(static_cast<std::size_t>(spans + 1));
    q.front() = 0;
    q.back() = 1;
    for (int i = 1; i < spans; ++i) {
      const double pos = static_cast<double>(i) * static_cast<double>(used.size() - 1) / spans;
      const auto lo = static_cast<std::size_t>(pos);
      const double f = pos - static_cast<double>(lo);
      q[static_cast<std::size_t>(i)] = used[lo] + f * (used[std::min(lo + 1, used.size() - 1)] - used[lo]);
    }
    bool increasing = true;
    for (int i = 1; i <= spans; ++i)
      increasing &= q[static_cast<std::size_t>(i)] > q[static_cast<std::size_t>(i - 1)] + 1e-9;
    if (increasing)
      for (int i = 0; i <= spans; ++i) s.knots[static_cast<std::size_t>(p + i)] = q[static_cast<std::size_t>(i)];
  }
  for (int i = 0; i < p; ++i) s.knots[static_cast<std::size_t>(n + 1 + i)] = 1.0;
  s.control_points.assign(static_cast<std::size_t>(n), Eigen::Vector3d::Zero());
  s.control_points.front() = points.front();  // end points interpolated (clamped knots)
  s.control_points.back() = points.back();

  // Normal equations for the interior control points 1..n−2.
  const int ni = n - 2;
  if (ni > 0) {
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(ni, ni);
    Eigen::MatrixXd B = Eigen::MatrixXd::Zero(ni, 3);
    double wsum = 0;
    for (int k = 0; k < m; ++k) {
      const double w = weights.empty() ? 1.0 : weights[static_cast<std::size_t>(k)];
      wsum += w;
      if (w == 0) continue;
      const double u = out.params[static_cast<std::size_t>(k)];
      const int span = find_span(s.knots, p, n, u);
      double N[8];
      basis(s.knots, p, span, u, N, nullptr);
      // Residual target: Q_k minus the fixed end control points' contribution.
      Eigen::Vector3d q = points[static_cast<std::size_t>(k)];
      for (int j = 0; j <= p; ++j) {
        const int c = span - p + j;
        if (c == 0) q -= N[j] * s.control_points.front();
        if (c == n - 1) q -= N[j] * s.control_points.back();
      }
      for (int a = 0; a <= p; ++a) {
        const int ca = span - p + a - 1;
        if (ca < 0 || ca >= ni) continue;
        B.row(ca) += w * N[a] * q.transpose();
        for (int b = 0; b <= p; ++b) {
          const int cb = span - p + b - 1;
          if (cb < 0 || cb >= ni) continue;
          A(ca, cb) += w * N[a] * N[b];
        }
      }
    }
    // Second-difference regulariser over all control points (the fixed ends move to the right side).
    const double lambda = params.smoothness * std::max(wsum / m, 1e-12);
    for (int j = 1; j + 1 < n; ++j) {
      const int idx[3] = {j - 1, j, j + 1};
      const double coef[3] = {1.0, -2.0, 1.0};
      for (int a = 0; a < 3; ++a) {
        const int ca = idx[a] - 1;
        if (ca < 0 || ca >= ni) continue;
        for (int b = 0; b < 3; ++b) {
          const int cb = idx[b] - 1;
          const double v = lambda * coef[a] * coef[b];
          if (cb >= 0 && cb < ni)
            A(ca, cb) += v;
          else
            B.row(ca) -= v * s.control_points[static_cast<std::size_t>(idx[b])].transpose();
        }
      }
    }
    const Eigen::MatrixXd X = A.ldlt().solve(B);
    for (int i = 0; i < ni; ++i) s.control_points[static_cast<std::size_t>(i + 1)] = X.row(i).transpose();
  }

  double se = 0;
  int counted = 0;
  for (int k = 0; k < m; ++k) {
    if (!(weight_of(k) > 0)) continue;
    se += (s.eval(out.params[static_cast<std::size_t>(k)]) - points[static_cast<std::size_t>(k)]).squaredNorm();
    ++counted;
  }
  out.rms_residual = counted ? std::sqrt(se / counted) : 0.0;
  return out;
}

FitResult fit_bspline_with_corners(const std::vector<Eigen::Vector3d>& points, const std::vector<double>& weights,
                                   const std::vector<std::size_t>& corners, const FitParams& params) {
  if (points.size() < 2) throw std::invalid_argument("B-spline fit needs at least 2 points");
  if (!weights.empty() && weights.size() != points.size())
    throw std::invalid_argument("B-spline fit: one weight per point expected");
  auto chord_of = [&](std::size_t a, std::size_t b) {
    double c = 0;
    for (std::size_t i = a + 1; i <= b; ++i) c += (points[i] - points[i - 1]).norm();
    return c;
  };
  // Pieces of at least 2 points and non-zero chord; a corner that would leave less is dropped.
  std::vector<std::size_t> bounds{0};
  for (std::size_t c : corners)
    if (c > bounds.back() && c + 1 < points.size() && chord_of(bounds.back(), c) > 0) bounds.push_back(c);
  while (bounds.size() > 1 && !(chord_of(bounds.back(), points.size() - 1) > 0)) bounds.pop_back();
  if (bounds.size() == 1) return fit_bspline(points, weights, params);
  bounds.push_back(points.size() - 1);
  // Chord length per piece: the share of [0, 1] each piece gets.
  std::vector<double> chord(bounds.size() - 1, 0.0);
  for (std::size_t k = 0; k + 1 < bounds.size(); ++k) chord[k] = chord_of(bounds[k], bounds[k + 1]);
  double total = 0;
  for (double c : chord) total += c;
  if (!(total > 0)) throw std::invalid_argument("B-spline fit: the points have zero length");

  FitResult out;
  BSpline& s = out.spline;
  s.degree = 3;
  s.knots.assign(4, 0.0);
  out.params.assign(points.size(), 0.0);
  double u0 = 0;
  for (std::size_t k = 0; k + 1 < bounds.size(); ++k) {
    const std::size_t a = bounds[k], b = bounds[k + 1];
    std::vector<Eigen::Vector3d> pp(points.begin() + static_cast<std::ptrdiff_t>(a),
                                    points.begin() + static_cast<std::ptrdiff_t>(b) + 1);
    std::vector<double> pw;
    if (!weights.empty())
      pw.assign(weights.begin() + static_cast<std::ptrdiff_t>(a), weights.begin() + static_cast<std::ptrdiff_t>(b) + 1);
    const double share = chord[k] / total;
    const double u1 = k + 2 == bounds.size() ? 1.0 : u0 + share;
    const FitResult f = fit_bspline(pp, pw, params);
    // Control points: the first piece's all, later pieces without their first (the shared corner).
    for (std::size_t i = (s.control_points.empty() ? 0 : 1); i < f.spline.control_points.size(); ++i)
      s.control_points.push_back(f.spline.control_points[i]);
    // Interior knots of the piece, then the corner knot 3 times (4 at the end: clamped).
    const auto& U = f.spline.knots;
    for (std::size_t i = 4; i + 4 < U.size(); ++i) s.knots.push_back(u0 + (u1 - u0) * U[i]);
    for (int r = 0; r < (k + 2 == bounds.size() ? 4 : 3); ++r) s.knots.push_back(u1);
    for (std::size_t i = a; i <= b; ++i) out.params[i] = u0 + (u1 - u0) * f.params[i - a];
    u0 = u1;
  }
  double se = 0;
  int counted = 0;
  for (std::size_t k = 0; k < points.size(); ++k) {
    if (!weights.empty() && !(weights[k] > 0)) continue;
    se += (s.eval(out.params[k]) - points[k]).squaredNorm();
    ++counted;
  }
  out.rms_residual = counted ? std::sqrt(se / counted) : 0.0;
  return out;
}

namespace {
// Dense samples (u, cumulative length) along the spline.
void length_table(const BSpline& s, std::vector<double>& us, std::vector<double>& len) {
  const int spans = std::max(1, static_cast<int>(s.control_points.size()) - s.degree);
  const int N = 32 * spans;
  us.resize(static_cast<std::size_t>(N + 1));
  len.resize(static_cast<std::size_t>(N + 1));
  Eigen::Vector3d prev = s.eval(0.0);
  len[0] = 0;
  us[0] = 0;
  for (int i = 1; i <= N; ++i) {
    const double u = static_cast<double>(i) / N;
    const Eigen::Vector3d c = s.eval(u);
    us[static_cast<std::size_t>(i)] = u;
    len[static_cast<std::size_t>(i)] = len[static_cast<std::size_t>(i - 1)] + (c - prev).norm();
    prev = c;
  }
}
}  // namespace

double arc_length(const BSpline& s) {
  std::vector<double> us, len;
  length_table(s, us, len);
  return len.back();
}

std::vector<Eigen::Vector3d> resample_arc_length(const BSpline& s, double spacing, double* actual_spacing) {
  if (!(spacing > 0)) throw std::invalid_argument("arc-length resampling: spacing must be > 0");
  std::vector<double> us, len;
  length_table(s, us, len);
  const double L = len.back();
  const int n = std::max(1, static_cast<int>(std::lround(L / spacing)));
  const double h = L / n;
  if (actual_spacing) *actual_spacing = h;
  std::vector<Eigen::Vector3d> out;
  out.reserve(static_cast<std::size_t>(n + 1));
  std::size_t k = 0;
  for (int i = 0; i <= n; ++i) {
    const double target = (i == n) ? L : i * h;
    while (k + 1 < len.size() - 1 && len[k + 1] < target) ++k;
    const double seg = len[k + 1] - len[k];
    const double f = seg > 0 ? std::clamp((target - len[k]) / seg, 0.0, 1.0) : 0.0;
    double u = us[k] + f * (us[k + 1] - us[k]);
    // One Newton step on the arc length from the table point refines u to the exact target.
    const double speed = s.derivative(u).norm();
    if (speed > 0 && i != 0 && i != n) {
      const double local = len[k] + (s.eval(u) - s.eval(us[k])).norm();
      u = std::clamp(u + (target - local) / speed, us[k], us[k + 1]);
    }
    out.push_back(i == n ? s.eval(1.0) : s.eval(u));
  }
  return out;
}

}  // namespace fires::curve_smoother
