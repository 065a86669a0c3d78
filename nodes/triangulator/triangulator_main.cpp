// fires-triangulator: triangulates every candidate pair of the stereo matcher (thesis §4.1.1,
// eqs. 4.3–4.10; method selectable) and publishes the 3D points with their reprojection error and
// covariance. Message ↔ struct conversion and wiring only; the stage is fires/triangulator/triangulator.hpp.
#include <algorithm>
#include <cmath>

#include "fires/graph_file/run_node.hpp"
#include "fires/msgs/eigen.hpp"
#include "fires/runtime/node.hpp"
#include "fires/runtime/params.hpp"
#include "fires/triangulator/triangulator.hpp"

namespace {
using namespace fires;
using namespace fires::runtime;
namespace m = fires::msgs;

m::TriangulationMethod to_msg(vision::TriangulationMethod x) {
  switch (x) {
    case vision::TriangulationMethod::DepthLeastSquares: return m::TriangulationMethod::DepthLeastSquares;
    case vision::TriangulationMethod::Linear: return m::TriangulationMethod::Linear;
    case vision::TriangulationMethod::Midpoint: break;
  }
  return m::TriangulationMethod::Midpoint;
}
}  // namespace

int main(int argc, char** argv) {
  NodeInterface iface("triangulator",
                      "3D LED points from the matched blob pairs: depth least squares, linear or midpoint");
  iface.input<m::StereoMatches>("matches", "candidate left/right pairs (stereo matcher)")
      .output<m::LedPoints3D>("points", "one point per candidate pair, world (left camera) frame; source_ns copied");
  declare_params<triangulator::Params>(iface);
  return graph_file::run_node(argc, argv, iface, [](Node& node) {
    const auto stage = std::make_shared<triangulator::Triangulator>(read_params<triangulator::Params>(node));
    auto out = node.output<m::LedPoints3D>("points");
    node.on_message<m::StereoMatches>("matches", [stage, out](const Message<m::StereoMatches>& msg) mutable {
      std::vector<triangulator::Pair> pairs;
      std::uint32_t rejected = 0;
      const auto* lb = msg->left_blobs();
      const auto* rb = msg->right_blobs();
      if (msg->matches() && lb && rb)
        for (const auto* x : *msg->matches()) {
          if (x->left_index() >= lb->size() || x->right_index() >= rb->size()) {
            ++rejected;
            continue;
          }
          const auto* bl = lb->Get(x->left_index());
          const auto* br = rb->Get(x->right_index());
          // The message carries the score exp(−cost/2); the identifier wants the cost.
          pairs.push_back({{m::to_eigen(bl->centroid()), m::to_eigen(br->centroid()), m::to_eigen(bl->covariance()),
                            m::to_eigen(br->covariance())},
                           x->left_index(),
                           x->right_index(),
                           -2.0 * std::log(std::clamp(x->score(), 1e-300, 1.0))});
        }
      const auto r = stage->process(pairs);
      std::vector<m::LedPoint> pts;
      std::vector<double> cost;
      for (const auto& q : r.points) {
        pts.emplace_back(m::to_msg(q.point.position), m::to_cov3(q.point.covariance), q.point.reprojection_error_px,
                         static_cast<std::uint16_t>(q.left_index), static_cast<std::uint16_t>(q.right_index),
                         std::uint8_t{0});
        cost.push_back(q.cost);
      }
      auto& b = out.builder();
      const auto vp = b.CreateVectorOfStructs(pts);
      const auto vc = b.CreateVector(cost);
      m::LedPoints3DBuilder pb(b);
      pb.add_method(to_msg(stage->method()));
      pb.add_points(vp);
      pb.add_time_ns(msg->time_ns() != 0 ? msg->time_ns() : msg.info.source_ns);
      pb.add_left_frame_index(msg->left_frame_index());
      pb.add_right_frame_index(msg->right_frame_index());
      pb.add_pairing_cost(vc);
      if (msg->direction_prior()) pb.add_direction_prior(msg->direction_prior());
      pb.add_rejected(rejected + r.rejected);
      out.publish(pb.Finish(), msg.info.source_ns);
    });
  });
}
