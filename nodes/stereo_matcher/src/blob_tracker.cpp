#include "fires/stereo_matcher/blob_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace fires::stereo_matcher {

void BlobTracker::update(double t, const std::vector<Eigen::Vector2d>& blobs) {
  const bool associate = has_ && t > t_ && t - t_ <= p_.max_interval_s;
  const double dt = t - t_;
  std::vector<Eigen::Vector2d> predicted;
  if (associate)
    for (std::size_t k = 0; k < cur_.size(); ++k) predicted.push_back(cur_[k] + vel_[k] * dt);

  std::vector<int> prev_idx(blobs.size(), -1);
  if (associate && !predicted.empty()) {
    // Mutual nearest neighbours within the gate.
    std::vector<int> best_for_prev(predicted.size(), -1);
    std::vector<double> best_d_prev(predicted.size(), std::numeric_limits<double>::infinity());
    std::vector<int> best_for_cur(blobs.size(), -1);
    for (std::size_t i = 0; i < blobs.size(); ++i) {
      double bd = std::numeric_limits<double>::infinity();
      for (std::size_t k = 0; k < predicted.size(); ++k) {
        const double d = (blobs[i] - predicted[k]).norm();
        if (d < bd) {
          bd = d;
          best_for_cur[i] = static_cast<int>(k);
        }
        if (d < best_d_prev[k]) {
          best_d_prev[k] = d;
          best_for_prev[k] = static_cast<int>(i);
        }
      }
      if (bd > p_.gate_px) best_for_cur[i] = -1;
    }
    for (std::size_t i = 0; i < blobs.size(); ++i) {
      const int k = best_for_cur[i];
      if (k >= 0 && best_for_prev[static_cast<std::size_t>(k)] == static_cast<int>(i)) prev_idx[i] = k;
    }
  }

  std::vector<Eigen::Vector2d> vel(blobs.size(), Eigen::Vector2d::Zero());
  std::vector<bool> tracked(blobs.size(), false);
  std::vector<std::vector<Sample>> hist(blobs.size());
  for (std::size_t i = 0; i < blobs.size(); ++i) {
    if (prev_idx[i] >= 0) {
      vel[i] = (blobs[i] - cur_[static_cast<std::size_t>(prev_idx[i])]) / dt;
      tracked[i] = true;
      hist[i] = hist_[static_cast<std::size_t>(prev_idx[i])];
      if (hist[i].size() >= 3) hist[i].erase(hist[i].begin());
    }
    hist[i].push_back({t, blobs[i]});
  }
  hist_ = std::move(hist);
  cur_ = blobs;
  vel_ = std::move(vel);
  tracked_ = std::move(tracked);
  prev_idx_ = std::move(prev_idx);
  t_ = t;
  has_ = true;
}

std::vector<Eigen::Vector2d> BlobTracker::at(double t) const {
  std::vector<Eigen::Vector2d> out = cur_;
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (!tracked_[i]) continue;
    const auto& h = hist_[i];
    if (h.size() >= 3) {
      const double t0 = h[0].t, t1 = h[1].t, t2 = h[2].t;
      const double l0 = (t - t1) * (t - t2) / ((t0 - t1) * (t0 - t2));
      const double l1 = (t - t0) * (t - t2) / ((t1 - t0) * (t1 - t2));
      const double l2 = (t - t0) * (t - t1) / ((t2 - t0) * (t2 - t1));
      out[i] = l0 * h[0].p + l1 * h[1].p + l2 * h[2].p;
    } else {
      out[i] += vel_[i] * (t - t_);
    }
  }
  return out;
}

std::vector<int> matchable_later_blobs(const BlobTracker& later, std::size_t count, double t_ref, double max_speed_px_s,
                                       double max_shift_px) {
  std::vector<int> keep;
  for (std::size_t i = 0; i < count; ++i)
    if (std::sqrt(later.untracked_variance(i, t_ref, max_speed_px_s)) <= max_shift_px)
      keep.push_back(static_cast<int>(i));
  return keep;
}

}  // namespace fires::stereo_matcher
