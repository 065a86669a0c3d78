// The Kalman fuser's params: Params{} are the filters' defaults (FuserParams), declared in the
// node's order, and bad values fail with one sentence.
#include <doctest/doctest.h>

#include <string>
#include <vector>

#include "fires/kalman_fuser/kalman_fuser.hpp"

using namespace fires::kalman_fuser;

TEST_CASE("kalman fuser params: names, defaults, validation") {
  std::vector<std::string> names;
  Params p;
  p.visit([&](const char* n, auto&, const char* doc) {
    names.emplace_back(n);
    CHECK(std::string(doc).size() > 5);
  });
  CHECK(names.size() == 21);
  CHECK(names[17] == "imu_wait");
  CHECK(names[16] == "imu_time");
  CHECK(p.filter.max_dead_reckoning_s == FuserParams{}.max_dead_reckoning_s);
  CHECK(p.filter.imu_position == Eigen::Vector3d(0.09, 0, 0));
  CHECK_NOTHROW(p.validate());
  p.imu_time = "gps";
  CHECK_THROWS_WITH_AS(p.validate(), doctest::Contains("imu_time must be device or host"), std::invalid_argument);
  p = {};
  p.imu_wait = -1;
  CHECK_THROWS_WITH_AS(p.validate(), doctest::Contains("imu_wait must be in [0, 1] s"), std::invalid_argument);
  p = {};
  p.filter.gravity = 0;
  CHECK_THROWS_WITH_AS(p.validate(), doctest::Contains("gravity must be > 0"), std::invalid_argument);
}
