// fires-test-curve-source: drawn curves for the renderer → ISS editor test. At start it publishes two
// SmoothedCurves in the plane z = `z` (metres, the tracking world: y down, z ahead), sampled every
// 2 mm, with tool Draw: the closed boundary of a `side` × `side` square, then a chord across its
// middle (the editor makes a boundary, then splits the face in two); then it idles until stopped.
#include <array>
#include <stdexcept>
#include <vector>

#include "fires/graph_file/run_node.hpp"
#include "fires/runtime/clock.hpp"
#include "fires/runtime/node.hpp"

namespace {
using namespace fires;
using namespace fires::runtime;
namespace m = fires::msgs;

// The polyline through `corners`, a point every 2 mm along segments of length `side`.
std::vector<m::Vec3> path(const std::vector<std::array<double, 2>>& corners, double side, double z) {
  const int per_segment = static_cast<int>(side / 0.002);
  std::vector<m::Vec3> out{{corners[0][0], corners[0][1], z}};
  for (std::size_t i = 1; i < corners.size(); ++i)
    for (int k = 1; k <= per_segment; ++k) {
      const double t = double(k) / per_segment;
      out.emplace_back(corners[i - 1][0] + t * (corners[i][0] - corners[i - 1][0]),
                       corners[i - 1][1] + t * (corners[i][1] - corners[i - 1][1]), z);
    }
  return out;
}
}  // namespace

int main(int argc, char** argv) {
  NodeInterface iface("test_curve_source", "a square boundary and a chord at start, for the renderer -> editor test");
  iface.output<m::SmoothedCurve>("curves", "the square, then the chord, once, at start")
      .param("side", 0.2, "side of the square, m")
      .param("z", 0.8, "depth of the square's plane, m");
  return graph_file::run_node(argc, argv, iface, [](Node& node) {
    auto out = node.output<m::SmoothedCurve>("curves");
    const double side = node.param<double>("side"), z = node.param<double>("z");
    if (!(side > 0.02 && side < 10))
      throw std::invalid_argument("test_curve_source parameter side must be in (0.02, 10) m.");
    node.on_start([out, side, z]() mutable {
      const double h = side / 2;
      const std::vector<std::vector<std::array<double, 2>>> strokes{{{-h, -h}, {h, -h}, {h, h}, {-h, h}, {-h, -h}},
                                                                    {{-h, 0}, {h, 0}}};
      for (std::size_t i = 0; i < strokes.size(); ++i) {
        const std::int64_t t = now_ns();
        m::SmoothedCurveT c;
        c.stroke_id = i + 1;
        c.points = path(strokes[i], side, z);
        c.spacing = 0.002;
        c.tool = m::Tool::Draw;
        c.begin_ns = t - 1'000'000'000;
        c.end_ns = t;
        out.publish(c, t);
      }
    });
  });
}
