// fires-stereo-matcher: pairs the left and right BlobLists of one instant, brings the later
// camera's blobs to the earlier one's exposure mid-point along their tracks, and publishes every
// plausible left/right pairing with its epipolar distance, score and order along the pen
// (thesis §4). Wiring only; the algorithms are in lib/.
#include <cmath>
#include <deque>
#include <optional>

#include "fires/graph_file/run_node.hpp"
#include "fires/runtime/clock.hpp"
#include "fires/runtime/node.hpp"
#include "fires/stereo_matcher/blob_tracker.hpp"
#include "fires/stereo_matcher/match.hpp"
#include "fires/tracking/msg_eigen.hpp"
#include "fires/triangulator/calibration_io.hpp"

namespace {

using namespace fires;
using namespace fires::runtime;
namespace m = fires::msgs;
using tracking::to_eigen;
using tracking::to_msg;

struct Frame {
  bool has = false;
  bool used = true;
  std::uint64_t index = 0;
  std::int64_t source_ns = 0;
  std::int64_t mid_ns = 0;
  std::vector<m::Blob> blobs;
};

Eigen::Vector3d vec3_param(const Node& node, const std::string& name) {
  const auto v = node.param<std::vector<double>>(name);
  if (v.size() != 3 || !std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2]))
    throw std::invalid_argument(name + " needs three finite numbers");
  const Eigen::Vector3d e(v[0], v[1], v[2]);
  if (!(e.norm() > 0)) throw std::invalid_argument(name + " must not be zero");
  return e.normalized();
}

class Matcher {
 public:
  explicit Matcher(Node& node)
      : geom_(
            triangulator::load_stereo_geometry(node.param<std::string>("calibration"), node.param<std::string>("rig"))),
        out_(node.output<m::StereoMatches>("matches")),
        up_(vec3_param(node, "world_up")) {
    p_.max_epipolar_px = node.param<double>("max_epipolar_px");
    p_.chi2_gate = node.param<double>("chi2_gate");
    p_.sigma_floor_px = node.param<double>("sigma_floor_px");
    p_.min_depth = node.param<double>("min_depth");
    p_.max_depth = node.param<double>("max_depth");
    p_.order_mismatch_cost = node.param<double>("order_mismatch_cost");
    p_.validate();
    align_ = node.param<bool>("align");
    max_offset_s_ = node.param<double>("max_pair_offset");
    if (!(max_offset_s_ >= 0)) throw std::invalid_argument("max_pair_offset must be >= 0 (0 = 0.55 frame periods)");
    prior_timeout_s_ = node.param<double>("prior_timeout");
    default_up_ = node.param<bool>("default_prior_up");
    untracked_speed_ = node.param<double>("untracked_speed_px_s");
    if (!(untracked_speed_ >= 0)) throw std::invalid_argument("untracked_speed_px_s must be >= 0");
    max_untracked_shift_ = node.param<double>("max_untracked_shift_px");
    if (!(max_untracked_shift_ >= 0)) throw std::invalid_argument("max_untracked_shift_px must be >= 0");
    tracker_l_ = stereo_matcher::BlobTracker({node.param<double>("track_gate_px"), 0.2});
    tracker_r_ = tracker_l_;
  }

  void on_blobs(bool left, const Message<m::BlobList>& msg) {
    Frame f;
    f.has = true;
    f.used = false;
    f.index = msg->frame_index();
    f.source_ns = msg.info.source_ns;
    f.mid_ns = tracking::exposure_mid_ns(msg.msg, msg.info.source_ns);
    if (base_ns_ == 0) base_ns_ = f.mid_ns;
    if (msg->blobs())
      for (const auto* b : *msg->blobs()) f.blobs.push_back(*b);
    std::vector<Eigen::Vector2d> px;
    for (const auto& b : f.blobs) px.push_back(to_eigen(b.centroid()));
    (left ? tracker_l_ : tracker_r_).update(secs(f.mid_ns), px);
    Frame& slot = left ? left_ : right_;
    if (left) {
      if (left_.has && !left_.used) ++unpaired_;  // superseded before a right frame came
      if (left_.has && f.mid_ns > left_.mid_ns) {
        const double dt = static_cast<double>(f.mid_ns - left_.mid_ns) * 1e-9;
        period_s_ = period_s_ > 0 ? 0.9 * period_s_ + 0.1 * dt : dt;
      }
    }
    slot = std::move(f);
    try_pair();
  }

  void on_pose(const Message<m::PenPose>& msg) {
    if (!msg->valid() || !msg->direction() || !msg->tip()) return;
    pose_dir_ = to_eigen(*msg->direction());
    pose_tip_ = to_eigen(*msg->tip());
    pose_ns_ = msg->time_ns() != 0 ? msg->time_ns() : msg.info.source_ns;
  }

  void on_imu(const Message<m::ImuSample>& msg) {
    if (!std::isfinite(msg->pitch())) return;
    imu_pitch_ = msg->pitch();
    imu_ns_ = msg.info.source_ns;
  }

 private:
  double secs(std::int64_t ns) const { return static_cast<double>(ns - base_ns_) * 1e-9; }

  void try_pair() {
    if (!left_.has || left_.used || !right_.has || right_.used) return;
    const double max_off = max_offset_s_ > 0 ? max_offset_s_ : (period_s_ > 0 ? 0.55 * period_s_ : 0.02);
    const double dt = static_cast<double>(right_.mid_ns - left_.mid_ns) * 1e-9;
    if (std::abs(dt) <= max_off) {
      process();
      left_.used = right_.used = true;
    } else if (dt > max_off) {
      left_.used = true;  // this left frame has no right partner any more
      ++unpaired_;
    }  // else: the right frame is too old; wait for the next one
  }

  std::optional<stereo_matcher::OrderPrior> prior(std::int64_t t_ns, std::uint8_t& source) const {
    source = 0;
    if (pose_ns_ != 0 && std::abs(static_cast<double>(t_ns - pose_ns_)) * 1e-9 <= prior_timeout_s_) {
      source = 1;
      return stereo_matcher::OrderPrior{pose_dir_, pose_tip_};
    }
    const Eigen::Vector3d somewhere(0, 0, 0.5 * (p_.min_depth + std::min(p_.max_depth, 1.5)));
    if (imu_ns_ != 0 && std::abs(static_cast<double>(t_ns - imu_ns_)) * 1e-9 <= prior_timeout_s_ &&
        std::abs(std::sin(imu_pitch_)) > std::sin(10 * M_PI / 180)) {
      // The accelerometer pitch says whether the LEDs are above or below the tip.
      source = 2;
      return stereo_matcher::OrderPrior{imu_pitch_ > 0 ? up_ : Eigen::Vector3d(-up_), somewhere};
    }
    if (default_up_) {
      source = 3;  // a pen is held like a pen: LEDs above the tip
      return stereo_matcher::OrderPrior{up_, somewhere};
    }
    return std::nullopt;
  }

  void process() {
    const bool right_later = right_.mid_ns >= left_.mid_ns;
    const std::int64_t t_ref = right_later ? left_.mid_ns : right_.mid_ns;
    const stereo_matcher::BlobTracker& later = right_later ? tracker_r_ : tracker_l_;
    std::vector<Eigen::Vector2d> moved;
    unsigned unaligned = 0;
    if (align_) {
      moved = later.at(secs(t_ref));
      for (bool t : later.tracked()) unaligned += t ? 0 : 1;
    }
    std::vector<m::Blob> lb = left_.blobs, rb = right_.blobs;
    if (align_) {
      auto& v = right_later ? rb : lb;
      for (std::size_t i = 0; i < v.size() && i < moved.size(); ++i) {
        // A blob without a track stays at its own instant: widen its covariance by how far it may
        // have moved in the meantime.
        const double extra = later.untracked_variance(i, secs(t_ref), untracked_speed_);
        const m::Cov2& c = v[i].covariance();
        v[i] = m::Blob(to_msg(moved[i]), m::Cov2(c.xx() + extra, c.xy(), c.yy() + extra), v[i].area(), v[i].peak());
      }
    }
    // Blobs of the later camera that could not be moved to t_ref and may have moved more than
    // max_untracked_shift_px meanwhile (the first frame after the pen reappears) are left out of
    // the matching: triangulated across the exposure offset they would be centimetres off.
    std::vector<stereo_matcher::BlobObs> ol, orr;
    std::vector<int> lmap, rmap;
    for (int side = 0; side < 2; ++side) {
      const auto& v = side == 0 ? lb : rb;
      const bool is_later = (side == 1) == right_later;
      auto& map = side == 0 ? lmap : rmap;
      if (align_ && is_later) {
        map =
            stereo_matcher::matchable_later_blobs(later, v.size(), secs(t_ref), untracked_speed_, max_untracked_shift_);
      } else {
        map.resize(v.size());
        for (std::size_t i = 0; i < v.size(); ++i) map[i] = static_cast<int>(i);
      }
      for (int i : map)
        (side == 0 ? ol : orr)
            .push_back({to_eigen(v[static_cast<std::size_t>(i)].centroid()),
                        to_eigen(v[static_cast<std::size_t>(i)].covariance())});
    }
    std::uint8_t prior_source = 0;
    const auto pr = prior(t_ref, prior_source);
    auto matches = stereo_matcher::match(geom_, ol, orr, p_, pr);
    for (auto& x : matches) {
      x.left = lmap[static_cast<std::size_t>(x.left)];
      x.right = rmap[static_cast<std::size_t>(x.right)];
    }

    auto& b = out_.builder();
    std::vector<m::StereoMatch> sm;
    for (const auto& x : matches)
      sm.emplace_back(static_cast<std::uint16_t>(x.left), static_cast<std::uint16_t>(x.right), x.epipolar_px, x.score,
                      static_cast<std::int16_t>(x.order_left));
    const auto vl = b.CreateVectorOfStructs(lb);
    const auto vr = b.CreateVectorOfStructs(rb);
    const auto vm = b.CreateVectorOfStructs(sm);
    m::StereoMatchesBuilder mb(b);
    mb.add_left_frame_index(left_.index);
    mb.add_right_frame_index(right_.index);
    mb.add_time_offset_s(static_cast<double>(right_.mid_ns - left_.mid_ns) * 1e-9);
    mb.add_left_blobs(vl);
    mb.add_right_blobs(vr);
    mb.add_matches(vm);
    mb.add_time_ns(t_ref);
    mb.add_aligned(align_);
    mb.add_unaligned_blobs(unaligned);
    m::Vec3 dir, pt;
    if (pr) {
      dir = to_msg(pr->direction);
      pt = to_msg(pr->point);
      mb.add_direction_prior(&dir);
      mb.add_prior_point(&pt);
    }
    mb.add_prior_source(prior_source);
    out_.publish(mb.Finish(), std::min(left_.source_ns, right_.source_ns));
  }

  triangulator::StereoGeometry geom_;
  Output<m::StereoMatches> out_;
  stereo_matcher::MatcherParams p_;
  Eigen::Vector3d up_;
  bool align_ = true;
  double max_offset_s_ = 0, prior_timeout_s_ = 0.25, period_s_ = 0, untracked_speed_ = 300, max_untracked_shift_ = 0.5;
  bool default_up_ = true;
  stereo_matcher::BlobTracker tracker_l_, tracker_r_;
  Frame left_, right_;
  std::int64_t base_ns_ = 0;
  std::uint64_t unpaired_ = 0;
  Eigen::Vector3d pose_dir_ = Eigen::Vector3d::UnitY(), pose_tip_ = Eigen::Vector3d::Zero();
  std::int64_t pose_ns_ = 0;
  double imu_pitch_ = 0;
  std::int64_t imu_ns_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  NodeInterface iface(
      "stereo_matcher",
      "pairs left/right blobs by the epipolar constraint (blob covariances), orders them along the pen, "
      "compensates camera desynchronisation on the blob tracks");
  iface.input<m::BlobList>("left", "blobs of the left (reference) camera")
      .input<m::BlobList>("right", "blobs of the right camera")
      .input<m::PenPose>("pose", "the fuser's pose, for the direction prior (optional)", false)
      .input<m::ImuSample>(
          "imu", "IMU samples: the accelerometer pitch orders the LEDs when no pose is recent (optional)", false)
      .output<m::StereoMatches>(
          "matches", "candidate pairs with scores, both cameras at one instant; source_ns = the older frame's")
      .param("calibration", "",
             "stereo calibration file (OpenCV YAML from calibrate); empty = the rig's ideal calibration")
      .param("rig", "minoru-sim", "rig name in config/rigs/ or path (used when calibration is empty)")
      .param("max_epipolar_px", 2.0, "gate on the symmetric distance to the epipolar lines, px")
      .param("chi2_gate", 25.0, "gate on the normalised epipolar distance (chi-square, 1 dof)")
      .param("sigma_floor_px", 0.1, "centroid noise floor added to the blob covariances (calibration error), px")
      .param("min_depth", 0.1, "nearest accepted depth in both cameras, m")
      .param("max_depth", 3.0, "farthest accepted depth, m")
      .param("order_mismatch_cost", 4.0, "cost of a pair whose ranks along the pen differ (equal blob counts)")
      .param("align", true, "move the later camera's blobs to the earlier exposure along their tracks")
      .param("max_pair_offset", 0.0, "largest exposure offset of a left/right pair, s (0 = 0.55 frame periods)")
      .param("track_gate_px", 30.0, "blob-track association gate, px")
      .param("untracked_speed_px_s", 300.0,
             "image speed assumed for a blob without a track (widens its covariance), px/s")
      .param(
          "max_untracked_shift_px", 0.5,
          "a later-camera blob without a track that may have moved more than this (speed x offset) is not matched, px")
      .param("prior_timeout", 0.25, "a pose or IMU sample older than this is not used as prior, s")
      .param("default_prior_up", true, "without pose or IMU, assume the LEDs are above the tip")
      .param("world_up", std::vector<double>{0, -1, 0}, "up in the world (left camera) frame");
  return graph_file::run_node(argc, argv, iface, [](Node& node) {
    auto m = std::make_shared<Matcher>(node);
    node.on_message<m::BlobList>("left", [m](const auto& msg) { m->on_blobs(true, msg); });
    node.on_message<m::BlobList>("right", [m](const auto& msg) { m->on_blobs(false, msg); });
    if (node.input_connected("pose")) node.on_message<m::PenPose>("pose", [m](const auto& msg) { m->on_pose(msg); });
    if (node.input_connected("imu")) node.on_message<m::ImuSample>("imu", [m](const auto& msg) { m->on_imu(msg); });
  });
}
