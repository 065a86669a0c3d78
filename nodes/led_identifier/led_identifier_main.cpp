// fires-led-identifier: labels the triangulated points as LEDs 1–4 by their pairwise distances,
// discards interference and estimates the pen tip by eq. 4.13 (thesis §4.1.2). Publishes one
// PenPose per frame (valid = at least two LEDs identified). Wiring only; the algorithm is in lib/.
#include <bit>
#include <cmath>

#include "fires/graph_file/run_node.hpp"
#include "fires/led_identifier/led_identifier.hpp"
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
      "led_identifier",
      "labels 3D points as the pen's LEDs by their pairwise distances, rejects interference, estimates the "
      "tip by eq. 4.13");
  iface.input<m::LedPoints3D>("points", "triangulated candidate points (triangulator)")
      .output<m::PenPose>("pose",
                          "vision pose per frame: tip, direction, visible LEDs, residual; valid = at least two LEDs");
  declare_params<led_identifier::Params>(iface);
  return graph_file::run_node(argc, argv, iface, [](Node& node) {
    auto stage = std::make_shared<led_identifier::LedIdentifier>(read_params<led_identifier::Params>(node));
    auto out = node.output<m::PenPose>("pose");
    node.on_message<m::LedPoints3D>("points", [stage, out](const Message<m::LedPoints3D>& msg) mutable {
      led_identifier::Frame f;
      f.t_ns = msg->time_ns() != 0 ? msg->time_ns() : msg.info.source_ns;
      if (msg->points()) {
        const auto* cost = msg->pairing_cost();
        for (flatbuffers::uoffset_t i = 0; i < msg->points()->size(); ++i) {
          const auto* p = msg->points()->Get(i);
          led_identifier::Candidate c;
          c.position = to_eigen(p->position());
          c.covariance = to_eigen(p->covariance());
          c.left_index = p->left_index();
          c.right_index = p->right_index();
          c.cost = (cost && i < cost->size() && std::isfinite(cost->Get(i))) ? cost->Get(i) : 0.0;
          if (c.position.allFinite() && c.covariance.allFinite()) f.candidates.push_back(c);
        }
      }
      if (msg->direction_prior()) f.direction_prior = to_eigen(*msg->direction_prior());
      const led_identifier::Pose pose = stage->process(f);
      const auto& est = pose.tip;

      auto& b = out.builder();
      std::vector<m::Vec3> leds;
      for (const auto& l : pose.leds) leds.push_back(to_msg(l));
      const auto vleds = b.CreateVectorOfStructs(leds);
      m::PenPoseBuilder pb(b);
      const m::Vec3 tip = to_msg(est.tip), dir = to_msg(est.direction), zero(0, 0, 0);
      const m::Cov3 tc = msgs::to_cov3(est.covariance), dc = msgs::to_cov3(est.direction_covariance),
                    cc = msgs::to_cov3(est.centroid_covariance);
      if (pose.valid) {
        pb.add_tip(&tip);
        pb.add_direction(&dir);
        pb.add_tip_covariance(&tc);
        pb.add_direction_covariance(&dc);
        pb.add_centroid_covariance(&cc);
        pb.add_residual(est.residual);
        pb.add_pitch(pose.pitch);
        pb.add_tip_lever(est.lever);
      }
      pb.add_confidence(pose.confidence);
      pb.add_velocity(&zero);
      pb.add_visible_mask(pose.id.mask);
      pb.add_source(m::PoseSource::Vision);
      pb.add_leds(vleds);
      pb.add_time_ns(f.t_ns);
      pb.add_frame_index(msg->left_frame_index());
      pb.add_valid(pose.valid);
      pb.add_interference(static_cast<std::uint32_t>(pose.id.interference));
      pb.add_orientation_ambiguous(pose.id.orientation_ambiguous);
      out.publish(pb.Finish(), msg.info.source_ns);
    });
  });
}
