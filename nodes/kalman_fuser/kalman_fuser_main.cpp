// fires-kalman-fuser: fuses the vision pose with the pen's IMU (thesis §4.1.4, eqs. 4.18–4.21)
// and dead-reckons the tip through short occlusions. One fused PenPose per vision pose. Message ↔
// struct conversion and wiring only; the stage is fires/kalman_fuser/kalman_fuser.hpp (PenFuser).
#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>

#include "fires/graph_file/run_node.hpp"
#include "fires/kalman_fuser/kalman_fuser.hpp"
#include "fires/msgs/eigen.hpp"
#include "fires/runtime/clock.hpp"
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

    // The reorder window: vision poses wait for the IMU stream to pass their time (vision_hold.hpp).
    struct Pending {
      std::int64_t t_ns = 0, source_ns = 0;
      m::PenPoseT in;
    };
    auto hold = std::make_shared<kalman_fuser::VisionHold<Pending>>(
        kalman_fuser::VisionHoldParams{node.input_connected("imu") ? p.imu_wait : 0.0});

    // One instance shared by every callback (it holds the output and its builder).
    auto fuse = std::make_shared<std::function<void(const Pending&)>>([fuser, secs, out](const Pending& pv) mutable {
      const m::PenPoseT& in = pv.in;
      kalman_fuser::VisionInput v;
      v.t = secs(pv.t_ns);
      v.valid = in.valid && in.tip && in.direction;
      if (v.valid) {
        v.tip = to_eigen(*in.tip);
        v.direction = to_eigen(*in.direction);
        if (in.tip_covariance) v.tip_cov = to_eigen(*in.tip_covariance);
        if (in.direction_covariance) v.direction_cov = to_eigen(*in.direction_covariance);
        if (in.centroid_covariance) v.centroid_cov = to_eigen(*in.centroid_covariance);
        v.lever = in.tip_lever;
        v.confidence = in.confidence;
      }
      const kalman_fuser::FusedPose f = fuser->add_vision(v);

      auto& b = out.builder();
      const auto vleds = b.CreateVectorOfStructs(in.leds);
      m::PenPoseBuilder pb(b);
      const m::Vec3 tip = to_msg(f.tip), dir = to_msg(f.direction), vel = to_msg(f.velocity);
      const m::Cov3 tc = msgs::to_cov3(f.tip_cov);
      if (f.valid) {
        pb.add_tip(&tip);
        pb.add_direction(&dir);
        pb.add_tip_covariance(&tc);
        pb.add_velocity(&vel);
      }
      if (in.direction_covariance) pb.add_direction_covariance(in.direction_covariance.get());
      if (in.centroid_covariance) pb.add_centroid_covariance(in.centroid_covariance.get());
      pb.add_visible_mask(in.visible_mask);
      pb.add_residual(in.residual);
      pb.add_pitch(f.pitch);
      pb.add_roll(f.roll);
      pb.add_source(f.source == kalman_fuser::Source::Fused          ? m::PoseSource::Fused
                    : f.source == kalman_fuser::Source::DeadReckoned ? m::PoseSource::DeadReckoned
                                                                     : m::PoseSource::Vision);
      pb.add_since_vision_s(f.since_vision_s);
      pb.add_leds(vleds);
      pb.add_confidence(f.valid ? f.confidence : 0.0);
      pb.add_time_ns(pv.t_ns);
      pb.add_frame_index(in.frame_index);
      pb.add_valid(f.valid);
      pb.add_tip_lever(in.tip_lever);
      pb.add_interference(in.interference);
      pb.add_orientation_ambiguous(in.orientation_ambiguous);
      out.publish(pb.Finish(), pv.source_ns);
    });
    // One timer at a time, for the oldest held pose's deadline.
    auto timer = std::make_shared<bool>(false);
    auto arm = std::make_shared<std::function<void()>>();
    const std::weak_ptr<std::function<void()>> rearm = arm;  // weak: no cycle through itself
    *arm = [hold, fuse, timer, rearm, &node] {
      const auto d = hold->deadline();
      if (!d || *timer) return;
      *timer = true;
      node.after(std::max(0.0, static_cast<double>(*d - now_ns()) * 1e-9), [hold, fuse, timer, rearm] {
        *timer = false;
        for (const auto& pv : hold->expire(now_ns())) (*fuse)(pv);
        if (const auto a = rearm.lock()) (*a)();
      });
    };

    if (node.input_connected("imu"))
      node.on_message<m::ImuSample>("imu", [fuser, secs, device_time, hold, fuse](const Message<m::ImuSample>& msg) {
        if (!msg->accel() || !msg->gyro()) return;
        const std::int64_t t = device_time && msg->device_ns() != 0 ? msg->device_ns() : msg->host_receive_ns();
        if (t == 0) return;
        fuser->add_imu({secs(t), to_eigen(*msg->accel()), to_eigen(*msg->gyro())});
        for (const auto& pv : hold->imu(t, now_ns())) (*fuse)(pv);
      });

    node.on_message<m::PenPose>("vision", [hold, fuse, arm](const Message<m::PenPose>& msg) {
      Pending pv;
      pv.t_ns = msg->time_ns() != 0 ? msg->time_ns() : msg.info.source_ns;
      pv.source_ns = msg.info.source_ns;
      msg->UnPackTo(&pv.in);
      for (const auto& v : hold->vision(pv.t_ns, now_ns(), std::move(pv))) (*fuse)(v);
      (*arm)();
    });
    const double wait_ms = node.input_connected("imu") ? p.imu_wait * 1e3 : 0.0;
    node.on_stop([hold, fuse, wait_ms, &node] {
      for (const auto& pv : hold->drain()) (*fuse)(pv);
      auto w = hold->waits();
      std::sort(w.begin(), w.end());
      auto q = [&](double f) { return w.empty() ? 0.0 : w[static_cast<std::size_t>(f * (w.size() - 1))] * 1e3; };
      node.log().info(
          "vision poses waited for the IMU: p50 {:.2f} ms, p99 {:.2f} ms, max {:.2f} ms over {}; {} released "
          "by the {:.0f} ms limit ({} of them while the IMU was streaming, late)",
          q(0.5), q(0.99), q(1.0), w.size(), hold->timed_out(), wait_ms, hold->timed_out_late());
    });
  });
}
