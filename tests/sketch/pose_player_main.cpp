// fires-test-pose-player: the true pen pose of a scripted motion (motion/), as the tracking chain
// would estimate it without noise, for the sketch integration tests (tests/sketch). It plays the
// same motion file as fires-pen-sim on the launch's common epoch, so the poses and the pen's
// button packets (simulator → driver) describe one movement; it stands in for the cameras, blob
// detectors, matcher, triangulator, LED identifier and fuser, which config/sim-sketch.yaml runs for real.
#include "fires/graph_file/run_node.hpp"
#include "fires/motion/motion.hpp"
#include "fires/msgs/eigen.hpp"
#include "fires/runtime/clock.hpp"
#include "fires/runtime/node.hpp"

int main(int argc, char** argv) {
  using namespace fires;
  using namespace fires::runtime;
  NodeInterface iface("test_pose_player", "the true PenPose of a scripted motion on the launch epoch (test fixture)");
  iface.output<msgs::PenPose>("pose", "true tip and axis, world frame, one per period")
      .param("motion", std::string("static"), "motion file (.yaml/.csv) or built-in name, as fires-pen-sim's")
      .param("rate_hz", 100.0, "poses per second")
      .param("time_scale", 1.0, "motion seconds per wall second (as fires-pen-sim's)");
  return graph_file::run_node(argc, argv, iface, [](Node& node) {
    const double rate = node.param<double>("rate_hz"), scale = node.param<double>("time_scale");
    if (!(rate > 0) || !(scale > 0)) throw std::invalid_argument("rate_hz and time_scale must be > 0");
    auto motion = std::make_shared<motion::PenMotion>(motion::PenMotion::from_spec(node.param<std::string>("motion")));
    auto out = node.output<msgs::PenPose>("pose");
    node.on_start([&node, motion, out, rate, scale]() mutable {
      const motion::MotionClock clock{node.graph_start_ns(), scale};
      node.every(1.0 / rate, [motion, out, clock]() mutable {
        const std::int64_t now = now_ns();
        const motion::PenState s = motion->at(clock.at(now));
        msgs::PenPoseT p;
        p.tip = std::make_unique<msgs::Vec3>(msgs::to_msg(s.tip));
        p.direction = std::make_unique<msgs::Vec3>(msgs::to_msg(s.orientation * Eigen::Vector3d::UnitX()));
        p.velocity = std::make_unique<msgs::Vec3>(msgs::to_msg(s.velocity));
        p.visible_mask = 0x0F;
        p.time_ns = now;
        p.valid = true;
        p.confidence = 1.0;
        out.publish(p, now);
      });
    });
  });
}
