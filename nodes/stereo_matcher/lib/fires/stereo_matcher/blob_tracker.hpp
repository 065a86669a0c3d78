// fires/stereo_matcher/blob_tracker.hpp — camera desynchronisation compensation (thesis §4.1.3:
// "pairs of image points on the two cameras are never captured in the same time instant").
//
// Each camera's blobs are tracked from frame to frame: the previous frame's blobs are predicted
// with their last velocity, then associated with the current ones by mutual nearest neighbour
// within a gate. A tracked blob's image velocity is its displacement over the frame interval, so
// moving it to an instant between the two frames is a linear interpolation of its track, and to
// an instant a little after the current frame a short extrapolation. The stereo pair is brought
// to the earlier of the two exposure times: the later camera's blobs are interpolated back along
// their tracks (between its previous and current frame), which needs no waiting and, at an offset
// of up to half a frame, adds no extrapolation error. A blob without a track (first frame, newly
// appeared) keeps its position and is reported as not aligned.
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
  /// Current frame's blobs moved linearly along their tracks to time t; untracked blobs stay.
  std::vector<Eigen::Vector2d> at(double t) const;
  /// Per current blob: image velocity, px/s (zero when untracked), and whether it is tracked.
  const std::vector<Eigen::Vector2d>& velocities() const { return vel_; }
  const std::vector<bool>& tracked() const { return tracked_; }
  /// Index of the associated blob in the previous frame (−1 when none).
  const std::vector<int>& previous_index() const { return prev_idx_; }
  double time() const { return t_; }
  bool has_frame() const { return has_; }

 private:
  Params p_;
  bool has_ = false;
  double t_ = 0;
  std::vector<Eigen::Vector2d> cur_, vel_;
  std::vector<bool> tracked_;
  std::vector<int> prev_idx_;
};

}  // namespace fires::stereo_matcher
