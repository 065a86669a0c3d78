// The triangulator stage: Params{} is the node's configuration (the ideal calibration of
// minoru-sim, midpoint), good pairs become points with their indices and cost, and the stage drops
// (and counts) pairs too near a camera, reprojecting badly or not triangulable.
#include <doctest/doctest.h>

#include <cmath>
#include <string>
#include <vector>

#include "fires/triangulator/triangulator.hpp"
#include "fires/vision/rig.hpp"

using namespace fires;

namespace {
std::vector<std::string> names(triangulator::Params p) {
  std::vector<std::string> out;
  p.visit([&](const char* name, auto&, const char* doc) {
    CHECK(std::string(doc).size() > 10);
    out.emplace_back(name);
  });
  return out;
}
}  // namespace

TEST_CASE("triangulator stage: defaults, points with indices and cost, rejections") {
  CHECK(names({}) == std::vector<std::string>{"calibration", "rig", "method", "min_depth", "max_reprojection_px"});
  const triangulator::Params p;
  const triangulator::Triangulator t(p);
  CHECK(t.method() == vision::TriangulationMethod::Midpoint);
  CHECK(t.rig().baseline() == doctest::Approx(0.06));
  const auto& rig = t.rig();

  const Eigen::Vector3d X(0.05, -0.02, 0.8), near(0.0, 0.0, 0.03);
  auto pair_of = [&](const Eigen::Vector3d& P, int li, int ri, double cost) {
    return triangulator::Pair{{*rig.project_left(P), *rig.project_right(P)}, li, ri, cost};
  };
  auto off = pair_of(X, 2, 3, 0.0);
  off.pixels.right.y() += 20;  // 20 px off the epipolar line: reprojects ≈ 10 px off
  const auto r = t.process({pair_of(X, 4, 1, 1.25), pair_of(near, 0, 0, 0.0), off});
  REQUIRE(r.points.size() == 1);
  CHECK(r.rejected == 2);
  CHECK((r.points[0].point.position - X).norm() < 1e-9);
  CHECK(r.points[0].left_index == 4);
  CHECK(r.points[0].right_index == 1);
  CHECK(r.points[0].cost == 1.25);
  CHECK(r.points[0].point.covariance.allFinite());

  // A looser reprojection gate keeps the off-epipolar pair; a nearer depth limit the near point.
  triangulator::Params loose;
  loose.max_reprojection_px = 50;
  loose.min_depth = 0.01;
  const auto r2 = triangulator::Triangulator(rig, loose).process({pair_of(near, 0, 0, 0.0), off});
  CHECK(r2.points.size() == 2);

  triangulator::Params bad;
  bad.method = "optimal";
  CHECK_THROWS_WITH_AS(triangulator::Triangulator(rig, bad), doctest::Contains("unknown triangulation method"),
                       std::invalid_argument);
  bad = {};
  bad.max_reprojection_px = 0;
  CHECK_THROWS_WITH_AS(triangulator::Triangulator(rig, bad), doctest::Contains("max_reprojection_px"),
                       std::invalid_argument);
  bad = {};
  bad.rig = "no-such-rig";
  CHECK_THROWS_WITH_AS(triangulator::Triangulator{bad}, doctest::Contains("rig 'no-such-rig' not found"),
                       std::invalid_argument);
}
