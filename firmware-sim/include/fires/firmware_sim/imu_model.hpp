// fires/firmware_sim/imu_model.hpp — the smart pen's inertial sensors (thesis App. B, docs/architecture.md §6).
//
// From the pen's kinematic state (fires/motion/motion.hpp) the model computes what ideal sensors
// at `imu_position` inside the pen measure, in the pen frame:
//   accelerometer  f = Rᵀ (a_imu − g)      specific force, gravity included (at rest: 1 g "up")
//   gyroscope      ω_b = Rᵀ ω              body angular rate
//   magnetometer   m = Rᵀ B                a fixed earth field B in the world frame
// then adds bias and white Gaussian noise, maps pen axes to sensor axes, quantises to the
// parts' counts and saturates at their ranges:
//   LIS3LV02DL accelerometer  1024 LSB/g, ±2 g      → counts −2048..2047
//   L3G4200D gyroscope        70 mdps/LSB, ±2000 dps → counts ±28571
//   MAG3110 magnetometer      0.1 µT/LSB, ±1000 µT  → counts ±10000
#pragma once

#include <array>
#include <cstdint>
#include <random>
#include <string>

#include <Eigen/Core>

#include "fires/motion/motion.hpp"
#include "fires/firmware_sim/protocol.hpp"

namespace fires::firmware_sim {

/// Signed axis permutation: sensor axis i reads sign[i] × pen axis index[i].
struct AxisMap {
  std::array<int, 3> index{0, 1, 2};
  std::array<int, 3> sign{1, 1, 1};
  /// Parses "+x+y+z", "-y+x+z", ...: three signed, distinct axes. Throws std::invalid_argument.
  static AxisMap parse(const std::string& text);
  Eigen::Vector3d pen_to_sensor(const Eigen::Vector3d& v) const {
    return {sign[0] * v[index[0]], sign[1] * v[index[1]], sign[2] * v[index[2]]};
  }
};

/// One three-axis sensor: SI value per count, count range, noise and bias (SI, pen axes).
struct SensorSpec {
  double scale = 1;
  std::int32_t min_count = -32768, max_count = 32767;
  /// Standard deviation of the white noise per axis, SI units.
  double noise_sd = 0;
  Eigen::Vector3d bias = Eigen::Vector3d::Zero();
  AxisMap axes;
};

struct ImuModelConfig {
  /// Gravity in the world frame, m/s² (camera frame: y points down).
  Eigen::Vector3d gravity{0, motion::kStandardGravity, 0};
  /// Earth magnetic field in the world frame, T (44 µT down, 20 µT along the view direction).
  Eigen::Vector3d earth_field{0, 44e-6, 20e-6};
  /// Sensor position in the pen frame, m.
  Eigen::Vector3d imu_position{0.09, 0, 0};
  SensorSpec accel{motion::kStandardGravity / 1024.0, -2048, 2047, 0.02, {0.02, -0.01, 0.015}, {}};
  SensorSpec gyro{0.070 * 3.141592653589793 / 180.0, -28571, 28571, 0.004, {0.01, -0.005, 0.008}, {}};
  SensorSpec mag{1e-7, -10000, 10000, 0.25e-6, {1.0e-6, -0.5e-6, 0.8e-6}, {}};
  std::uint64_t seed = 1;
};

/// What ideal sensors measure (pen frame, SI, before bias, noise and quantisation).
struct ImuTruth {
  Eigen::Vector3d specific_force = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_rate = Eigen::Vector3d::Zero();
  Eigen::Vector3d magnetic_field = Eigen::Vector3d::Zero();
};

class ImuModel {
 public:
  /// Throws std::invalid_argument for non-positive scales, empty count ranges or negative noise.
  explicit ImuModel(ImuModelConfig config);
  const ImuModelConfig& config() const { return cfg_; }
  /// Ideal measurements for a pen state.
  ImuTruth truth(const motion::PenState& s) const;
  /// Noisy, biased, quantised, saturated counts (draws from the model's seeded generator).
  ImuCounts measure(const ImuTruth& t);
  /// Counts of one sensor for a given SI value without noise (pen axes in, sensor axes out).
  static std::array<std::int16_t, 3> quantise(const SensorSpec& s, const Eigen::Vector3d& value_pen);

 private:
  std::array<std::int16_t, 3> sample(const SensorSpec& s, const Eigen::Vector3d& v);
  ImuModelConfig cfg_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace fires::firmware_sim
