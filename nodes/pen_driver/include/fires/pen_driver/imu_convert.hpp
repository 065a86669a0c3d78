// fires/pen_driver/imu_convert.hpp — raw sensor counts → SI units in the pen frame.
//
// Defaults are the smart pen's parts (docs/architecture.md §6): LIS3LV02DL 1024 LSB/g, L3G4200D 70 mdps/LSB,
// MAG3110 0.1 µT/LSB. Each sensor has an axis map "±a±b±c": sensor axis i reads sign_i × pen
// axis a_i (the same string the simulator takes), and a bias subtracted after scaling (SI).
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include <Eigen/Core>

namespace fires::pen_driver {

/// Signed axis permutation: sensor axis i = sign[i] × pen axis index[i].
struct AxisMap {
  std::array<int, 3> index{0, 1, 2};
  std::array<int, 3> sign{1, 1, 1};
  /// Parses "+x+y+z", "-y+x+z", ... Throws std::invalid_argument naming the text.
  static AxisMap parse(const std::string& text);
  Eigen::Vector3d sensor_to_pen(const Eigen::Vector3d& s) const {
    Eigen::Vector3d p;
    for (int i = 0; i < 3; ++i) p[index[static_cast<std::size_t>(i)]] = sign[static_cast<std::size_t>(i)] * s[i];
    return p;
  }
};

struct SensorScale {
  /// SI units per count.
  double scale = 1;
  AxisMap axes;
  /// Subtracted after scaling, SI, pen frame.
  Eigen::Vector3d bias = Eigen::Vector3d::Zero();
  Eigen::Vector3d to_pen(const std::array<std::int16_t, 3>& counts) const {
    const Eigen::Vector3d s(counts[0], counts[1], counts[2]);
    return axes.sensor_to_pen(s * scale) - bias;
  }
};

struct ImuScales {
  /// m/s² per count.
  SensorScale accel{9.80665 / 1024.0, {}, Eigen::Vector3d::Zero()};
  /// rad/s per count.
  SensorScale gyro{0.070 * 3.141592653589793 / 180.0, {}, Eigen::Vector3d::Zero()};
  /// T per count.
  SensorScale mag{1e-7, {}, Eigen::Vector3d::Zero()};
};

}  // namespace fires::pen_driver
