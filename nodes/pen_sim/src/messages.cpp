#include "fires/pen_sim/messages.hpp"

#include <memory>

#include "fires/msgs/eigen.hpp"

namespace fires::pen_sim {

msgs::GroundTruthT ground_truth(const ImuRecord& r) {
  msgs::GroundTruthT g;
  g.time_ns = r.sample_ns;
  g.frame_index = r.n;
  g.camera_id = "imu";
  const auto& s = r.state;
  g.tip = std::make_unique<msgs::Vec3>(msgs::to_msg(s.tip));
  g.orientation =
      std::make_unique<msgs::Quat>(s.orientation.w(), s.orientation.x(), s.orientation.y(), s.orientation.z());
  g.velocity = std::make_unique<msgs::Vec3>(msgs::to_msg(s.velocity));
  g.angular_velocity = std::make_unique<msgs::Vec3>(msgs::to_msg(s.angular_velocity));
  for (const auto& led : s.leds()) g.leds.push_back(msgs::to_msg(led));
  g.drawing = (s.buttons & 1) != 0;
  return g;
}

}  // namespace fires::pen_sim
