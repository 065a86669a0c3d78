#include "fires/stereo_matcher/stereo_matcher.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace fires::stereo_matcher {

void Params::validate() const {
  match.validate();
  if (!(max_pair_offset >= 0)) throw std::invalid_argument("max_pair_offset must be >= 0 (0 = 0.55 frame periods)");
  if (!(untracked_speed_px_s >= 0)) throw std::invalid_argument("untracked_speed_px_s must be >= 0");
  if (!(max_untracked_shift_px >= 0)) throw std::invalid_argument("max_untracked_shift_px must be >= 0");
  if (!(track_gate_px > 0)) throw std::invalid_argument("track_gate_px must be > 0");
  if (!world_up.allFinite()) throw std::invalid_argument("world_up needs three finite numbers");
  if (!(world_up.norm() > 0)) throw std::invalid_argument("world_up must not be zero");
}

StereoMatcher::StereoMatcher(const Params& p, std::optional<std::int64_t> time_origin_ns)
    : StereoMatcher(vision::load_stereo_rig(p.calibration, p.rig), p, time_origin_ns) {}

StereoMatcher::StereoMatcher(vision::StereoRig rig, const Params& p, std::optional<std::int64_t> time_origin_ns)
    : rig_(std::move(rig)), p_(p), origin_ns_(time_origin_ns) {
  p_.validate();
  rig_.validate();
  up_ = p_.world_up.normalized();
  tracker_l_ = BlobTracker({p_.track_gate_px, 0.2});
  tracker_r_ = tracker_l_;
}

void StereoMatcher::track(Side side, const BlobFrame& f) {
  if (!origin_ns_) origin_ns_ = f.mid_ns;
  std::vector<Eigen::Vector2d> px;
  px.reserve(f.blobs.size());
  for (const auto& b : f.blobs) px.push_back(b.px);
  (side == Side::Left ? tracker_l_ : tracker_r_).update(secs(f.mid_ns), px);
}

std::optional<PairResult> StereoMatcher::add_frame(Side side, BlobFrame f) {
  track(side, f);
  if (side == Side::Left) {
    if (left_.has && !left_.used) ++unpaired_;  // superseded before a right frame came
    if (left_.has && f.mid_ns > left_.frame.mid_ns) {
      const double dt = static_cast<double>(f.mid_ns - left_.frame.mid_ns) * 1e-9;
      period_s_ = period_s_ > 0 ? 0.9 * period_s_ + 0.1 * dt : dt;
    }
  }
  Slot& slot = side == Side::Left ? left_ : right_;
  slot = {true, false, std::move(f)};
  return try_pair();
}

std::vector<PairResult> StereoMatcher::push(Side side, BlobFrame f) {
  const int s = side == Side::Left ? 0 : 1;
  if (newest_ns_[s] != 0 && f.mid_ns > newest_ns_[s]) {
    const double dt = static_cast<double>(f.mid_ns - newest_ns_[s]) * 1e-9;
    frame_period_s_[s] = frame_period_s_[s] > 0 ? 0.9 * frame_period_s_[s] + 0.1 * dt : dt;
  }
  newest_ns_[s] = std::max(newest_ns_[s], f.mid_ns);
  auto& q = queued_[s];
  const auto at =
      std::upper_bound(q.begin(), q.end(), f.mid_ns, [](std::int64_t t, const BlobFrame& b) { return t < b.mid_ns; });
  q.insert(at, std::move(f));
  std::vector<PairResult> out;
  for (;;) {
    // The earliest queued frame of either camera (left first on a tie).
    int e = -1;
    if (!queued_[0].empty()) e = 0;
    if (!queued_[1].empty() && (e < 0 || queued_[1].front().mid_ns < queued_[0].front().mid_ns)) e = 1;
    if (e < 0) break;
    const int o = 1 - e;
    const std::int64_t t = queued_[e].front().mid_ns;
    const bool nothing_earlier_to_come = !queued_[o].empty() || newest_ns_[o] >= t ||
                                         (newest_ns_[o] != 0 && frame_period_s_[o] > 0 &&
                                          static_cast<double>(t - newest_ns_[o]) * 1e-9 < 0.75 * frame_period_s_[o]);
    if (!nothing_earlier_to_come && queued_[e].size() <= kMaxQueuedFrames) break;
    BlobFrame next = std::move(queued_[e].front());
    queued_[e].pop_front();
    if (auto r = add_frame(e == 0 ? Side::Left : Side::Right, std::move(next))) out.push_back(std::move(*r));
  }
  return out;
}

std::vector<PairResult> StereoMatcher::drain() {
  std::vector<PairResult> out;
  while (!queued_[0].empty() || !queued_[1].empty()) {
    const int e =
        queued_[1].empty() || (!queued_[0].empty() && queued_[0].front().mid_ns <= queued_[1].front().mid_ns) ? 0 : 1;
    BlobFrame next = std::move(queued_[e].front());
    queued_[e].pop_front();
    if (auto r = add_frame(e == 0 ? Side::Left : Side::Right, std::move(next))) out.push_back(std::move(*r));
  }
  return out;
}

std::optional<PairResult> StereoMatcher::try_pair() {
  if (!left_.has || left_.used || !right_.has || right_.used) return std::nullopt;
  const double max_off = p_.max_pair_offset > 0 ? p_.max_pair_offset : (period_s_ > 0 ? 0.55 * period_s_ : 0.02);
  const double dt = static_cast<double>(right_.frame.mid_ns - left_.frame.mid_ns) * 1e-9;
  if (std::abs(dt) <= max_off) {
    const std::int64_t t_ref = std::min(left_.frame.mid_ns, right_.frame.mid_ns);
    PriorSource source = PriorSource::None;
    const auto pr = prior(t_ref, source);
    left_.used = right_.used = true;
    return match_pair(left_.frame, right_.frame, pr, source);
  }
  if (dt > max_off) {
    left_.used = true;  // this left frame has no right partner any more
    ++unpaired_;
  }  // else: the right frame is too old; wait for the next one
  return std::nullopt;
}

void StereoMatcher::set_pose(const Eigen::Vector3d& direction, const Eigen::Vector3d& tip, std::int64_t t_ns) {
  pose_dir_ = direction;
  pose_tip_ = tip;
  pose_ns_ = t_ns;
}

void StereoMatcher::set_imu_pitch(double pitch, std::int64_t t_ns) {
  if (!std::isfinite(pitch)) return;
  const auto at =
      std::upper_bound(imu_.begin(), imu_.end(), t_ns,
                       [](std::int64_t t, const std::pair<std::int64_t, double>& s) { return t < s.first; });
  imu_.insert(at, {t_ns, pitch});
  while (imu_.size() > 2 && imu_.back().first - imu_.front().first > 1'000'000'000) imu_.pop_front();
}

std::optional<vision::OrderPrior> StereoMatcher::prior(std::int64_t t_ns, PriorSource& source) const {
  source = PriorSource::None;
  if (pose_ns_ != 0 && std::abs(static_cast<double>(t_ns - pose_ns_)) * 1e-9 <= p_.prior_timeout) {
    source = PriorSource::Pose;
    return vision::OrderPrior{pose_dir_, pose_tip_};
  }
  const Eigen::Vector3d somewhere(0, 0, 0.5 * (p_.match.min_depth + std::min(p_.match.max_depth, 1.5)));
  if (!imu_.empty()) {
    auto it = std::upper_bound(imu_.begin(), imu_.end(), t_ns,
                               [](std::int64_t t, const std::pair<std::int64_t, double>& s) { return t < s.first; });
    if (it != imu_.begin()) --it;  // the newest sample at or before t_ns, else the oldest kept
    const auto [imu_ns, pitch] = *it;
    if (std::abs(static_cast<double>(t_ns - imu_ns)) * 1e-9 <= p_.prior_timeout &&
        std::abs(std::sin(pitch)) > std::sin(10 * M_PI / 180)) {
      // The accelerometer pitch says whether the LEDs are above or below the tip.
      source = PriorSource::Imu;
      return vision::OrderPrior{pitch > 0 ? up_ : Eigen::Vector3d(-up_), somewhere};
    }
  }
  if (p_.default_prior_up) {
    source = PriorSource::Default;  // a pen is held like a pen: LEDs above the tip
    return vision::OrderPrior{up_, somewhere};
  }
  return std::nullopt;
}

PairResult StereoMatcher::match_pair(const BlobFrame& left, const BlobFrame& right,
                                     const std::optional<vision::OrderPrior>& prior, PriorSource prior_source) const {
  PairResult r;
  r.left_index = left.index;
  r.right_index = right.index;
  r.time_offset_s = static_cast<double>(right.mid_ns - left.mid_ns) * 1e-9;
  r.source_ns = std::min(left.source_ns, right.source_ns);
  r.left = left.blobs;
  r.right = right.blobs;
  r.aligned = p_.align;
  r.prior = prior;
  r.prior_source = prior_source;
  const bool right_later = right.mid_ns >= left.mid_ns;
  r.t_ref_ns = right_later ? left.mid_ns : right.mid_ns;
  const BlobTracker& later = right_later ? tracker_r_ : tracker_l_;
  const double t_ref = secs(r.t_ref_ns);
  if (p_.align) {
    // A blob without a track stays at its own instant: widen its covariance by how far it may have
    // moved in the meantime.
    const auto moved = later.at(t_ref);
    auto& v = right_later ? r.right : r.left;
    for (std::size_t i = 0; i < v.size() && i < moved.size(); ++i) {
      v[i].px = moved[i];
      v[i].cov += Eigen::Matrix2d::Identity() * later.untracked_variance(i, t_ref, p_.untracked_speed_px_s);
    }
    for (bool t : later.tracked()) r.unaligned += t ? 0 : 1;
  }
  // Blobs of the later camera that could not be moved to t_ref and may have moved more than
  // max_untracked_shift_px meanwhile (the first frame after the pen reappears) are left out of the
  // matching: triangulated across the exposure offset they would be centimetres off.
  std::vector<vision::BlobObs> use_l, use_r;
  std::vector<int> map_l, map_r;
  for (int side = 0; side < 2; ++side) {
    const auto& v = side == 0 ? r.left : r.right;
    auto& map = side == 0 ? map_l : map_r;
    auto& use = side == 0 ? use_l : use_r;
    const bool is_later = (side == 1) == right_later;
    if (p_.align && is_later) {
      map = matchable_later_blobs(later, v.size(), t_ref, p_.untracked_speed_px_s, p_.max_untracked_shift_px);
      r.dropped += static_cast<unsigned>(v.size() - map.size());
    } else {
      map.resize(v.size());
      for (std::size_t i = 0; i < v.size(); ++i) map[i] = static_cast<int>(i);
    }
    for (int i : map) use.push_back(v[static_cast<std::size_t>(i)]);
  }
  r.matches = vision::match(rig_, use_l, use_r, p_.match, prior);
  for (auto& m : r.matches) {
    m.left = map_l[static_cast<std::size_t>(m.left)];
    m.right = map_r[static_cast<std::size_t>(m.right)];
  }
  return r;
}

}  // namespace fires::stereo_matcher
