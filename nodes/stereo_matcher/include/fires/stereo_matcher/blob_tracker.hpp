// fires/stereo_matcher/blob_tracker.hpp — camera desynchronisation compensation (thesis §4.1.3:
// "pairs of image points on the two cameras are never captured in the same time instant").
//
// Each camera's blobs are tracked from frame to frame: the previous frame's blobs are predicted
// with their last velocity, then associated with the current ones by mutual nearest neighbour
// within a gate. A track keeps its last three positions; moving a blob to another instant is the
// quadratic (Lagrange) interpolation through them — a linear one leaves ½·a·δ₁·δ₂ of image
// motion, which the stereo baseline turns into z/b times as much depth error (1.4 mm at 0.7 m for
// 1 m/s² on the Minoru rig) — or the linear one while a track has only two positions. The stereo
// pair is brought to the earlier of the two exposure times: the later camera's blobs are
// interpolated back along their tracks (between its previous and current frame), which needs no
// waiting and, at an offset of up to half a frame, no extrapolation. A blob without a track
// (first frame, newly appeared) keeps its position and is reported as not aligned.
#pragma once

#include <vector>

#include <Eigen/Core>

namespace fires::stereo_matcher {

class BlobTracker {
 public:
  struct Params {
    /// Association gate after prediction, px.
    double gate_px = 30.0;
    /// Frames further apart than this are not associated (a gap in the stream), s.
    double max_interval_s = 0.2;
  };
  BlobTracker() = default;
  explicit BlobTracker(Params p) : p_(p) {}

  /// A new frame of this camera at time t (s, increasing). Frames out of order reset the tracks.
  void update(double t, const std::vector<Eigen::Vector2d>& blobs);
  /// Current frame's blobs moved along their tracks to time t (quadratic through the last three
  /// positions, linear with two); untracked blobs stay.
  std::vector<Eigen::Vector2d> at(double t) const;
  /// Per current blob: image velocity, px/s (zero when untracked), and whether it is tracked.
  const std::vector<Eigen::Vector2d>& velocities() const { return vel_; }
  const std::vector<bool>& tracked() const { return tracked_; }
  /// Index of the associated blob in the previous frame (−1 when none).
  const std::vector<int>& previous_index() const { return prev_idx_; }
  double time() const { return t_; }
  /// Isotropic variance (px²) to add to blob i's covariance when it is moved to time t without
  /// a track: (max_speed·|t − time()|)², 0 for tracked blobs. A blob seen for the first time
  /// keeps its own instant's position; this says how far the pen may have moved meanwhile.
  double untracked_variance(std::size_t i, double t, double max_speed_px_s) const {
    if (i >= tracked_.size() || tracked_[i]) return 0.0;
    const double d = max_speed_px_s * (t - t_);
    return d * d;
  }
  bool has_frame() const { return has_; }

 private:
  Params p_;
  bool has_ = false;
  double t_ = 0;
  std::vector<Eigen::Vector2d> cur_, vel_;
  std::vector<bool> tracked_;
  std::vector<int> prev_idx_;
  struct Sample {
    double t;
    Eigen::Vector2d p;
  };
  /// Per current blob: its last positions, oldest first (at most 3, the current one last).
  std::vector<std::vector<Sample>> hist_;
};

/// The matcher's rule for the later camera of a stereo pair that is brought to the earlier
/// camera's instant t_ref: which of its `count` current blobs may enter the matching. A tracked
/// blob always may (it is moved along its track). A blob without a track keeps its own
/// instant's position; when it may have moved more than max_shift_px meanwhile —
/// max_speed_px_s·|t_ref − later.time()|, the first frame after the pen reappears — it is left
/// out: triangulated across the exposure offset it would be centimetres off. Returns the
/// indices kept, increasing.
std::vector<int> matchable_later_blobs(const BlobTracker& later, std::size_t count, double t_ref, double max_speed_px_s,
                                       double max_shift_px);

}  // namespace fires::stereo_matcher
