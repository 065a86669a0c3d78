// fires-triangulator: triangulates every candidate pair of the stereo matcher (thesis §4.1.1,
// eqs. 4.3–4.10; method selectable) on undistorted normalised coordinates and publishes the 3D
// points with their reprojection error and covariance. Wiring only; the algorithms are in lib/.
#include <cmath>

#include "fires/graph_file/run_node.hpp"
#include "fires/runtime/node.hpp"
#include "fires/tracking/msg_eigen.hpp"
#include "fires/triangulator/calibration_io.hpp"
#include "fires/triangulator/triangulate.hpp"

namespace {
using namespace fires;
using namespace fires::runtime;
namespace m = fires::msgs;
using tracking::to_eigen;
using tracking::to_msg;
}  // namespace

int main(int argc, char** argv) {
  NodeInterface iface("triangulator",
                      "3D LED points from the matched blob pairs: depth least squares, linear or midpoint");
  iface.input<m::StereoMatches>("matches", "candidate left/right pairs (stereo matcher)")
      .output<m::LedPoints3D>("points", "one point per candidate pair, world (left camera) frame; source_ns copied")
      .param("calibration", "",
             "stereo calibration file (OpenCV YAML from calibrate); empty = the rig's ideal calibration")
      .param("rig", "minoru-sim", "rig name in config/rigs/ or path (used when calibration is empty)")
      .param("method", "midpoint", "depth-ls (eqs. 4.3-4.5) | linear (eq. 4.6) | midpoint (eqs. 4.7-4.10)")
      .param("min_depth", 0.05, "points nearer than this to either camera are dropped, m")
      .param("max_reprojection_px", 3.0, "points whose RMS reprojection error exceeds this are dropped, px");
  return graph_file::run_node(argc, argv, iface, [](Node& node) {
    const auto geom =
        triangulator::load_stereo_geometry(node.param<std::string>("calibration"), node.param<std::string>("rig"));
    const auto method = triangulator::parse_method(node.param<std::string>("method"));
    const double min_depth = node.param<double>("min_depth");
    const double max_reproj = node.param<double>("max_reprojection_px");
    if (!(max_reproj > 0)) throw std::invalid_argument("max_reprojection_px must be > 0");
    const m::TriangulationMethod mm = method == triangulator::Method::DepthLeastSquares
                                          ? m::TriangulationMethod::DepthLeastSquares
                                      : method == triangulator::Method::Linear ? m::TriangulationMethod::Linear
                                                                               : m::TriangulationMethod::Midpoint;
    auto out = node.output<m::LedPoints3D>("points");
    node.on_message<m::StereoMatches>("matches", [=](const Message<m::StereoMatches>& msg) mutable {
      std::vector<m::LedPoint> pts;
      std::vector<double> cost;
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
          triangulator::PixelPair pp{to_eigen(bl->centroid()), to_eigen(br->centroid()), to_eigen(bl->covariance()),
                                     to_eigen(br->covariance())};
          const auto t = triangulator::triangulate(geom, method, pp);
          if (!t || t->depth_left < min_depth || t->depth_right < min_depth ||
              !(t->reprojection_error_px <= max_reproj) || !t->covariance.allFinite()) {
            ++rejected;
            continue;
          }
          pts.emplace_back(to_msg(t->position), tracking::to_cov3(t->covariance), t->reprojection_error_px,
                           x->left_index(), x->right_index(), std::uint8_t{0});
          const double s = std::clamp(x->score(), 1e-300, 1.0);
          cost.push_back(-2.0 * std::log(s));
        }
      auto& b = out.builder();
      const auto vp = b.CreateVectorOfStructs(pts);
      const auto vc = b.CreateVector(cost);
      m::LedPoints3DBuilder pb(b);
      pb.add_method(mm);
      pb.add_points(vp);
      pb.add_time_ns(msg->time_ns() != 0 ? msg->time_ns() : msg.info.source_ns);
      pb.add_left_frame_index(msg->left_frame_index());
      pb.add_right_frame_index(msg->right_frame_index());
      pb.add_pairing_cost(vc);
      if (msg->direction_prior()) pb.add_direction_prior(msg->direction_prior());
      pb.add_rejected(rejected);
      out.publish(pb.Finish(), msg.info.source_ns);
    });
  });
}
