// fires-test-scene-source: what the renderer tests draw, published once at start, in the tracking world
// (metres, y down, z ahead):
//  - `curves`: two SmoothedCurves in the plane z = `z`, sampled every 2 mm, with tool Draw: the
//    closed boundary of a `side` × `side` square, then a chord across its middle (the ISS editor
//    makes a boundary, then splits the face in two);
//  - `surface`: a SurfaceMesh (revision 1), a sphere of radius `side` / 2 centred at (0, 0, z)
//    (geometry::make_icosphere, 3 subdivisions).
// Then it idles until stopped, or for `linger_s` seconds (> 0) and ends its streams (end of stream).
#include <array>
#include <stdexcept>
#include <vector>

#include "fires/geometry/primitives.hpp"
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

m::SurfaceMeshT sphere(double radius, double z) {
  const geometry::TriMesh mesh = geometry::make_icosphere(3, radius);
  m::SurfaceMeshT s;
  s.revision = 1;
  for (const auto v : mesh.vertices()) {
    const auto p = mesh.point(v);
    s.vertices.emplace_back(p[0], p[1], p[2] + z);
    const double n = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
    s.normals.emplace_back(p[0] / n, p[1] / n, p[2] / n);
  }
  for (const auto f : mesh.faces())
    for (const auto v : mesh.fv_range(f)) s.triangles.push_back(static_cast<std::uint32_t>(v.idx()));
  s.method = "test";
  return s;
}
}  // namespace

int main(int argc, char** argv) {
  NodeInterface iface("test_scene_source", "a square boundary, a chord and a sphere at start, for the renderer tests");
  iface.output<m::SmoothedCurve>("curves", "the square, then the chord, once, at start")
      .output<m::SurfaceMesh>("surface", "a sphere of radius side/2 at (0, 0, z), once, at start")
      .param("side", 0.2, "side of the square and diameter of the sphere, m")
      .param("z", 0.8, "depth of the square's plane and of the sphere's centre, m")
      .param("linger_s", 0.0, "> 0: seconds after start when the source ends its streams; 0: never");
  return graph_file::run_node(argc, argv, iface, [](Node& node) {
    auto curves = node.output<m::SmoothedCurve>("curves");
    auto surface = node.output<m::SurfaceMesh>("surface");
    const double side = node.param<double>("side"), z = node.param<double>("z");
    const double linger = node.param<double>("linger_s");
    if (!(side > 0.02 && side < 10))
      throw std::invalid_argument("test_scene_source parameter side must be in (0.02, 10) m.");
    if (!(linger >= 0)) throw std::invalid_argument("test_scene_source parameter linger_s must not be negative.");
    node.on_start([&node, curves, surface, side, z, linger]() mutable {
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
        curves.publish(c, t);
      }
      surface.publish(sphere(h, z), now_ns());
      if (linger > 0) node.after(linger, [&node] { node.stop(0); });
    });
  });
}
