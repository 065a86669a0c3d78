// fires-test-network-source: a test source of curve networks — the sphere of three great circles
// (Fig. 7.7) whose radius grows by `growth` per revision, `count` revisions (1, 2, ...) published
// back to back at start (a burst faster than any rebuild) or every `interval_s`, then it finishes.
#include "fires/geometry/reconstruction/example_networks.hpp"
#include "fires/graph_file/run_node.hpp"
#include "fires/mesh_codec/polyline_mesh_codec.hpp"
#include "fires/runtime/clock.hpp"
#include "fires/runtime/node.hpp"

int main(int argc, char** argv) {
  using namespace fires;
  using namespace fires::runtime;
  NodeInterface iface("test_network_source", "publishes sphere networks of growing radius (tests)");
  iface.output<msgs::PolylineMesh>("network", "revision k: the sphere network of radius radius·(1 + growth·(k − 1))")
      .param("count", 12, "revisions to publish, then finish")
      .param("radius", 0.05, "radius of revision 1, m")
      .param("growth", 0.02, "relative radius increase per revision")
      .param("interval_s", 0.0, "time between revisions, s (0 = all at once)");
  return graph_file::run_node(argc, argv, iface, [](Node& node) {
    const auto count = node.param<std::int64_t>("count");
    const double radius = node.param<double>("radius"), growth = node.param<double>("growth");
    const double interval = node.param<double>("interval_s");
    if (count < 1 || !(radius > 0) || !(growth > -0.5) || interval < 0)
      throw std::invalid_argument("count must be >= 1, radius > 0, growth > -0.5 and interval_s >= 0");
    auto out = node.output<msgs::PolylineMesh>("network");
    auto next = std::make_shared<std::int64_t>(1);
    auto publish_one = [&node, out, count, radius, growth, next]() mutable {
      const auto k = (*next)++;
      const auto net = geometry::sphere_network(radius * (1 + growth * static_cast<double>(k - 1)));
      auto& b = out.builder();
      out.publish(mesh_codec::build_message(b, net, static_cast<std::uint64_t>(k)), now_ns());
      if (k == count) {
        node.log().info("published {} networks", count);
        node.stop(0);
      }
    };
    node.on_start([&node, publish_one, count, interval]() mutable {
      if (interval > 0) {
        node.every(interval, publish_one);
      } else {
        for (std::int64_t k = 0; k < count; ++k) publish_one();
      }
    });
  });
}
