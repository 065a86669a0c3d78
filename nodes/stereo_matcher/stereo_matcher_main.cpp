// fires-stereo-matcher: pairs the left and right BlobLists of one instant, brings the later
// camera's blobs to the earlier one's exposure mid-point along their tracks, and publishes every
// plausible left/right pairing with its epipolar distance, score and order along the pen
// (thesis §4). Message ↔ struct conversion and wiring only; the stage is
// fires/stereo_matcher/stereo_matcher.hpp.
#include <cmath>
#include <deque>

#include "fires/graph_file/run_node.hpp"
#include "fires/msgs/eigen.hpp"
#include "fires/runtime/node.hpp"
#include "fires/runtime/params.hpp"
#include "fires/stereo_matcher/stereo_matcher.hpp"

namespace {

using namespace fires;
using namespace fires::runtime;
namespace m = fires::msgs;
using stereo_matcher::Side;

/// Exposure mid-point of a blob list (its own exposure fields when present, else source_ns).
std::int64_t exposure_mid_ns(const m::BlobList& b, std::int64_t source_ns) {
  const std::int64_t start = b.exposure_start_ns() != 0 ? b.exposure_start_ns() : source_ns;
  const double e = std::isfinite(b.exposure_s()) && b.exposure_s() > 0 ? b.exposure_s() : 0.0;
  return start + static_cast<std::int64_t>(std::llround(e * 0.5e9));
}

struct Matcher {
  stereo_matcher::StereoMatcher stage;
  Output<m::StereoMatches> out;
  /// The recent BlobLists of each camera by frame index, as received (area and peak are published
  /// unchanged); the stage pairs frames in exposure order, so a pair's may not be the newest.
  std::deque<std::pair<std::uint64_t, std::vector<m::Blob>>> blobs[2];

  void on_blobs(Side side, const Message<m::BlobList>& msg) {
    stereo_matcher::BlobFrame f{
        msg->frame_index(), exposure_mid_ns(msg.msg, msg.info.source_ns), msg.info.source_ns, {}};
    auto& kept = blobs[side == Side::Left ? 0 : 1];
    kept.emplace_back(msg->frame_index(), std::vector<m::Blob>{});
    if (kept.size() > 4 * stereo_matcher::StereoMatcher::kMaxQueuedFrames) kept.pop_front();
    if (msg->blobs())
      for (const auto* b : *msg->blobs()) {
        kept.back().second.push_back(*b);
        f.blobs.push_back({m::to_eigen(b->centroid()), m::to_eigen(b->covariance())});
      }
    for (const auto& r : stage.push(side, std::move(f))) publish(r);
  }

  const std::vector<m::Blob>& raw(int side, std::uint64_t index) const {
    static const std::vector<m::Blob> none;
    for (auto it = blobs[side].rbegin(); it != blobs[side].rend(); ++it)
      if (it->first == index) return it->second;
    return none;
  }

  void publish(const stereo_matcher::PairResult& r) {
    auto& b = out.builder();
    auto aligned = [](const std::vector<m::Blob>& in, const std::vector<vision::BlobObs>& moved) {
      std::vector<m::Blob> v;
      for (std::size_t i = 0; i < in.size() && i < moved.size(); ++i)
        v.emplace_back(m::to_msg(moved[i].px), m::to_cov2(moved[i].cov), in[i].area(), in[i].peak());
      return v;
    };
    std::vector<m::StereoMatch> sm;
    for (const auto& x : r.matches)
      sm.emplace_back(static_cast<std::uint16_t>(x.left), static_cast<std::uint16_t>(x.right), x.epipolar_px, x.score,
                      static_cast<std::int16_t>(x.order_left));
    const auto lb = aligned(raw(0, r.left_index), r.left), rb = aligned(raw(1, r.right_index), r.right);
    const auto vl = b.CreateVectorOfStructs(lb);
    const auto vr = b.CreateVectorOfStructs(rb);
    const auto vm = b.CreateVectorOfStructs(sm);
    m::StereoMatchesBuilder mb(b);
    mb.add_left_frame_index(r.left_index);
    mb.add_right_frame_index(r.right_index);
    mb.add_time_offset_s(r.time_offset_s);
    mb.add_left_blobs(vl);
    mb.add_right_blobs(vr);
    mb.add_matches(vm);
    mb.add_time_ns(r.t_ref_ns);
    mb.add_aligned(r.aligned);
    mb.add_unaligned_blobs(r.unaligned);
    m::Vec3 dir, pt;
    if (r.prior) {
      dir = m::to_msg(r.prior->direction);
      pt = m::to_msg(r.prior->point);
      mb.add_direction_prior(&dir);
      mb.add_prior_point(&pt);
    }
    mb.add_prior_source(static_cast<std::uint8_t>(r.prior_source));
    out.publish(mb.Finish(), r.source_ns);
  }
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
          "matches", "candidate pairs with scores, both cameras at one instant; source_ns = the older frame's");
  declare_params<stereo_matcher::Params>(iface);
  return graph_file::run_node(argc, argv, iface, [](Node& node) {
    const auto p = read_params<stereo_matcher::Params>(node);
    auto mt = std::make_shared<Matcher>(
        Matcher{stereo_matcher::StereoMatcher(p), node.output<m::StereoMatches>("matches"), {}});
    node.on_message<m::BlobList>("left", [mt](const auto& msg) { mt->on_blobs(Side::Left, msg); });
    node.on_message<m::BlobList>("right", [mt](const auto& msg) { mt->on_blobs(Side::Right, msg); });
    node.on_stop([mt] {
      for (const auto& r : mt->stage.drain()) mt->publish(r);
    });
    if (node.input_connected("pose"))
      node.on_message<m::PenPose>("pose", [mt](const Message<m::PenPose>& msg) {
        if (!msg->valid() || !msg->direction() || !msg->tip()) return;
        mt->stage.set_pose(m::to_eigen(*msg->direction()), m::to_eigen(*msg->tip()),
                           msg->time_ns() != 0 ? msg->time_ns() : msg.info.source_ns);
      });
    if (node.input_connected("imu"))
      node.on_message<m::ImuSample>(
          "imu", [mt](const Message<m::ImuSample>& msg) { mt->stage.set_imu_pitch(msg->pitch(), msg.info.source_ns); });
  });
}
