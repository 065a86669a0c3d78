#include "fires/firmware_sim/imu_model.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace fires::firmware_sim {

AxisMap AxisMap::parse(const std::string& text) {
  AxisMap m;
  const auto bad = [&] {
    return std::invalid_argument("axis map '" + text + "' must be three signed distinct axes such as +x+y+z or -y+x+z");
  };
  if (text.size() != 6) throw bad();
  bool used[3] = {false, false, false};
  for (int i = 0; i < 3; ++i) {
    const char s = text[static_cast<std::size_t>(2 * i)], a = text[static_cast<std::size_t>(2 * i + 1)];
    if ((s != '+' && s != '-') || a < 'x' || a > 'z') throw bad();
    const int idx = a - 'x';
    if (used[idx]) throw bad();
    used[idx] = true;
    m.index[static_cast<std::size_t>(i)] = idx;
    m.sign[static_cast<std::size_t>(i)] = s == '+' ? 1 : -1;
  }
  return m;
}

ImuModel::ImuModel(ImuModelConfig config) : cfg_(std::move(config)), rng_(cfg_.seed) {
  for (const auto* s : {&cfg_.accel, &cfg_.gyro, &cfg_.mag}) {
    if (!(s->scale > 0) || !std::isfinite(s->scale))
      throw std::invalid_argument("imu model: sensor scales must be > 0");
    if (s->min_count >= s->max_count || s->min_count < -32768 || s->max_count > 32767)
      throw std::invalid_argument("imu model: sensor count ranges must be non-empty int16 ranges");
    if (!(s->noise_sd >= 0)) throw std::invalid_argument("imu model: noise must be ≥ 0");
    if (!s->bias.allFinite()) throw std::invalid_argument("imu model: non-finite bias");
  }
  if (!cfg_.gravity.allFinite() || !cfg_.earth_field.allFinite() || !cfg_.imu_position.allFinite())
    throw std::invalid_argument("imu model: non-finite gravity, field or sensor position");
}

ImuTruth ImuModel::truth(const motion::PenState& s) const {
  const Eigen::Quaterniond to_pen = s.orientation.conjugate();
  ImuTruth t;
  t.specific_force = to_pen * (s.point_acceleration(cfg_.imu_position) - cfg_.gravity);
  t.angular_rate = to_pen * s.angular_velocity;
  t.magnetic_field = to_pen * cfg_.earth_field;
  return t;
}

std::array<std::int16_t, 3> ImuModel::quantise(const SensorSpec& s, const Eigen::Vector3d& value_pen) {
  const Eigen::Vector3d v = s.axes.pen_to_sensor(value_pen);
  std::array<std::int16_t, 3> out{};
  for (int i = 0; i < 3; ++i) {
    const double c =
        std::clamp(std::nearbyint(v[i] / s.scale), static_cast<double>(s.min_count), static_cast<double>(s.max_count));
    out[static_cast<std::size_t>(i)] = static_cast<std::int16_t>(c);
  }
  return out;
}

std::array<std::int16_t, 3> ImuModel::sample(const SensorSpec& s, const Eigen::Vector3d& v) {
  Eigen::Vector3d x = v + s.bias;
  for (int i = 0; i < 3; ++i) x[i] += s.noise_sd * normal_(rng_);
  return quantise(s, x);
}

ImuCounts ImuModel::measure(const ImuTruth& t) {
  ImuCounts c;
  c.accel = sample(cfg_.accel, t.specific_force);
  c.gyro = sample(cfg_.gyro, t.angular_rate);
  c.mag = sample(cfg_.mag, t.magnetic_field);
  return c;
}

}  // namespace fires::firmware_sim
