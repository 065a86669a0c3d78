// fires-kalman-fuser: fuses the vision pose with the pen's IMU (thesis §4.1.4, eqs. 4.18–4.21)
// and dead-reckons the tip through short occlusions. One fused PenPose per vision pose. Message ↔
// struct conversion and wiring only; the stage is fires/kalman_fuser/kalman_fuser.hpp (PenFuser).
#include <cmath>

#include "fires/graph_file/run_node.hpp"
#include "fires/kalman_fuser/kalman_fuser.hpp"
#include "fires/msgs/eigen.hpp"
#include "fires/runtime/node.hpp"
#include "fires/runtime/params.hpp"

namespace {
using namespace fires;
using namespace fires::runtime;
namespace m = fires::msgs;
using msgs::to_eigen;
using msgs::to_msg;
}  // namespace

int main(int argc, char** argv) {
  NodeInterface iface(
      "kalman_fuser",
      "vision + IMU fusion of the pen pose (pitch/roll Kalman filter, IMU-aided tip filter, dead reckoning)");
  iface.input<m::PenPose>("vision", "vision pose per frame (LED identifier)")
      .input<m::ImuSample>("imu", "pen IMU samples (pen driver); without it the vision pose passes through", false)
      .output<m::PenPose>("pose",
                          "fused pose per vision pose; source Fused, DeadReckoned (≤ max_dead_reckoning) or Vision");
  declare_params<kalman_fuser::Params>(iface);
  return graph_file::run_node(argc, argv, iface, [](Node& node) {
    const auto p = read_params<kalman_fuser::Params>(node);
    const bool device_time = p.imu_time == "device";
    auto fuser = std::make_shared<kalman_fuser::PenFuser>(p.filter);
    // Times in seconds from the first message keep full precision in the filters' doubles.
    auto base = std::make_shared<std::int64_t>(0);
    auto secs = [base](std::int64_t ns) {
      if (*base == 0) *base = ns;
      return static_cast<double>(ns - *base) * 1e-9;
    };
    auto out = node.output<m::PenPose>("pose");
    // Samples that came after the fuser had moved past their time are handled differently from
    // punctual ones (orientation only, or a vision fix moved to the filter's time): a replay that
    // differs from its live run starts where these counts differ.
    node.on_stop([fuser, &node] {
      node.log().info("late IMU samples {}, late vision poses {}, rejected vision fixes {}", fuser->late_imu(),
                      fuser->late_vision(), fuser->rejected_vision());
    });

    if (node.input_connected("imu"))
      node.on_message<m::ImuSample>("imu", [fuser, secs, device_time](const Message<m::ImuSample>& msg) {
        if (!msg->accel() || !msg->gyro()) return;
        const std::int64_t t = device_time && msg->device_ns() != 0 ? msg->device_ns() : msg->host_receive_ns();
        if (t == 0) return;
        fuser->add_imu({secs(t), to_eigen(*msg->accel()), to_eigen(*msg->gyro())});
      });

    node.on_message<m::PenPose>("vision", [fuser, secs, base, out](const Message<m::PenPose>& msg) mutable {
      const std::int64_t t_ns = msg->time_ns() != 0 ? msg->time_ns() : msg.info.source_ns;
      kalman_fuser::VisionInput v;
      v.t = secs(t_ns);
      v.valid = msg->valid() && msg->tip() && msg->direction();
      if (v.valid) {
        v.tip = to_eigen(*msg->tip());
        v.direction = to_eigen(*msg->direction());
        if (msg->tip_covariance()) v.tip_cov = to_eigen(*msg->tip_covariance());
        if (msg->direction_covariance()) v.direction_cov = to_eigen(*msg->direction_covariance());
        if (msg->centroid_covariance()) v.centroid_cov = to_eigen(*msg->centroid_covariance());
        v.lever = msg->tip_lever();
        v.confidence = msg->confidence();
      }
      const kalman_fuser::FusedPose f = fuser->add_vision(v);

      auto& b = out.builder();
      std::vector<m::Vec3> leds;
      if (msg->leds())
        for (const auto* l : *msg->leds()) leds.push_back(*l);
      const auto vleds = b.CreateVectorOfStructs(leds);
      m::PenPoseBuilder pb(b);
      const m::Vec3 tip = to_msg(f.tip), dir = to_msg(f.direction), vel = to_msg(f.velocity);
      const m::Cov3 tc = msgs::to_cov3(f.tip_cov);
      if (f.valid) {
        pb.add_tip(&tip);
        pb.add_direction(&dir);
        pb.add_tip_covariance(&tc);
        pb.add_velocity(&vel);
      }
      if (msg->direction_covariance()) pb.add_direction_covariance(msg->direction_covariance());
      if (msg->centroid_covariance()) pb.add_centroid_covariance(msg->centroid_covariance());
      pb.add_visible_mask(msg->visible_mask());
      pb.add_residual(msg->residual());
      pb.add_pitch(f.pitch);
      pb.add_roll(f.roll);
      pb.add_source(f.source == kalman_fuser::Source::Fused          ? m::PoseSource::Fused
                    : f.source == kalman_fuser::Source::DeadReckoned ? m::PoseSource::DeadReckoned
                                                                     : m::PoseSource::Vision);
      pb.add_since_vision_s(f.since_vision_s);
      pb.add_leds(vleds);
      pb.add_confidence(f.valid ? f.confidence : 0.0);
      pb.add_time_ns(t_ns);
      pb.add_frame_index(msg->frame_index());
      pb.add_valid(f.valid);
      pb.add_tip_lever(msg->tip_lever());
      pb.add_interference(msg->interference());
      pb.add_orientation_ambiguous(msg->orientation_ambiguous());
      out.publish(pb.Finish(), msg.info.source_ns);
    });
  });
}
