// fires-led-identifier: labels the triangulated points as LEDs 1–4 by their pairwise distances,
// discards interference and estimates the pen tip by eq. 4.13 (thesis §4.1.2). Publishes one
// PenPose per frame (valid = at least two LEDs identified). Wiring only; the algorithm is in lib/.
#include <bit>
#include <cmath>

#include "fires/graph_file/run_node.hpp"
#include "fires/led_identifier/identify.hpp"
#include "fires/runtime/node.hpp"
#include "fires/tracking/msg_eigen.hpp"

namespace {
using namespace fires;
using namespace fires::runtime;
namespace m = fires::msgs;
using tracking::to_eigen;
using tracking::to_msg;

Eigen::Vector3d unit_param(const Node& node, const std::string& name) {
  const auto v = node.param<std::vector<double>>(name);
  if (v.size() != 3) throw std::invalid_argument(name + " needs three numbers");
  const Eigen::Vector3d e(v[0], v[1], v[2]);
  if (!e.allFinite() || !(e.norm() > 0)) throw std::invalid_argument(name + " must be a finite non-zero vector");
  return e.normalized();
}
}  // namespace

int main(int argc, char** argv) {
  NodeInterface iface(
      "led_identifier",
      "labels 3D points as the pen's LEDs by their pairwise distances, rejects interference, estimates the "
      "tip by eq. 4.13");
  iface.input<m::LedPoints3D>("points", "triangulated candidate points (triangulator)")
      .output<m::PenPose>("pose",
                          "vision pose per frame: tip, direction, visible LEDs, residual; valid = at least two LEDs")
      .param("d1", 0.070, "LED 1 to LED 2, m")
      .param("d2", 0.040, "LED 2 to LED 3, m")
      .param("d3", 0.050, "LED 3 to LED 4, m")
      .param("tip_led_offset", 0.0, "pen tip to LED 1, m")
      .param("abs_tolerance", 0.003, "distance gate floor, m")
      .param("sigma_gate", 4.0, "distance gate in standard deviations of the measured distance")
      .param("max_tolerance", 0.0049, "distance gate cap, m (below half the smallest gap between the six distances)")
      .param("orientation_penalty", 25.0, "cost of a labelling pointing against the direction prior")
      .param("direction_fit", "ls-line",
             "ls-line (the thesis's least-squares line) | known-spacing (regression on l_i)")
      .param("track_prior", 0.2, "use the previous frame's direction as prior when at most this old, s (0 = off)")
      .param("world_up", std::vector<double>{0, -1, 0}, "up in the world frame (for the reported pitch)");
  return graph_file::run_node(argc, argv, iface, [](Node& node) {
    led_identifier::PenGeometry g;
    g.d1 = node.param<double>("d1");
    g.d2 = node.param<double>("d2");
    g.d3 = node.param<double>("d3");
    g.tip_led_offset = node.param<double>("tip_led_offset");
    g.validate();
    led_identifier::IdentifierParams ip;
    ip.abs_tolerance = node.param<double>("abs_tolerance");
    ip.sigma_gate = node.param<double>("sigma_gate");
    ip.max_tolerance = node.param<double>("max_tolerance");
    ip.orientation_penalty = node.param<double>("orientation_penalty");
    ip.validate();
    const auto fit = led_identifier::parse_direction_fit(node.param<std::string>("direction_fit"));
    const double track_prior = node.param<double>("track_prior");
    const Eigen::Vector3d up = unit_param(node, "world_up");
    auto table = std::make_shared<led_identifier::TipTable>(g);
    auto out = node.output<m::PenPose>("pose");
    struct Last {
      std::int64_t t_ns = 0;
      Eigen::Vector3d dir = Eigen::Vector3d::Zero();
    };
    auto last = std::make_shared<Last>();

    node.on_message<m::LedPoints3D>("points", [=](const Message<m::LedPoints3D>& msg) mutable {
      const std::int64_t t_ns = msg->time_ns() != 0 ? msg->time_ns() : msg.info.source_ns;
      std::vector<led_identifier::Candidate> cands;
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
          if (c.position.allFinite() && c.covariance.allFinite()) cands.push_back(c);
        }
      }
      // Prior: the previous frame's direction (the pen turns little in one frame), else the
      // matcher's (fused pose or IMU pitch).
      std::optional<Eigen::Vector3d> prior;
      if (track_prior > 0 && last->t_ns != 0 && std::abs(static_cast<double>(t_ns - last->t_ns)) * 1e-9 <= track_prior)
        prior = last->dir;
      else if (msg->direction_prior())
        prior = to_eigen(*msg->direction_prior());
      const auto id = led_identifier::identify(cands, g, ip, prior);

      auto& b = out.builder();
      std::vector<m::Vec3> leds;
      led_identifier::TipEstimate est;
      const bool valid = id.visible >= 2;
      if (valid) {
        std::array<std::optional<Eigen::Vector3d>, 4> pos;
        std::array<Eigen::Matrix3d, 4> cov;
        for (int a = 0; a < 4; ++a) {
          cov[a] = Eigen::Matrix3d::Identity() * 1e-6;
          const int c = id.candidate[a];
          if (c < 0) continue;
          pos[a] = cands[static_cast<std::size_t>(c)].position;
          cov[a] = cands[static_cast<std::size_t>(c)].covariance;
          leds.push_back(to_msg(*pos[a]));
        }
        est = led_identifier::estimate_tip(pos, cov, *table, fit);
        last->t_ns = t_ns;
        last->dir = est.direction;
      }
      const auto vleds = b.CreateVectorOfStructs(leds);
      m::PenPoseBuilder pb(b);
      const m::Vec3 tip = to_msg(est.tip), dir = to_msg(est.direction), zero(0, 0, 0);
      const m::Cov3 tc = tracking::to_cov3(est.covariance), dc = tracking::to_cov3(est.direction_covariance),
                    cc = tracking::to_cov3(est.centroid_covariance);
      if (valid) {
        pb.add_tip(&tip);
        pb.add_direction(&dir);
        pb.add_tip_covariance(&tc);
        pb.add_direction_covariance(&dc);
        pb.add_centroid_covariance(&cc);
        pb.add_residual(est.residual);
        pb.add_pitch(std::asin(std::clamp(est.direction.dot(up), -1.0, 1.0)));
        pb.add_tip_lever(est.lever);
        constexpr double ref = 1e-6;  // (1 mm)²: confidence 0.5 at 1 mm RMS per axis
        pb.add_confidence(ref / (ref + est.covariance.trace() / 3));
      } else {
        pb.add_confidence(0.0);
      }
      pb.add_velocity(&zero);
      pb.add_visible_mask(id.mask);
      pb.add_source(m::PoseSource::Vision);
      pb.add_leds(vleds);
      pb.add_time_ns(t_ns);
      pb.add_frame_index(msg->left_frame_index());
      pb.add_valid(valid);
      pb.add_interference(static_cast<std::uint32_t>(id.interference));
      pb.add_orientation_ambiguous(id.orientation_ambiguous);
      out.publish(pb.Finish(), msg.info.source_ns);
    });
  });
}
