// fires/pen_sim/pen_sim.hpp — the pen simulator's parameters: every option of fires-pen-sim, the
// same as command-line flags (stand-alone) and as node params (in a graph). Their defaults are the
// simulator's own (SimConfig and the firmware simulation's FirmwareTiming, FaultConfig and
// ImuModelConfig); config() turns them into the SimConfig the Simulator runs with.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "fires/pen_sim/simulator.hpp"

namespace fires::pen_sim {

/// What fires-pen-sim is (its --help).
inline constexpr const char* kAbout =
    "Emulates the smart pen's firmware (thesis App. B) on a pseudo-terminal: 22-byte IMU packets at 100 Hz from a\n"
    "scripted motion, button packets, the off/init/idle/streaming state machine, fault injection, and a ground-truth\n"
    "log of every packet. Connect with the pen driver (fires-pen-driver, param device = the printed pty or --link).\n"
    "Also runs as a graph node: fires-pen-sim --graph G.yaml --id ID (the options below are its params).";

struct Params {
  static const SimConfig& defaults() {
    static const SimConfig d;
    return d;
  }
  static std::vector<double> pairs(const std::vector<std::pair<double, double>>& v) {
    std::vector<double> out;
    for (const auto& [a, b] : v) out.insert(out.end(), {a, b});
    return out;
  }

  std::string motion = defaults().motion;
  double rate_hz = defaults().rate_hz;
  double clock_ppm = defaults().clock_ppm;
  double time_scale = defaults().time_scale;
  std::string link = defaults().link;
  std::string log = defaults().log_path;
  double duration = defaults().duration_s;
  std::vector<double> power_presses = pairs(defaults().power_presses);
  double init_time = defaults().timing.init_s;
  double idle_timeout = defaults().timing.idle_timeout_s;
  double long_press = defaults().timing.long_press_s;
  double drop_rate = defaults().faults.drop_rate;
  double bit_flip_rate = defaults().faults.bit_flip_rate;
  double dup_rate = defaults().faults.dup_rate;
  int bursts = defaults().faults.bursts;
  std::int64_t burst_every = static_cast<std::int64_t>(defaults().faults.burst_every);
  int burst_min = defaults().faults.burst_min;
  int burst_max = defaults().faults.burst_max;
  double jitter = defaults().faults.jitter_s;
  std::int64_t seed = static_cast<std::int64_t>(defaults().faults.seed);
  std::vector<double> disconnect_at = defaults().disconnect_at;
  double reappear_after = defaults().reappear_after_s;
  bool baud_limit = defaults().baud_limit;
  double accel_noise = defaults().imu.accel.noise_sd;
  double gyro_noise = defaults().imu.gyro.noise_sd;
  double mag_noise = defaults().imu.mag.noise_sd;
  Eigen::Vector3d accel_bias = defaults().imu.accel.bias;
  Eigen::Vector3d gyro_bias = defaults().imu.gyro.bias;
  Eigen::Vector3d mag_bias = defaults().imu.mag.bias;
  std::string accel_axes = "+x+y+z";
  std::string gyro_axes = "+x+y+z";
  std::string mag_axes = "+x+y+z";
  Eigen::Vector3d imu_position = defaults().imu.imu_position;
  Eigen::Vector3d gravity = defaults().imu.gravity;
  Eigen::Vector3d earth_field = defaults().imu.earth_field;
  std::int64_t motion_origin_ns = defaults().motion_origin_ns;

  /// Calls v(name, field, doc) for every parameter (the flag is --name with '_' → '-').
  template <class V>
  void visit(V&& v) {
    v("motion", motion,
      "built-in motion (static, line, circle, figure-eight, strokes, spin, tour) or a .yaml/.csv trajectory");
    v("rate_hz", rate_hz, "IMU packets per simulated second");
    v("clock_ppm", clock_ppm, "crystal error of the pen's clock, ppm");
    v("time_scale", time_scale,
      "simulated seconds per wall second (accelerates everything: rate, UART, timeouts, motion)");
    v("link", link, "create this symlink to the pty slave (re-pointed when the link reappears)");
    v("log", log, "ground-truth log (JSON lines; written to a temp file and renamed at exit)");
    v("duration", duration, "simulated seconds until exit (0 = until stopped)");
    v("power_presses", power_presses,
      "power-button presses as time,hold pairs (simulated s); [] = start off and stay off");
    v("init_time", init_time, "initialisation time after power-on (green LED blinking fast), s");
    v("idle_timeout", idle_timeout, "idle time-out (thesis: 2 minutes), s — shorten for tests");
    v("long_press", long_press, "hold time of the power button that switches the pen off, s");
    v("drop_rate", drop_rate, "probability that a packet is lost");
    v("bit_flip_rate", bit_flip_rate, "probability that a transmitted bit flips");
    v("dup_rate", dup_rate, "probability that a transmitted byte is sent twice");
    v("bursts", bursts, "number of garbage bursts");
    v("burst_every", burst_every, "packets between bursts (burst k hits packet ≈ k·every)");
    v("burst_min", burst_min, "shortest burst, bytes");
    v("burst_max", burst_max, "longest burst, bytes");
    v("jitter", jitter, "each packet leaves up to this late (uniform, simulated s; order kept)");
    v("seed", seed, "seed of the faults and the sensor noise");
    v("disconnect_at", disconnect_at, "simulated times at which the link drops (pty master closed)");
    v("reappear_after", reappear_after, "seconds until a dropped link reappears (a new pty)");
    v("baud_limit", baud_limit, "pace the output at 230400 baud (in simulated time) like the pen's UART");
    v("accel_noise", accel_noise, "accelerometer noise, m/s² (1σ per axis)");
    v("gyro_noise", gyro_noise, "gyroscope noise, rad/s");
    v("mag_noise", mag_noise, "magnetometer noise, T");
    v("accel_bias", accel_bias, "accelerometer bias x,y,z, m/s² (pen axes)");
    v("gyro_bias", gyro_bias, "gyroscope bias x,y,z, rad/s");
    v("mag_bias", mag_bias, "magnetometer (hard-iron) bias x,y,z, T");
    v("accel_axes", accel_axes, "accelerometer axes in pen axes (sensor i = ±pen a_i)");
    v("gyro_axes", gyro_axes, "gyroscope axes");
    v("mag_axes", mag_axes, "magnetometer axes");
    v("imu_position", imu_position, "sensor position in the pen frame x,y,z, m");
    v("gravity", gravity, "gravity in the world (left camera) frame, m/s²");
    v("earth_field", earth_field, "earth magnetic field in the world frame, T");
    v("motion_origin_ns", motion_origin_ns,
      "CLOCK_MONOTONIC ns of motion time 0 (0 = the graph start epoch as a node, the start stand-alone)");
  }
  /// The simulator's configuration. Throws std::invalid_argument naming the first bad value
  /// (power_presses not in pairs, burst_every < 4, malformed axes); the Simulator checks the rest.
  SimConfig config() const;
  void validate() const { config(); }
};

}  // namespace fires::pen_sim
