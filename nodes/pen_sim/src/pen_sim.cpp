#include "fires/pen_sim/pen_sim.hpp"

#include <stdexcept>

namespace fires::pen_sim {

SimConfig Params::config() const {
  SimConfig c;
  c.motion = motion;
  c.rate_hz = rate_hz;
  c.clock_ppm = clock_ppm;
  c.time_scale = time_scale;
  c.link = link;
  c.log_path = log;
  c.duration_s = duration;
  if (power_presses.size() % 2) throw std::invalid_argument("power_presses needs time,hold pairs");
  c.power_presses.clear();
  for (std::size_t k = 0; k + 1 < power_presses.size(); k += 2)
    c.power_presses.emplace_back(power_presses[k], power_presses[k + 1]);
  c.timing.init_s = init_time;
  c.timing.idle_timeout_s = idle_timeout;
  c.timing.long_press_s = long_press;
  c.faults.drop_rate = drop_rate;
  c.faults.bit_flip_rate = bit_flip_rate;
  c.faults.dup_rate = dup_rate;
  c.faults.bursts = bursts;
  if (burst_every < 4) throw std::invalid_argument("burst_every must be ≥ 4 packets");
  c.faults.burst_every = static_cast<std::uint64_t>(burst_every);
  c.faults.burst_min = burst_min;
  c.faults.burst_max = burst_max;
  c.faults.jitter_s = jitter;
  c.faults.seed = static_cast<std::uint64_t>(seed);
  c.imu.seed = c.faults.seed;
  c.disconnect_at = disconnect_at;
  c.reappear_after_s = reappear_after;
  c.baud_limit = baud_limit;
  c.imu.accel.noise_sd = accel_noise;
  c.imu.gyro.noise_sd = gyro_noise;
  c.imu.mag.noise_sd = mag_noise;
  c.imu.accel.bias = accel_bias;
  c.imu.gyro.bias = gyro_bias;
  c.imu.mag.bias = mag_bias;
  c.imu.accel.axes = firmware_sim::AxisMap::parse(accel_axes);
  c.imu.gyro.axes = firmware_sim::AxisMap::parse(gyro_axes);
  c.imu.mag.axes = firmware_sim::AxisMap::parse(mag_axes);
  c.imu.imu_position = imu_position;
  c.imu.gravity = gravity;
  c.imu.earth_field = earth_field;
  c.motion_origin_ns = motion_origin_ns;
  return c;
}

}  // namespace fires::pen_sim
