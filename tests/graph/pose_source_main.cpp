// fires-test-pose-source: emits PenPose messages (a test fixture for type checks).
#include "fires/graph_file/run_node.hpp"
#include "fires/runtime/clock.hpp"
#include "fires/runtime/node.hpp"

int main(int argc, char** argv) {
  using namespace fires;
  using namespace fires::runtime;
  NodeInterface iface("test_pose_source", "emits PenPose messages at a fixed rate (test fixture)");
  iface.output<msgs::PenPose>("out", "poses").param("rate_hz", 10.0, "messages per second");
  return graph_file::run_node(argc, argv, iface, [](Node& node) {
    auto out = node.output<msgs::PenPose>("out");
    const double rate = node.param<double>("rate_hz");
    node.on_start([&node, out, rate]() mutable {
      node.every(1.0 / rate, [out]() mutable {
        msgs::PenPoseT p;
        out.publish(p, now_ns());
      });
    });
  });
}
