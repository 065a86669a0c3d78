// IMU model physics: at rest the accelerometer reads 1 g along the true up direction (bias +
// noise), a pure rotation at ω reads ω on the gyroscope, the magnetometer reads the fixed field
// rotated into the pen, counts follow the parts' scales, saturate at their ranges, and the wire
// format is little-endian with an XOR checksum.
#include <doctest/doctest.h>

#include <cmath>

#include "fires/firmware_sim/imu_model.hpp"
#include "fires/firmware_sim/protocol.hpp"

using namespace fires::firmware_sim;
using namespace fires::motion;
using Eigen::Vector3d;

namespace {
constexpr double kDeg = 3.141592653589793 / 180.0;

Vector3d counts_to_si(const std::array<std::int16_t, 3>& c, double scale) { return Vector3d(c[0], c[1], c[2]) * scale; }

/// Mean of N measurements of a sensor at one state.
template <class F>
Vector3d mean_of(ImuModel& m, const PenState& s, F pick, double scale, int n = 4000) {
  Vector3d sum = Vector3d::Zero();
  const auto t = m.truth(s);
  for (int i = 0; i < n; ++i) sum += counts_to_si(pick(m.measure(t)), scale);
  return sum / n;
}
}  // namespace

TEST_CASE("protocol: IMU packet bytes are little-endian int16 with the XOR of bytes 0..20 last") {
  ImuCounts c;
  c.accel = {1, -2, 1024};
  c.gyro = {0x1234, -1, 0};
  c.mag = {100, -100, 32767};
  const Packet p = encode_imu_packet(0xFE, c);
  const Packet want = {0x20, 0x0A, 0xFE, 0x01, 0x00, 0xFE, 0xFF, 0x00, 0x04, 0x34, 0x12,
                       0xFF, 0xFF, 0x00, 0x00, 0x64, 0x00, 0x9C, 0xFF, 0xFF, 0x7F, 0x00};
  for (std::size_t i = 0; i < 21; ++i) CHECK(p[i] == want[i]);
  std::uint8_t x = 0;
  for (std::size_t i = 0; i < 21; ++i) x ^= want[i];
  CHECK(p[21] == x);
  const Packet b = encode_button_packet(7, 0x05);
  CHECK(b[0] == 0x20);
  CHECK(b[1] == 0x0B);
  CHECK(b[2] == 7);
  CHECK(b[3] == 5);
  CHECK(b[21] == (0x20 ^ 0x0B ^ 7 ^ 5));
}

TEST_CASE("at rest the accelerometer reads 1 g ± noise along the true up direction") {
  ImuModelConfig cfg;
  cfg.accel.bias = {0.03, -0.02, 0.01};
  ImuModel m(cfg);
  for (const Vector3d& axis :
       {Vector3d(0.2, -0.9, -0.4), Vector3d(1, 0, 0), Vector3d(0, 1, 0.3), Vector3d(-0.5, -0.5, 0.7)}) {
    for (double roll : {0.0, 1.0, -2.0}) {
      PenState s;
      s.orientation = pose_from_axis({0, 0, 0.5}, axis, roll).orientation;
      const Vector3d up_pen = s.orientation.conjugate() * Vector3d(0, -1, 0);
      const Vector3d mean = mean_of(
          m, s, [](const ImuCounts& c) { return c.accel; }, cfg.accel.scale);
      // The mean of N noisy samples sits within 5σ/√N (+ half a count of quantisation) of
      // 1 g·up + bias; a single sample within 5σ + 1 count.
      const double tol = 5 * cfg.accel.noise_sd / std::sqrt(4000.0) + 0.5 * cfg.accel.scale;
      CHECK((mean - (kStandardGravity * up_pen + cfg.accel.bias)).cwiseAbs().maxCoeff() < tol);
      CHECK((mean - cfg.accel.bias).norm() == doctest::Approx(kStandardGravity).epsilon(0.002));
      const auto one = counts_to_si(m.measure(m.truth(s)).accel, cfg.accel.scale);
      CHECK((one - (kStandardGravity * up_pen + cfg.accel.bias)).cwiseAbs().maxCoeff() <
            5 * cfg.accel.noise_sd + cfg.accel.scale);
    }
  }
}

TEST_CASE("a pure rotation at ω reads ω on the gyroscope; the sensor offset adds centripetal force") {
  ImuModelConfig cfg;
  cfg.gyro.bias.setZero();
  cfg.gravity.setZero();  // isolate the rotation
  ImuModel m(cfg);
  const Vector3d k = Vector3d(0.3, -1, 0.2).normalized();
  const double rate = 3.0;
  const auto motion = MotionBuilder(pose_from_axis({0, 0, 0.5}, {1, -1, 0}, 0.4)).spin(k, rate, 5.0).build();
  for (double t = 0.5; t < 4.5; t += 0.25) {
    const PenState s = motion.at(t);
    const Vector3d w_pen = s.orientation.conjugate() * (rate * k);
    const auto truth = m.truth(s);
    CHECK((truth.angular_rate - w_pen).norm() < 1e-6);
    // Centripetal specific force at the sensor: ω × (ω × r) in the pen frame.
    const Vector3d r = cfg.imu_position;
    CHECK((truth.specific_force - w_pen.cross(w_pen.cross(r))).norm() < 1e-4);
    const Vector3d mean = mean_of(
        m, s, [](const ImuCounts& c) { return c.gyro; }, cfg.gyro.scale, 2000);
    CHECK((mean - w_pen).cwiseAbs().maxCoeff() < 5 * cfg.gyro.noise_sd / std::sqrt(2000.0) + 0.5 * cfg.gyro.scale);
  }
}

TEST_CASE("the magnetometer reads the fixed earth field rotated into the pen frame") {
  ImuModelConfig cfg;
  cfg.mag.noise_sd = 0;
  cfg.mag.bias.setZero();
  ImuModel m(cfg);
  PenState s;
  s.orientation = pose_from_axis({0, 0, 0}, {0.3, 0.2, -1}, 0.7).orientation;
  const Vector3d want = s.orientation.conjugate() * cfg.earth_field;
  const auto c = m.measure(m.truth(s)).mag;
  CHECK((counts_to_si(c, 1e-7) - want).cwiseAbs().maxCoeff() <= 0.5e-7 + 1e-12);
}

TEST_CASE("counts use the parts' scales and saturate at their ranges; axis maps permute") {
  ImuModelConfig cfg;
  CHECK(cfg.accel.scale * 1024 == doctest::Approx(kStandardGravity));
  CHECK(cfg.gyro.scale == doctest::Approx(0.070 * kDeg));
  CHECK(ImuModel::quantise(cfg.accel, {kStandardGravity, -kStandardGravity, 0})[0] == 1024);
  CHECK(ImuModel::quantise(cfg.accel, {5 * kStandardGravity, -5 * kStandardGravity, 0})[0] == 2047);
  CHECK(ImuModel::quantise(cfg.accel, {5 * kStandardGravity, -5 * kStandardGravity, 0})[1] == -2048);
  CHECK(ImuModel::quantise(cfg.gyro, {100 * kDeg, 3000 * kDeg, -3000 * kDeg})[0] == 1429);  // 100 / 0.07
  CHECK(ImuModel::quantise(cfg.gyro, {100 * kDeg, 3000 * kDeg, -3000 * kDeg})[1] == 28571);
  CHECK(ImuModel::quantise(cfg.gyro, {100 * kDeg, 3000 * kDeg, -3000 * kDeg})[2] == -28571);
  CHECK(ImuModel::quantise(cfg.mag, {50e-6, 2e-3, 0})[0] == 500);
  CHECK(ImuModel::quantise(cfg.mag, {50e-6, 2e-3, 0})[1] == 10000);
  SensorSpec mapped = cfg.accel;
  mapped.axes = AxisMap::parse("-y+z+x");
  const auto q = ImuModel::quantise(mapped, {1 * cfg.accel.scale, 2 * cfg.accel.scale, 3 * cfg.accel.scale});
  CHECK(q == std::array<std::int16_t, 3>{-2, 3, 1});
  CHECK_THROWS_AS(AxisMap::parse("+x+x+z"), std::invalid_argument);
  CHECK_THROWS_AS(AxisMap::parse("x+y+z"), std::invalid_argument);
  // A spin faster than ±2000 dps saturates the gyroscope.
  ImuModelConfig fast;
  fast.gyro.noise_sd = 0;
  fast.gyro.bias.setZero();
  ImuModel m(fast);
  const auto motion = MotionBuilder(pose_from_axis({0, 0, 0}, {1, 0, 0}, 0)).spin({1, 0, 0}, 3000 * kDeg, 1.0).build();
  CHECK(m.measure(m.truth(motion.at(0.5))).gyro[0] == 28571);
}

TEST_CASE("noise has the configured standard deviation and is reproducible per seed") {
  ImuModelConfig cfg;
  cfg.accel.bias.setZero();
  cfg.gravity.setZero();
  cfg.accel.noise_sd = 0.1;
  ImuModel a(cfg), b(cfg);
  PenState s;
  double sum2 = 0;
  const int n = 5000;
  for (int i = 0; i < n; ++i) {
    const auto ca = a.measure(a.truth(s)), cb = b.measure(b.truth(s));
    CHECK(ca == cb);
    sum2 += counts_to_si(ca.accel, cfg.accel.scale).squaredNorm();
  }
  const double sd = std::sqrt(sum2 / (3 * n));
  CHECK(sd == doctest::Approx(std::sqrt(0.01 + cfg.accel.scale * cfg.accel.scale / 12)).epsilon(0.05));
}
