#include "fires/curve_smoother/stroke.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace fires::curve_smoother {

void SmootherParams::validate() const {
  auto positive = [](double v, const char* name) {
    if (!(v > 0) || !std::isfinite(v)) throw std::invalid_argument(std::string(name) + " must be > 0");
  };
  positive(window_s, "window_s");
  positive(sample_distance, "sample_distance");
  positive(span_length, "span_length");
  positive(spacing, "spacing");
  positive(preview_lag_s, "preview_lag_s");
  positive(end_grace_s, "end_grace_s");
  if (kernel_taps < 3) throw std::invalid_argument("kernel_taps must be >= 3");
  if (passes < 0) throw std::invalid_argument("passes must be >= 0");
  if (!(smoothness >= 0)) throw std::invalid_argument("smoothness must be >= 0");
  if (!(min_length >= 0)) throw std::invalid_argument("min_length must be >= 0");
  if (min_samples < 2) throw std::invalid_argument("min_samples must be >= 2");
  if (!(min_confidence >= 0 && min_confidence <= 1)) throw std::invalid_argument("min_confidence must be in [0, 1]");
  if (!(history_s >= 0)) throw std::invalid_argument("history_s must be >= 0");
  if (!(corner_angle_deg >= 0 && corner_angle_deg < 180))
    throw std::invalid_argument("corner_angle_deg must be in [0, 180)");
  positive(corner_arm, "corner_arm");
  if (!(corner_window_s >= 0)) throw std::invalid_argument("corner_window_s must be >= 0");
  if (!(corner_slow_fraction > 0)) throw std::invalid_argument("corner_slow_fraction must be > 0");
}

std::vector<std::size_t> find_corners(const std::vector<Eigen::Vector3d>& pts, double arm, double min_angle_deg,
                                      const std::vector<double>& speed, double slow_fraction) {
  std::vector<std::size_t> out;
  if (!(min_angle_deg > 0) || pts.size() < 3) return out;
  if (!speed.empty() && speed.size() != pts.size())
    throw std::invalid_argument("find_corners: one speed per point expected");
  double slow = std::numeric_limits<double>::infinity();
  if (!speed.empty()) {
    std::vector<double> sorted = speed;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
    slow = slow_fraction * sorted[sorted.size() / 2];
  }
  std::vector<double> s(pts.size(), 0.0);
  for (std::size_t i = 1; i < pts.size(); ++i) s[i] = s[i - 1] + (pts[i] - pts[i - 1]).norm();
  const double cos_min = std::cos(min_angle_deg * M_PI / 180.0);
  std::size_t a = 0, b = 0;
  double best_cos = 2;
  std::size_t best = 0;
  bool in_run = false;
  for (std::size_t i = 1; i + 1 < pts.size(); ++i) {
    bool corner = false;
    double c = 2;
    if (s[i] >= arm && s.back() - s[i] >= arm) {
      while (s[a + 1] <= s[i] - arm) ++a;  // last point at least `arm` before
      if (b < i) b = i;
      while (s[b] < s[i] + arm) ++b;  // first point at least `arm` after
      const Eigen::Vector3d u = pts[i] - pts[a], v = pts[b] - pts[i];
      if (u.norm() > 0 && v.norm() > 0) {
        c = u.normalized().dot(v.normalized());
        corner = c < cos_min && (speed.empty() || speed[i] < slow);
      }
    }
    if (corner && (!in_run || c < best_cos)) {
      best_cos = c;
      best = i;
    }
    if (!corner && in_run) out.push_back(best);
    in_run = corner;
    if (!corner) best_cos = 2;
  }
  if (in_run) out.push_back(best);
  return out;
}

void correct_drift(const std::vector<double>& t, std::vector<Eigen::Vector3d>& x, const std::vector<bool>& dr,
                   double max_gap_s) {
  if (t.size() != x.size() || dr.size() != x.size())
    throw std::invalid_argument("correct_drift: times, points and flags differ in size");
  const std::size_t n = x.size();
  std::size_t i = 0;
  while (i < n) {
    if (!dr[i]) {
      ++i;
      continue;
    }
    std::size_t j = i;  // [i, j) is a dead-reckoned run
    while (j < n && dr[j]) ++j;
    if (i > 0 && j < n && t[j] - t[j - 1] <= max_gap_s && t[j] > t[i - 1]) {
      const double ta = t[i - 1], tb = t[j];
      const std::size_t last = j - 1;
      Eigen::Vector3d v = Eigen::Vector3d::Zero();
      if (last > i && t[last] > t[last - 1]) v = (x[last] - x[last - 1]) / (t[last] - t[last - 1]);
      const Eigen::Vector3d drift = x[j] - (x[last] + v * (tb - t[last]));
      for (std::size_t k = i; k < j; ++k) {
        const double f = (t[k] - ta) / (tb - ta);
        x[k] += drift * (f * f);
      }
    }
    i = j;
  }
}

std::vector<std::size_t> sample_by_distance(const std::vector<Eigen::Vector3d>& pts, double threshold) {
  std::vector<std::size_t> idx;
  if (pts.empty()) return idx;
  idx.push_back(0);
  for (std::size_t i = 1; i < pts.size(); ++i)
    if ((pts[i] - pts[idx.back()]).norm() > threshold) idx.push_back(i);
  const std::size_t last = pts.size() - 1;
  if (idx.back() != last) {
    // The end point is always kept; it replaces the last kept point when that one is too close.
    if (idx.size() > 1 && (pts[last] - pts[idx.back()]).norm() < 0.5 * threshold)
      idx.back() = last;
    else
      idx.push_back(last);
  }
  return idx;
}

std::optional<FinalCurve> finalize(const RawStroke& s, const SmootherParams& p, std::string* reason) {
  std::vector<double> t;
  std::vector<Eigen::Vector3d> x;
  std::vector<double> w;
  std::vector<bool> dr;
  for (const auto& q : s.samples) {
    if (q.confidence < p.min_confidence) continue;
    t.push_back(static_cast<double>(q.t_ns - s.begin_ns) * 1e-9);
    x.push_back(q.tip);
    w.push_back(std::clamp(q.confidence, 0.0, 1.0));
    dr.push_back(q.dead_reckoned);
  }
  if (p.correct_drift) correct_drift(t, x, dr);
  auto fail = [&](std::string r) -> std::optional<FinalCurve> {
    if (reason) *reason = std::move(r);
    return std::nullopt;
  };
  if (static_cast<int>(x.size()) < p.min_samples)
    return fail("stroke " + std::to_string(s.id) + " has " + std::to_string(x.size()) + " usable poses (minimum " +
                std::to_string(p.min_samples) + ")");
  const GaussianKernel kernel(p.window_s, p.kernel_taps);
  const std::vector<Eigen::Vector3d> smooth = gaussian_smooth(t, x, kernel, p.passes);
  double length = 0;
  for (std::size_t i = 1; i < smooth.size(); ++i) length += (smooth[i] - smooth[i - 1]).norm();
  if (length < p.min_length || !(length > 0))
    return fail("stroke " + std::to_string(s.id) + " is " + std::to_string(length * 1e3) + " mm long (minimum " +
                std::to_string(p.min_length * 1e3) + " mm)");

  const auto idx = sample_by_distance(smooth, p.sample_distance);
  std::vector<Eigen::Vector3d> q;
  std::vector<double> qw;
  for (std::size_t i : idx) {
    q.push_back(smooth[i]);
    qw.push_back(w[i]);
  }
  if (q.size() < 2 || (q.back() - q.front()).norm() + length == 0)
    return fail("stroke " + std::to_string(s.id) + " collapses to a point");
  // Speed of the smoothed motion at each kept sample (central difference in time).
  std::vector<double> qs;
  for (std::size_t i : idx) {
    const std::size_t a = i > 0 ? i - 1 : i, b = i + 1 < smooth.size() ? i + 1 : i;
    qs.push_back(t[b] > t[a] ? (smooth[b] - smooth[a]).norm() / (t[b] - t[a]) : 0.0);
  }
  // A corner is trusted only on vision: no dead-reckoned pose and no gap in the poses (over 2.5
  // median intervals) within corner_window_s of it — a drift, its correction or a bridged gap
  // can look like a slow sharp turn, and a C0 join there lets the pieces swing free.
  std::vector<std::size_t> corners;
  if (p.corner_angle_deg > 0) {
    std::vector<double> dt;
    for (std::size_t i = 1; i < t.size(); ++i) dt.push_back(t[i] - t[i - 1]);
    std::nth_element(dt.begin(), dt.begin() + static_cast<std::ptrdiff_t>(dt.size() / 2), dt.end());
    const double max_gap = 2.5 * dt[dt.size() / 2];
    for (std::size_t c : find_corners(q, p.corner_arm, p.corner_angle_deg, qs, p.corner_slow_fraction)) {
      const double tc = t[idx[c]];
      bool trusted = true;
      for (std::size_t i = 0; i < t.size() && trusted; ++i) {
        if (t[i] < tc - p.corner_window_s || t[i] > tc + p.corner_window_s) continue;
        if (dr[i] || (i > 0 && t[i] - t[i - 1] > max_gap) || (i + 1 < t.size() && t[i + 1] - t[i] > max_gap))
          trusted = false;
      }
      if (trusted) corners.push_back(c);
    }
  }
  const FitResult fit = fit_bspline_with_corners(q, qw, corners, {p.span_length, p.smoothness});

  FinalCurve c;
  c.stroke_id = s.id;
  c.sharp = s.sharp;
  c.tool = s.tool;
  c.spline = fit.spline;
  c.rms_residual = fit.rms_residual;
  c.raw_samples = x.size();
  c.sampled_points = q.size();
  c.points = resample_arc_length(fit.spline, p.spacing, &c.spacing);
  c.length = c.spacing * static_cast<double>(c.points.size() - 1);
  c.begin_ns = s.begin_ns;
  c.end_ns = s.end_ns;
  return c;
}

StrokeRecorder::StrokeRecorder(SmootherParams p) : p_(std::move(p)) { p_.validate(); }

void StrokeRecorder::begin(std::int64_t t_ns, std::uint8_t tool) {
  if (current_) end(t_ns);
  RawStroke s;
  s.id = next_id_++;
  s.begin_ns = t_ns;
  s.tool = tool;
  current_ = std::move(s);
  preview_.emplace(p_.preview_lag_s, p_.kernel_taps);
  // Poses that ran ahead of the button event.
  for (const auto& h : history_)
    if (h.t_ns >= t_ns) {
      if (h.confidence >= p_.min_confidence) current_->samples.push_back(h);
      feed_preview(h);
    }
}

void StrokeRecorder::end(std::int64_t t_ns) {
  if (!current_) return;
  RawStroke s = std::move(*current_);
  current_.reset();
  preview_.reset();
  s.end_ns = std::max(t_ns, s.begin_ns);
  // Samples after the end time (possible when the pose stream ran ahead) are not part of it.
  while (!s.samples.empty() && s.samples.back().t_ns > s.end_ns) s.samples.pop_back();
  ending_.push_back(std::move(s));
}

void StrokeRecorder::mark_sharp() {
  if (current_)
    current_->sharp = true;
  else if (!ending_.empty())
    ending_.back().sharp = true;
}

void StrokeRecorder::feed_preview(const PoseSample& s) {
  if (!preview_ || s.confidence < p_.min_confidence) return;
  preview_->add(static_cast<double>(s.t_ns - current_->begin_ns) * 1e-9, s.tip);
}

bool StrokeRecorder::add(const PoseSample& s) {
  if (s.t_ns < last_pose_ns_) return false;  // out of order: the pose stream is time-ordered
  last_pose_ns_ = s.t_ns;
  history_.push_back(s);
  while (!history_.empty() && history_.front().t_ns < s.t_ns - static_cast<std::int64_t>(p_.history_s * 1e9))
    history_.pop_front();
  for (auto& e : ending_)
    if (s.t_ns >= e.begin_ns && s.t_ns <= e.end_ns && s.confidence >= p_.min_confidence) e.samples.push_back(s);
  if (!current_ || s.t_ns < current_->begin_ns) return false;
  if (s.confidence >= p_.min_confidence) current_->samples.push_back(s);
  const std::size_t before = preview_->times().size();
  feed_preview(s);
  preview_->update();
  return preview_->times().size() > before;
}

std::vector<RawStroke> StrokeRecorder::take_finished(std::int64_t now_ns) {
  std::vector<RawStroke> out;
  for (auto it = ending_.begin(); it != ending_.end();) {
    const bool complete =
        last_pose_ns_ >= it->end_ns || now_ns - it->end_ns >= static_cast<std::int64_t>(p_.end_grace_s * 1e9);
    if (complete) {
      out.push_back(std::move(*it));
      it = ending_.erase(it);
    } else {
      ++it;
    }
  }
  return out;
}

}  // namespace fires::curve_smoother
