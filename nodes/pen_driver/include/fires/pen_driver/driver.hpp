// fires/pen_driver/driver.hpp — the pen driver stage (thesis App. B, §4.1.4): the link to the smart
// pen as a state machine on an injected clock, timers and file descriptor (Host), so it runs the
// same in the node and in unit tests without ZeroMQ.
//
// Connection: open the device (a tty, or a BlueZ RFCOMM socket that may need a pending connect),
// send '=' (BT_START, unless send_start is off), decode the byte stream (packet_parser.hpp) and
// hand on one ImuOut per IMU packet (counter tracking with wrap recovery, device clock, SI
// conversion, accelerometer pitch/roll) and the button events (buttons.hpp). A device missing at
// start is retried quietly for quiet_wait, with one warning per distinct problem until
// wait_for_device, then the stage stops with exit code 2. A lost device (end of stream, error,
// hang-up) gives a Disconnected event at once, a warning after loss_grace unless the stage is
// stopped meanwhile (the pen simulator stops with the graph), and reconnects with exponential
// backoff from reconnect_min to reconnect_max; after give_up_after without it, exit code 1.
// stop() sends ':' (BT_STOP) on a live link and closes it. Link statistics every stats_period.
//
// Params is the only home of the stage's defaults: the node declares its parameters from it.
//
//   struct MyHost : pen_driver::Host { ... };   // clock, timers, fd watching, device, outputs
//   pen_driver::Driver d(params, host);
//   d.start();  ...  d.stop();
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "fires/pen_driver/buttons.hpp"
#include "fires/pen_driver/counter_tracker.hpp"
#include "fires/pen_driver/device.hpp"
#include "fires/pen_driver/device_clock.hpp"
#include "fires/pen_driver/imu_convert.hpp"
#include "fires/pen_driver/packet_parser.hpp"

namespace fires::pen_driver {

struct Params {
  std::string device;
  std::string bdaddr;
  int channel = 1;
  double rate_hz = 100.0;
  double link_latency = 22 * 10 / 230400.0;
  double wait_for_device = 10.0;
  double quiet_wait = 2.0;
  double loss_grace = 0.5;
  double reconnect_min = 0.1;
  double reconnect_max = 2.0;
  double max_stall = 1.0;
  double give_up_after = 0.0;
  double accel_scale = 9.80665 / 1024.0;
  double gyro_scale = 0.070 * 3.141592653589793 / 180.0;
  double mag_scale = 1e-7;
  std::string accel_axes = "+x+y+z";
  std::string gyro_axes = "+x+y+z";
  std::string mag_axes = "+x+y+z";
  Eigen::Vector3d accel_bias = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();
  Eigen::Vector3d mag_bias = Eigen::Vector3d::Zero();
  std::vector<std::string> button_actions = kDefaultButtonActions;
  double long_press = 0.5;
  bool send_start = true;
  double stats_period = 1.0;

  /// Calls v(name, field, doc) for every parameter, in the order the node declares them.
  template <class V>
  void visit(V&& v) {
    v("device", device, "serial device of the pen, e.g. /dev/rfcomm0 or the simulator's --link");
    v("bdaddr", bdaddr, "connect directly over RFCOMM to this Bluetooth address instead (XX:XX:XX:XX:XX:XX)");
    v("channel", channel, "RFCOMM channel (with bdaddr)");
    v("rate_hz", rate_hz, "nominal packet rate (first guess of the device clock)");
    v("link_latency", link_latency,
      "minimum capture-to-receive latency subtracted by the device clock (s; 22 bytes at 230400 baud)");
    v("wait_for_device", wait_for_device, "at start, keep trying a missing device this long before failing (s)");
    v("quiet_wait", quiet_wait,
      "at start, retry a missing device this long without a warning (s; the simulator's link may not exist yet)");
    v("loss_grace", loss_grace,
      "report a lost device after this long, unless the node stops meanwhile (s; the simulator stops with the "
      "graph)");
    v("reconnect_min", reconnect_min, "first reconnect delay after a loss (s); doubles per failed attempt");
    v("reconnect_max", reconnect_max, "longest reconnect delay (s)");
    v("max_stall", max_stall,
      "longest delivery stall (s) not mistaken for 256+ lost packets when counting counter wraps");
    v("give_up_after", give_up_after, "exit when a lost device stays away this long (s; 0 = keep trying)");
    v("accel_scale", accel_scale, "m/s² per accelerometer count (LIS3LV02DL: 1024 LSB/g)");
    v("gyro_scale", gyro_scale, "rad/s per gyroscope count (L3G4200D at 2000 dps: 70 mdps/LSB)");
    v("mag_scale", mag_scale, "T per magnetometer count (MAG3110: 0.1 µT/LSB)");
    v("accel_axes", accel_axes, "accelerometer axes in the pen frame: sensor axis i = ±pen axis");
    v("gyro_axes", gyro_axes, "gyroscope axes in the pen frame");
    v("mag_axes", mag_axes, "magnetometer axes in the pen frame");
    v("accel_bias", accel_bias, "subtracted from the accelerometer, m/s² (pen frame)");
    v("gyro_bias", gyro_bias, "subtracted from the gyroscope, rad/s");
    v("mag_bias", mag_bias, "subtracted from the magnetometer, T");
    v("button_actions", button_actions,
      "mode buttons 0..3, each SHORT[/LONG[/DRAWING]] of: stroke, next_tool, prev_tool, tool:NAME, confirm, "
      "cancel_or_undo, undo, redo, mark_sharp, none (docs/interaction.md §3)");
    v("long_press", long_press, "a press held this long is a long press (s)");
    v("send_start", send_start, "send BT_START ('=') on every connect");
    v("stats_period", stats_period, "period of the link statistics (s)");
  }
  /// Throws std::invalid_argument naming the first bad value (both or neither of device and
  /// bdaddr, a malformed address, channel outside 1..30, a non-positive rate or scale, ...).
  void validate() const;
  /// The device as messages name it: the tty path or "pen BDADDR channel N".
  std::string what() const;
};

/// One IMU packet, converted (fields of fires.msgs.ImuSample).
struct ImuOut {
  std::uint8_t counter = 0;
  std::array<std::int16_t, 3> accel_raw{}, gyro_raw{}, mag_raw{};
  /// SI, pen frame: m/s², rad/s, T.
  Eigen::Vector3d accel = Eigen::Vector3d::Zero(), gyro = Eigen::Vector3d::Zero(), mag = Eigen::Vector3d::Zero();
  std::int64_t host_receive_ns = 0, device_ns = 0;
  /// Accelerometer tilt (α_a of eq. 4.19), rad.
  double pitch = 0, roll = 0;
  std::uint32_t lost_before = 0;
  std::uint64_t sample_index = 0;
  std::uint32_t session = 0;
};

/// One PenEvent (fields of fires.msgs.PenEvent).
struct EventOut {
  msgs::PenEventKind kind = msgs::PenEventKind::ButtonsChanged;
  std::uint8_t buttons = 0, changed = 0;
  msgs::Tool tool = msgs::Tool::Draw;
  /// The button packet's counter (0 for connection events and long presses, which a timer fires).
  std::uint8_t counter = 0;
  std::string text;
  std::int64_t host_receive_ns = 0;
  std::uint32_t session = 0;
  /// Connected after a loss: how long the link was away, s.
  double gap_s = 0;
};

/// Link health (fields of fires.msgs.PenLinkStats).
struct LinkStatsOut {
  std::string device;
  bool connected = false;
  std::uint32_t session = 0, reconnects = 0;
  std::uint64_t bytes = 0, imu_packets = 0, button_packets = 0, checksum_errors = 0, lost_packets = 0,
                lost_button_packets = 0, resyncs = 0, discarded_bytes = 0, duplicates = 0;
  double rate_hz = 0, device_rate_hz = 0, disconnected_s = 0, last_gap_s = 0;
  std::int64_t now_ns = 0;
};

enum class Severity { Debug, Info, Warning, Fatal };

/// What the driver needs from its surroundings: the node's event loop and outputs in
/// fires-pen-driver, a manual clock and a socket pair in the tests. Called on one thread.
class Host {
 public:
  virtual ~Host() = default;
  /// CLOCK_MONOTONIC ns.
  virtual std::int64_t now_ns() = 0;
  /// One-shot and periodic timers (returning an id for cancel).
  virtual int after(double delay_s, std::function<void()> cb) = 0;
  virtual int every(double period_s, std::function<void()> cb) = 0;
  virtual void cancel(int timer) = 0;
  /// Calls cb(revents) while fd is ready for `events` (POLLIN / POLLOUT), until unwatch.
  virtual void watch(int fd, short events, std::function<void(short)> cb) = 0;
  virtual void unwatch(int fd) = 0;
  /// Opens the device of the params (device.hpp: open_tty / open_rfcomm) and completes a pending
  /// connect ("" on success, else the reason).
  virtual DeviceOpen open_device() = 0;
  virtual std::string finish_connect(int fd) = 0;
  virtual void imu(const ImuOut& s) = 0;
  virtual void event(const EventOut& e) = 0;
  virtual void link_stats(const LinkStatsOut& s) = 0;
  /// With a code: a diagnostic (logged and published, e.g. "device_lost"); without: a log line.
  virtual void report(Severity s, const std::string& code, const std::string& text) = 0;
  /// Ends the run with this exit code (2: the device never came; 1: it did not come back).
  virtual void stop(int exit_code) = 0;
};

class Driver {
 public:
  /// Throws std::invalid_argument for bad params.
  Driver(const Params& p, Host& host);
  Driver(const Driver&) = delete;
  Driver& operator=(const Driver&) = delete;

  /// Tries the device and starts the statistics timer.
  void start();
  /// Sends BT_STOP on a live link, closes it, publishes the last statistics.
  void stop();

  bool connected() const { return connected_; }
  std::uint32_t session() const { return session_; }
  /// The statistics as they are now (what the timer publishes).
  LinkStatsOut stats(std::int64_t now);

 private:
  void attempt();
  void failed(const DeviceOpen& r);
  void on_connected(int fd);
  void close_device();
  void lost(const std::string& why);
  void on_readable(short revents);
  void handle_packets(std::int64_t now);
  void handle_imu(const Packet& p, std::int64_t now);
  void handle_button(const Packet& p, std::int64_t now);
  void button_events(const std::vector<ButtonEvent>& events, std::int64_t now, std::uint8_t counter);
  void schedule_long_press();
  void event(msgs::PenEventKind kind, std::uint8_t buttons, std::uint8_t changed, msgs::Tool tool,
             const std::string& text, std::int64_t now, double gap, std::uint8_t counter = 0);
  void publish_stats();

  Params p_;
  Host& host_;
  std::string what_;
  double period_s_;
  ImuScales scales_;
  ButtonMapper buttons_;
  PacketParser parser_;
  CounterTracker tracker_, button_tracker_;
  DeviceClock clock_;
  std::vector<Packet> packets_;

  int fd_ = -1;
  bool connected_ = false, ever_connected_ = false;
  int retry_timer_ = -1, loss_timer_ = -1, stats_timer_ = -1, long_press_timer_ = -1;
  std::string loss_why_;
  double backoff_ = 0;
  std::string last_error_;
  std::int64_t start_ns_ = 0, lost_ns_ = 0, last_rx_ns_ = 0, last_stats_ns_ = 0;
  std::uint32_t session_ = 0, reconnects_ = 0;
  double disconnected_s_ = 0, last_gap_s_ = 0;
  std::uint64_t imu_packets_ = 0, button_packets_ = 0, lost_packets_ = 0, lost_button_packets_ = 0,
                interval_packets_ = 0;
};

}  // namespace fires::pen_driver
