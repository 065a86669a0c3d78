// The simulated smart pen as a process: firmware state machine + IMU model + fault injection
// behind a pseudo-terminal, with a ground-truth log. Driven by an external event loop (the
// stand-alone poll loop of fires-pen-sim or a FIRES node): call service() at next_wake_ns()
// and on_readable() when the pty master is readable.
#pragma once

#include <cstdint>
#include <cstdio>
#include <deque>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "fires/firmware_sim/faults.hpp"
#include "fires/firmware_sim/firmware.hpp"
#include "fires/firmware_sim/imu_model.hpp"
#include "fires/motion/motion.hpp"
#include "fires/pen_sim/pty_port.hpp"

namespace fires::pen_sim {

struct SimConfig {
  std::string motion = "figure-eight";
  double rate_hz = 100;
  /// The pen's crystal error: packets come at rate_hz·(1 + ppm·1e-6).
  double clock_ppm = 0;
  /// Simulated seconds per wall second (everything: rate, timeouts, motion).
  double time_scale = 1;
  std::string link;
  std::string log_path;
  /// Simulated seconds until the simulator exits; 0 = until stopped.
  double duration_s = 0;
  /// Power-button presses: (time, hold) pairs, simulated seconds.
  std::vector<std::pair<double, double>> power_presses{{0.0, 0.2}};
  firmware_sim::FirmwareTiming timing;
  firmware_sim::FaultConfig faults;
  /// Simulated times at which the link drops (pty master closed); it reappears after reappear_after_s.
  std::vector<double> disconnect_at;
  double reappear_after_s = 1.0;
  /// Pace bytes at 230400 baud (23040 bytes/s) like the pen's UART.
  bool baud_limit = true;
  firmware_sim::ImuModelConfig imu;
  /// CLOCK_MONOTONIC ns of motion time 0 (0 = the graph's start epoch in node mode, else when the
  /// simulator starts). The synthetic cameras use the same epoch, so both see one motion.
  std::int64_t motion_origin_ns = 0;
};

/// One IMU packet's ground truth (also published as GroundTruth in node mode).
struct ImuRecord {
  std::uint64_t packet = 0;  // transmission index over all packets
  std::uint64_t n = 0;       // IMU sample number since power-on of the simulator
  std::uint8_t counter = 0;
  double t = 0;  // simulated time of the sample
  double motion_t = 0;
  std::int64_t sample_ns = 0;
  motion::PenState state;
  firmware_sim::ImuTruth truth;
  firmware_sim::ImuCounts counts;
  firmware_sim::PacketFate fate;
};

struct SimSummary {
  std::uint64_t imu_packets = 0, button_packets = 0, dropped = 0, damaged = 0, undetectable = 0, lost = 0;
  std::uint64_t bytes_written = 0, garbled_bytes = 0, discarded_packets = 0, commands = 0;
  int bursts = 0, links = 0, transitions = 0;
  std::string final_state;
};

class Simulator {
 public:
  struct Hooks {
    /// The pty master fd appeared / is about to be closed (node mode watches it).
    std::function<void(int fd)> fd_opened, fd_closed;
    std::function<void(const ImuRecord&)> imu_packet;
    /// One-line status messages (pty path, state changes, warnings).
    std::function<void(const std::string&)> info;
  };
  /// Throws std::invalid_argument for a bad configuration (unreadable motion, bad rates ...).
  Simulator(SimConfig cfg, Hooks hooks);
  ~Simulator();

  /// Starts the run at now_ns. motion_origin_ns: CLOCK_MONOTONIC of motion time 0 when the
  /// configuration leaves it 0 (node mode passes the graph's common start epoch); 0 = now.
  void start(std::int64_t now_ns, std::int64_t motion_origin_ns = 0);
  void service(std::int64_t now_ns);
  void on_readable(std::int64_t now_ns);
  std::int64_t next_wake_ns() const;
  bool finished() const { return finished_; }
  /// Ends the run: closes the link, writes the summary and moves the log into place.
  void finish(std::int64_t now_ns, const std::string& reason);
  int fd() const { return pty_.fd(); }
  const SimSummary& summary() const { return sum_; }
  std::string summary_json() const;

 private:
  double sim_t(std::int64_t ns) const { return static_cast<double>(ns - start_ns_) * 1e-9 * cfg_.time_scale; }
  std::int64_t wall(double t) const { return start_ns_ + static_cast<std::int64_t>(t / cfg_.time_scale * 1e9); }
  double motion_t(double t) const { return t + motion_offset_; }
  void log_line(const std::string& json);
  void transition(const firmware_sim::Transition& tr);
  void update_link(double t);
  void update_host(double t, std::int64_t now);
  /// Reads and executes every command byte the host has written (BT_START, BT_STOP).
  void read_commands(std::int64_t now);
  void emit_imu(double t);
  void emit_buttons(double t, std::uint8_t mask);
  void enqueue(std::uint64_t packet_index, std::vector<std::uint8_t> bytes, std::int64_t ready_ns);
  void transmit(std::int64_t now);
  void drop_queue(const std::string& reason);
  double next_button_change(double t) const;

  SimConfig cfg_;
  Hooks hooks_;
  motion::PenMotion motion_;
  firmware_sim::ImuModel imu_;
  firmware_sim::Firmware fw_;
  firmware_sim::FaultInjector faults_;
  PtyPort pty_;
  std::FILE* log_ = nullptr;
  std::string log_tmp_;

  std::int64_t start_ns_ = 0;
  double motion_offset_ = 0;
  double period_ = 0.01;  // simulated seconds between samples
  double next_sample_t_ = 0;
  std::uint64_t imu_n_ = 0, button_n_ = 0, packet_index_ = 0;
  std::uint8_t buttons_sent_ = 0;
  double buttons_checked_t_ = -1;
  std::vector<std::pair<double, bool>> power_events_;
  std::size_t power_next_ = 0;
  std::size_t disconnect_next_ = 0;
  bool fault_down_ = false;
  double fault_up_at_ = 0;
  bool host_ = false;
  bool settings_ok_ = true;
  std::int64_t settings_checked_ns_ = 0;
  std::string settings_text_;

  struct Pending {
    std::uint64_t packet;
    std::vector<std::uint8_t> bytes;
    std::size_t sent = 0;
    std::int64_t ready_ns;
  };
  std::deque<Pending> queue_;
  std::int64_t last_ready_ns_ = 0;
  double tokens_ = 64;
  std::int64_t tokens_ns_ = 0;
  std::int64_t last_now_ = 0;
  std::int64_t blocked_until_ = 0;
  bool saturated_warned_ = false;
  std::mt19937_64 garble_rng_;

  bool started_ = false, finished_ = false;
  SimSummary sum_;
};

}  // namespace fires::pen_sim
