// fires-kalman-fuser: fuses the vision pose with the pen's IMU (thesis §4.1.4, eqs. 4.18–4.21)
// and dead-reckons the tip through short occlusions. One fused PenPose per vision pose. Wiring
// only; the filters are in lib/.
#include <cmath>

#include "fires/graph_file/run_node.hpp"
#include "fires/kalman_fuser/pen_fuser.hpp"
#include "fires/msgs/eigen.hpp"

namespace {
using namespace fires;
using namespace fires::runtime;
namespace m = fires::msgs;
using msgs::to_eigen;
using msgs::to_msg;

Eigen::Vector3d vec3_param(const Node& node, const std::string& name) {
  const auto v = node.param<std::vector<double>>(name);
  if (v.size() != 3) throw std::invalid_argument(name + " needs three numbers");
  const Eigen::Vector3d e(v[0], v[1], v[2]);
  if (!e.allFinite()) throw std::invalid_argument(name + " must be finite");
  return e;
}
}  // namespace

int main(int argc, char** argv) {
  const kalman_fuser::FuserParams d;
  NodeInterface iface(
      "kalman_fuser",
      "vision + IMU fusion of the pen pose (pitch/roll Kalman filter, IMU-aided tip filter, dead reckoning)");
  iface.input<m::PenPose>("vision", "vision pose per frame (LED identifier)")
      .input<m::ImuSample>("imu", "pen IMU samples (pen driver); without it the vision pose passes through", false)
      .output<m::PenPose>("pose",
                          "fused pose per vision pose; source Fused, DeadReckoned (≤ max_dead_reckoning) or Vision")
      .param("q_angle", d.orientation.q_angle, "pitch/roll filter: angle process noise density, rad²/s (Q_α)")
      .param("q_rate", d.orientation.q_rate, "pitch/roll filter: rate random-walk density, (rad/s)²/s (Q_ω)")
      .param("accel_noise", d.accel_noise, "accelerometer noise per sample, m/s² (R_a = (accel_noise/g)² + motion)")
      .param("accel_dynamic_gain", d.accel_dynamic_gain,
             "tilt variance added per (m/s²)² of estimated motion acceleration")
      .param("gyro_noise", d.gyro_noise, "gyroscope noise per sample, rad/s")
      .param("accel_error_psd", d.accel_error_psd, "tip filter: acceleration error density, m²/s³")
      .param("gyro_psd", d.gyro_psd, "tip filter: gyro angle random walk, rad²/s")
      .param("gyro_bias_psd", d.gyro_bias_psd, "tip filter: gyro bias random walk, (rad/s)²/s")
      .param("gyro_bias_sd", d.gyro_bias_sd, "initial gyro bias uncertainty, rad/s")
      .param("vision_centroid_floor", d.vision_centroid_floor, "added to the LED centroid covariance (R_v), m²")
      .param("vision_axis_floor", d.vision_axis_floor, "added to the LED axis covariance, rad²")
      .param("vision_pitch_floor", d.vision_pitch_floor, "added to the vision pitch variance, rad²")
      .param("vision_gate", d.vision_gate,
             "reject vision fixes whose normalised innovation (chi-square, 6 dof) exceeds this (0 = off)")
      .param("vision_outlier", d.vision_outlier_m,
             "... and whose LED centroid is farther than this from the prediction, m")
      .param("max_dead_reckoning", d.max_dead_reckoning_s, "longest dead-reckoned span after the last vision fix, s")
      .param("imu_timeout", d.imu_timeout_s, "the IMU counts as present when its last sample is at most this old, s")
      .param("imu_time", "device", "IMU sample time: device (the driver's device-clock estimate) | host (receive time)")
      .param("imu_position", std::vector<double>{0.09, 0, 0}, "IMU position in the pen frame, m")
      .param("world_up", std::vector<double>{0, -1, 0}, "up in the world frame (gravity points the other way)")
      .param("gravity", d.gravity, "gravity magnitude, m/s²");
  return graph_file::run_node(argc, argv, iface, [](Node& node) {
    kalman_fuser::FuserParams p;
    p.orientation.q_angle = node.param<double>("q_angle");
    p.orientation.q_rate = node.param<double>("q_rate");
    p.accel_noise = node.param<double>("accel_noise");
    p.accel_dynamic_gain = node.param<double>("accel_dynamic_gain");
    p.gyro_noise = node.param<double>("gyro_noise");
    p.accel_error_psd = node.param<double>("accel_error_psd");
    p.gyro_psd = node.param<double>("gyro_psd");
    p.gyro_bias_psd = node.param<double>("gyro_bias_psd");
    p.gyro_bias_sd = node.param<double>("gyro_bias_sd");
    p.vision_centroid_floor = node.param<double>("vision_centroid_floor");
    p.vision_axis_floor = node.param<double>("vision_axis_floor");
    p.vision_pitch_floor = node.param<double>("vision_pitch_floor");
    p.max_dead_reckoning_s = node.param<double>("max_dead_reckoning");
    p.vision_gate = node.param<double>("vision_gate");
    p.vision_outlier_m = node.param<double>("vision_outlier");
    p.imu_timeout_s = node.param<double>("imu_timeout");
    p.imu_position = vec3_param(node, "imu_position");
    p.up = vec3_param(node, "world_up");
    p.gravity = node.param<double>("gravity");
    const auto imu_time = node.param<std::string>("imu_time");
    if (imu_time != "device" && imu_time != "host") throw std::invalid_argument("imu_time must be device or host");
    const bool device_time = imu_time == "device";
    auto fuser = std::make_shared<kalman_fuser::PenFuser>(p);
    // Times in seconds from the first message keep full precision in the filters' doubles.
    auto base = std::make_shared<std::int64_t>(0);
    auto secs = [base](std::int64_t ns) {
      if (*base == 0) *base = ns;
      return static_cast<double>(ns - *base) * 1e-9;
    };
    auto out = node.output<m::PenPose>("pose");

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
