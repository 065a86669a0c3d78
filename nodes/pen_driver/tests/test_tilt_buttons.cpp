// Pitch/roll from the accelerometer (eq. 4.19, α_a) agree with the true pose through the whole
// chain: motion model → IMU model counts → driver scaling/axis maps → tilt. (The buttons:
// test_buttons.cpp.)
#include <doctest/doctest.h>

#include <cmath>

#include "fires/firmware_sim/imu_model.hpp"
#include "fires/pen_driver/imu_convert.hpp"
#include "fires/pen_driver/tilt.hpp"

using namespace fires::pen_driver;
using Eigen::Vector3d;
namespace sim = fires::firmware_sim;

namespace {
double angle_diff(double a, double b) { return std::remainder(a - b, 2 * 3.141592653589793); }
}  // namespace

TEST_CASE("pitch/roll from accelerometer counts match the true pose (static poses, noisy sensor)") {
  sim::ImuModelConfig cfg;
  cfg.accel.axes = sim::AxisMap::parse("+y-x+z");  // a rotated mounting, undone by the driver
  cfg.accel.bias.setZero();
  sim::ImuModel model(cfg);
  ImuScales scales;
  scales.accel.axes = AxisMap::parse("+y-x+z");
  for (double pitch_deg : {-60.0, -20.0, 0.0, 35.0, 70.0}) {
    for (double roll_deg : {-150.0, -45.0, 0.0, 30.0, 120.0}) {
      const double p = pitch_deg * 3.141592653589793 / 180, r = roll_deg * 3.141592653589793 / 180;
      // An axis with elevation p above the horizontal (world up = −y) and some heading.
      const Vector3d axis(std::cos(p) * 0.6, -std::sin(p), std::cos(p) * 0.8);
      fires::motion::PenState s;
      s.orientation = fires::motion::pose_from_axis({0, 0, 0.5}, axis, r).orientation;
      const auto truth = pitch_roll_from_orientation(s.orientation, Vector3d(0, -1, 0));
      CHECK(truth.pitch == doctest::Approx(p).epsilon(1e-9));
      if (std::abs(pitch_deg) < 89) CHECK(std::abs(angle_diff(truth.roll, r)) < 1e-9);
      // Average 50 packets (0.5 s at 100 Hz), as the fuser's measurement noise would.
      Vector3d f = Vector3d::Zero();
      for (int i = 0; i < 50; ++i) {
        sim::ImuCounts c = model.measure(model.truth(s));
        f += scales.accel.to_pen(c.accel);
      }
      const auto est = pitch_roll_from_accel(f / 50);
      CAPTURE(pitch_deg);
      CAPTURE(roll_deg);
      CHECK(std::abs(est.pitch - p) < 0.005);
      CHECK(std::abs(angle_diff(est.roll, r)) < 0.005 / std::max(0.2, std::cos(p)));
      const auto one = pitch_roll_from_accel(scales.accel.to_pen(model.measure(model.truth(s)).accel));
      CHECK(std::abs(one.pitch - p) < 0.02);  // a single packet: noise 2 mg, 1 mg counts
    }
  }
  CHECK(std::isnan(pitch_roll_from_accel(Vector3d::Zero()).pitch));
}

TEST_CASE("axis maps and scales: counts → SI in the pen frame") {
  ImuScales s;
  CHECK(s.accel.to_pen({1024, 0, -1024}).x() == doctest::Approx(9.80665));
  CHECK(s.gyro.to_pen({1000, 0, 0}).x() == doctest::Approx(70.0 * 3.141592653589793 / 180));
  CHECK(s.mag.to_pen({500, 0, 0}).x() == doctest::Approx(50e-6));
  SensorScale m{1.0, AxisMap::parse("-z+x+y"), Vector3d(0.5, 0, 0)};
  const Vector3d p = m.to_pen({1, 2, 3});  // sensor x = −pen z, y = pen x, z = pen y
  CHECK(p.isApprox(Vector3d(2 - 0.5, 3, -1)));
  CHECK_THROWS_WITH_AS(AxisMap::parse("+x+y"), doctest::Contains("must be three signed distinct axes"),
                       std::invalid_argument);
}
