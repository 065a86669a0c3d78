// The pen simulator's params: Params{} gives the simulator's own defaults, every field reaches
// the SimConfig, and bad values fail with one sentence; its ground truth carries the pen state.
#include <doctest/doctest.h>

#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "fires/pen_sim/messages.hpp"
#include "fires/pen_sim/pen_sim.hpp"

using namespace fires::pen_sim;

TEST_CASE("pen simulator params: defaults, conversion, errors") {
  std::vector<std::string> names;
  Params defaults;
  defaults.visit([&](const char* n, auto&, const char* doc) {
    names.emplace_back(n);
    CHECK(std::string(doc).size() > 5);
  });
  CHECK(names.size() == 36);
  const SimConfig d;
  const SimConfig c = defaults.config();
  CHECK(c.motion == d.motion);
  CHECK(c.rate_hz == d.rate_hz);
  CHECK(c.power_presses == d.power_presses);
  CHECK(c.timing.idle_timeout_s == d.timing.idle_timeout_s);
  CHECK(c.faults.burst_every == d.faults.burst_every);
  CHECK(c.imu.seed == d.imu.seed);
  CHECK(c.imu.gyro.bias == d.imu.gyro.bias);
  CHECK(c.imu.accel.axes.index == d.imu.accel.axes.index);

  Params p = defaults;
  p.seed = 9;
  p.power_presses = {0.5, 0.2, 3.0, 6.0};
  p.accel_axes = "-y+x+z";
  p.disconnect_at = {2.0};
  const SimConfig q = p.config();
  CHECK(q.faults.seed == 9);
  CHECK(q.imu.seed == 9);  // one seed for the faults and the sensor noise
  REQUIRE(q.power_presses.size() == 2);
  CHECK(q.power_presses[1] == std::pair<double, double>{3.0, 6.0});
  CHECK(q.imu.accel.axes.sign[0] == -1);
  CHECK(q.disconnect_at == std::vector<double>{2.0});

  p = defaults;
  p.power_presses = {1.0};
  CHECK_THROWS_WITH_AS(p.config(), doctest::Contains("time,hold pairs"), std::invalid_argument);
  p = defaults;
  p.burst_every = 3;
  CHECK_THROWS_WITH_AS(p.config(), doctest::Contains("burst_every must be ≥ 4"), std::invalid_argument);
  p = defaults;
  p.gyro_axes = "+x+x+z";
  CHECK_THROWS_AS(p.config(), std::invalid_argument);
}

TEST_CASE("pen simulator ground truth: the pen state of one IMU sample as a GroundTruth message") {
  ImuRecord r;
  r.n = 42;
  r.sample_ns = 1'234'567'890;
  r.state.tip = {0.1, -0.2, 0.5};
  r.state.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  r.state.velocity = {1, 2, 3};
  r.state.angular_velocity = {0, 0, 0.5};
  r.state.buttons = 1;
  const auto g = ground_truth(r);
  CHECK(g.camera_id == "imu");
  CHECK(g.time_ns == 1'234'567'890);
  CHECK(g.frame_index == 42);
  REQUIRE(g.tip);
  CHECK(g.tip->y() == -0.2);
  REQUIRE(g.orientation);
  CHECK(g.orientation->w() == doctest::Approx(std::cos(0.15)));
  CHECK(g.orientation->z() == doctest::Approx(std::sin(0.15)));
  CHECK(g.velocity->z() == 3);
  CHECK(g.angular_velocity->z() == 0.5);
  CHECK(g.leds.size() == r.state.leds().size());
  CHECK(g.drawing);
  r.state.buttons = 2;
  CHECK_FALSE(ground_truth(r).drawing);
}
