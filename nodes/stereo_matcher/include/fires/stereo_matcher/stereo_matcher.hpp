// fires/stereo_matcher/stereo_matcher.hpp — the stereo matcher stage (thesis §4, §4.1.3): pairs
// the left and right blob frames of one instant, brings the later camera's blobs to the earlier
// camera's exposure mid-point along their tracks (blob_tracker.hpp), and lists every plausible
// left/right pairing (match.hpp), ordered along the pen by a direction prior.
//
// Pairing (the node's policy, add_frame): every frame updates its camera's blob track; a left and
// a right frame not used yet form a pair when their exposure mid-points are at most
// max_pair_offset apart (0 = 0.55 of the left camera's measured frame period, 20 ms before one is
// measured); a left frame superseded before a right one came, or one whose right partner is too
// late, is counted as unpaired. The prior: the fuser's pose when at most prior_timeout old, else the
// IMU pitch (LEDs above or below the tip) when the pen is tilted more than 10°, else — with
// default_prior_up — the LEDs above the tip.
//
// Params is the only home of the stage's defaults: the node declares its parameters from it
// (visit), the experiments construct the stage from Params{} with their flags applied.
//
//   stereo_matcher::StereoMatcher m(stereo_matcher::Params{});
//   m.add_frame(Side::Left, left);                   // std::nullopt: no pair yet
//   if (auto r = m.add_frame(Side::Right, right)) publish(r->matches ...);
#pragma once

#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "fires/stereo_matcher/blob_tracker.hpp"
#include "fires/vision/epipolar_match.hpp"
#include "fires/vision/stereo_rig.hpp"

namespace fires::stereo_matcher {

struct Params {
  std::string calibration;
  std::string rig = "minoru-sim";
  vision::MatcherParams match;
  bool align = true;
  double max_pair_offset = 0.0;
  double track_gate_px = 30.0;
  double untracked_speed_px_s = 300.0;
  double max_untracked_shift_px = 0.5;
  double prior_timeout = 0.25;
  bool default_prior_up = true;
  Eigen::Vector3d world_up{0, -1, 0};

  /// Calls v(name, field, doc) for every parameter, in the order the node declares them.
  template <class V>
  void visit(V&& v) {
    v("calibration", calibration,
      "stereo calibration file (OpenCV YAML from calibrate); empty = the rig's ideal calibration");
    v("rig", rig, "rig name in config/rigs/ or path (used when calibration is empty)");
    v("max_epipolar_px", match.max_epipolar_px, "gate on the symmetric distance to the epipolar lines, px");
    v("chi2_gate", match.chi2_gate, "gate on the normalised epipolar distance (chi-square, 1 dof)");
    v("sigma_floor_px", match.sigma_floor_px,
      "centroid noise floor added to the blob covariances (calibration error), px");
    v("min_depth", match.min_depth, "nearest accepted depth in both cameras, m");
    v("max_depth", match.max_depth, "farthest accepted depth, m");
    v("order_mismatch_cost", match.order_mismatch_cost,
      "cost of a pair whose ranks along the pen differ (equal blob counts)");
    v("align", align, "move the later camera's blobs to the earlier exposure along their tracks");
    v("max_pair_offset", max_pair_offset, "largest exposure offset of a left/right pair, s (0 = 0.55 frame periods)");
    v("track_gate_px", track_gate_px, "blob-track association gate, px");
    v("untracked_speed_px_s", untracked_speed_px_s,
      "image speed assumed for a blob without a track (widens its covariance), px/s");
    v("max_untracked_shift_px", max_untracked_shift_px,
      "a later-camera blob without a track that may have moved more than this (speed x offset) is not matched, px");
    v("prior_timeout", prior_timeout, "a pose or IMU sample older than this is not used as prior, s");
    v("default_prior_up", default_prior_up, "without pose or IMU, assume the LEDs are above the tip");
    v("world_up", world_up, "up in the world (left camera) frame");
  }
  /// Throws std::invalid_argument naming the first bad value.
  void validate() const;
};

enum class Side { Left, Right };

/// One camera frame's blobs.
struct BlobFrame {
  std::uint64_t index = 0;
  /// Exposure mid-point and the message's source time, CLOCK_MONOTONIC ns.
  std::int64_t mid_ns = 0;
  std::int64_t source_ns = 0;
  std::vector<vision::BlobObs> blobs;
};

/// Where the ordering prior came from (the StereoMatches prior_source field).
enum class PriorSource : std::uint8_t { None = 0, Pose = 1, Imu = 2, Default = 3 };

struct PairResult {
  std::uint64_t left_index = 0, right_index = 0;
  /// The common instant (the earlier exposure mid-point), ns; right − left exposure offset, s.
  std::int64_t t_ref_ns = 0;
  double time_offset_s = 0;
  /// The older frame's source time.
  std::int64_t source_ns = 0;
  /// Every blob of both frames, the later camera's moved to t_ref (covariance widened when untracked).
  std::vector<vision::BlobObs> left, right;
  /// Candidate pairs sorted by cost; indices into left / right.
  std::vector<vision::Match> matches;
  bool aligned = true;
  /// Later-camera blobs without a track (not moved), and those of them left out of the matching.
  unsigned unaligned = 0;
  unsigned dropped = 0;
  std::optional<vision::OrderPrior> prior;
  PriorSource prior_source = PriorSource::None;
};

class StereoMatcher {
 public:
  /// Loads the stereo rig named by the params. The blob tracks run on seconds since
  /// `time_origin_ns` (default: the first frame's exposure mid-point, which keeps full double
  /// precision for CLOCK_MONOTONIC stamps). Throws std::invalid_argument for bad params.
  explicit StereoMatcher(const Params& p, std::optional<std::int64_t> time_origin_ns = std::nullopt);
  StereoMatcher(vision::StereoRig rig, const Params& p, std::optional<std::int64_t> time_origin_ns = std::nullopt);

  /// The node's policy: tracks the frame, then returns the matches when it completes a pair.
  std::optional<PairResult> add_frame(Side side, BlobFrame frame);
  /// add_frame in exposure order, whatever order the two cameras' frames arrive in: queues the
  /// frame, then hands queued frames of both cameras to add_frame earliest first, each as soon as
  /// the other camera's next frame cannot be earlier — the other camera has a later frame queued,
  /// or the frame is less than 3/4 of the other camera's frame period after its newest one (a
  /// camera's frames are not a quarter period early; a skipped frame only makes the gap longer). So pairs, blob tracks and the time origin
  /// depend on the two streams alone, not on how their messages interleaved (a replay gives the
  /// live run's pairs). It waits for no frame that add_frame would not wait for anyway: a left
  /// frame 10 ms before its right partner goes when the right one comes, and while one camera is
  /// stalled no pair can form either way. More than kMaxQueuedFrames frames of one camera (the
  /// other stalled for ~2 s at 30 Hz, or gone) are released regardless — a replay measured a
  /// 0.47 s stall of one camera's messages on a loaded machine, which 8 frames did not cover.
  /// Returns the pairs completed, in order.
  std::vector<PairResult> push(Side side, BlobFrame frame);
  /// Hands every queued frame to add_frame (the end of the streams).
  std::vector<PairResult> drain();
  static constexpr std::size_t kMaxQueuedFrames = 64;
  /// The fuser's pose (unit direction tip → LEDs, tip) and the IMU pitch, for the prior.
  void set_pose(const Eigen::Vector3d& direction, const Eigen::Vector3d& tip, std::int64_t t_ns);
  void set_imu_pitch(double pitch, std::int64_t t_ns);
  /// The prior at t_ns by the rule above; the IMU pitch used is the newest sample at or before
  /// t_ns (else the oldest kept), so it does not depend on how far the IMU stream ran ahead.
  std::optional<vision::OrderPrior> prior(std::int64_t t_ns, PriorSource& source) const;

  /// Building blocks of add_frame: update one camera's blob track with its newest frame, and
  /// align and match the newest frames of both cameras with a given prior.
  void track(Side side, const BlobFrame& frame);
  PairResult match_pair(const BlobFrame& left, const BlobFrame& right, const std::optional<vision::OrderPrior>& prior,
                        PriorSource prior_source = PriorSource::None) const;

  /// Left frames that found no right partner.
  std::uint64_t unpaired() const { return unpaired_; }
  const vision::StereoRig& rig() const { return rig_; }
  const Params& params() const { return p_; }

 private:
  double secs(std::int64_t ns) const { return static_cast<double>(ns - *origin_ns_) * 1e-9; }
  std::optional<PairResult> try_pair();

  vision::StereoRig rig_;
  Params p_;
  Eigen::Vector3d up_;
  std::optional<std::int64_t> origin_ns_;
  BlobTracker tracker_l_, tracker_r_;
  struct Slot {
    bool has = false, used = true;
    BlobFrame frame;
  };
  Slot left_, right_;
  double period_s_ = 0;
  std::uint64_t unpaired_ = 0;
  Eigen::Vector3d pose_dir_ = Eigen::Vector3d::UnitY(), pose_tip_ = Eigen::Vector3d::Zero();
  std::int64_t pose_ns_ = 0;
  /// Recent IMU pitch samples (time ns, pitch rad), in time order; 1 s of them is kept.
  std::deque<std::pair<std::int64_t, double>> imu_;
  /// push(): frames not yet handed to add_frame, and per camera the newest frame's exposure
  /// mid-point and its frame period (running mean over its own frames).
  std::deque<BlobFrame> queued_[2];
  std::int64_t newest_ns_[2] = {0, 0};
  double frame_period_s_[2] = {0, 0};
};

}  // namespace fires::stereo_matcher
