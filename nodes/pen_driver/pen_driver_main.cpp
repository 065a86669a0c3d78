// fires-pen-driver: the smart pen's host driver (thesis App. B, §4.1.4). Opens the pen's serial
// tty or a BlueZ RFCOMM socket, sends '=' (BT_START) on connect and ':' (BT_STOP) on a clean
// stop, decodes the byte stream and publishes ImuSample, PenEvent and PenLinkStats. Reconnects
// with backoff when the device disappears. The algorithms live in lib/ (no I/O); this file wires
// them to the device and the runtime.
#include <poll.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>

#include "fires/graph_file/run_node.hpp"
#include "fires/pen_driver/buttons.hpp"
#include "fires/pen_driver/counter_tracker.hpp"
#include "fires/pen_driver/device.hpp"
#include "fires/pen_driver/device_clock.hpp"
#include "fires/pen_driver/imu_convert.hpp"
#include "fires/pen_driver/packet_parser.hpp"
#include "fires/pen_driver/tilt.hpp"
#include "fires/runtime/clock.hpp"
#include "fires/runtime/clock.hpp"
#include "fires/runtime/node.hpp"
#include "fires/runtime/node.hpp"

using namespace fires;
using namespace fires::runtime;
using namespace fires::pen_driver;

static_assert(static_cast<int>(Tool::Align) == static_cast<int>(msgs::Tool::Align), "lib Tool mirrors msgs::Tool");

namespace {

Eigen::Vector3d vec3(const std::vector<double>& v, const char* name) {
  if (v.size() != 3) throw std::invalid_argument(std::string(name) + " needs three numbers [x, y, z]");
  return {v[0], v[1], v[2]};
}

/// The driver's state; every method runs on the node's event-loop thread.
class Driver {
 public:
  explicit Driver(Node& node) : node_(node) {
    device_ = node.param<std::string>("device");
    bdaddr_ = node.param<std::string>("bdaddr");
    channel_ = node.param<int>("channel");
    if (device_.empty() == bdaddr_.empty())
      throw std::invalid_argument(
          "set exactly one of device (a tty such as /dev/rfcomm0) or bdaddr (XX:XX:XX:XX:XX:XX)");
    if (!bdaddr_.empty() && !valid_bdaddr(bdaddr_))
      throw std::invalid_argument("bdaddr '" + bdaddr_ + "' is not a Bluetooth address (want XX:XX:XX:XX:XX:XX)");
    if (!bdaddr_.empty() && (channel_ < 1 || channel_ > 30)) throw std::invalid_argument("channel must be 1..30");
    what_ = device_.empty() ? "pen " + bdaddr_ + " channel " + std::to_string(channel_) : device_;
    const double rate = node.param<double>("rate_hz");
    if (!(rate > 0)) throw std::invalid_argument("rate_hz must be > 0");
    period_s_ = 1.0 / rate;
    DeviceClock::Options co;
    co.nominal_rate_hz = rate;
    co.link_latency_s = node.param<double>("link_latency");
    if (!(co.link_latency_s >= 0)) throw std::invalid_argument("link_latency must be ≥ 0 s");
    clock_ = DeviceClock(co);
    wait_s_ = node.param<double>("wait_for_device");
    quiet_s_ = node.param<double>("quiet_wait");
    loss_grace_s_ = node.param<double>("loss_grace");
    if (!(quiet_s_ >= 0) || !(loss_grace_s_ >= 0))
      throw std::invalid_argument("quiet_wait and loss_grace must be ≥ 0 s");
    backoff_min_ = node.param<double>("reconnect_min");
    backoff_max_ = node.param<double>("reconnect_max");
    give_up_s_ = node.param<double>("give_up_after");
    max_stall_s_ = node.param<double>("max_stall");
    if (!(max_stall_s_ >= 0)) throw std::invalid_argument("max_stall must be ≥ 0 s");
    if (!(wait_s_ >= 0) || !(backoff_min_ > 0) || !(backoff_max_ >= backoff_min_) || !(give_up_s_ >= 0))
      throw std::invalid_argument("need wait_for_device ≥ 0, 0 < reconnect_min ≤ reconnect_max, give_up_after ≥ 0");
    scales_.accel.scale = node.param<double>("accel_scale");
    scales_.gyro.scale = node.param<double>("gyro_scale");
    scales_.mag.scale = node.param<double>("mag_scale");
    if (!(scales_.accel.scale > 0 && scales_.gyro.scale > 0 && scales_.mag.scale > 0))
      throw std::invalid_argument("accel_scale, gyro_scale and mag_scale must be > 0");
    scales_.accel.axes = AxisMap::parse(node.param<std::string>("accel_axes"));
    scales_.gyro.axes = AxisMap::parse(node.param<std::string>("gyro_axes"));
    scales_.mag.axes = AxisMap::parse(node.param<std::string>("mag_axes"));
    scales_.accel.bias = vec3(node.param<std::vector<double>>("accel_bias"), "accel_bias");
    scales_.gyro.bias = vec3(node.param<std::vector<double>>("gyro_bias"), "gyro_bias");
    scales_.mag.bias = vec3(node.param<std::vector<double>>("mag_bias"), "mag_bias");
    buttons_ = ButtonMapper(node.param<std::vector<std::string>>("button_actions"));
    send_start_ = node.param<bool>("send_start");
    stats_period_ = node.param<double>("stats_period");
    if (!(stats_period_ > 0)) throw std::invalid_argument("stats_period must be > 0 s");
    imu_ = node.output<msgs::ImuSample>("imu");
    events_ = node.output<msgs::PenEvent>("events");
    link_ = node.output<msgs::PenLinkStats>("link");
    packets_.reserve(512);
  }

  void start() {
    start_ns_ = now_ns();
    attempt();
    node_.every(stats_period_, [this] { publish_stats(); });
  }

  void stop() {
    if (loss_timer_ >= 0) {
      // The link went away just before the stop: the pen simulator (or the pen) stopped with the
      // graph and closed its end first. Part of the shutdown, not a fault.
      node_.cancel(loss_timer_);
      loss_timer_ = -1;
      node_.log().info("{} closed while stopping ({})", what_, loss_why_);
    }
    if (fd_ >= 0 && connected_) {
      // Clean shutdown: tell the pen to stop streaming (BT_STOP) before letting go.
      const unsigned char stop = ':';
      if (::write(fd_, &stop, 1) == 1 && !device_.empty()) tcdrain_quick();
      node_.log().info("sent BT_STOP to {}", what_);
    }
    close_device();
    publish_stats();
  }

 private:
  // ---- connection management ---------------------------------------------------------------
  void attempt() {
    retry_timer_ = -1;
    DeviceOpen r = device_.empty() ? open_rfcomm(bdaddr_, channel_) : open_tty(device_);
    if (r.status == DeviceOpen::Status::Ok) {
      on_connected(r.fd);
    } else if (r.status == DeviceOpen::Status::Pending) {
      fd_ = r.fd;
      node_.watch_fd(fd_, POLLOUT, [this](short) {
        const std::string err = finish_connect(fd_, what_);
        node_.unwatch_fd(fd_);
        if (err.empty()) {
          const int fd = fd_;
          fd_ = -1;
          on_connected(fd);
        } else {
          ::close(fd_);
          fd_ = -1;
          failed({DeviceOpen::Status::Missing, -1, err});
        }
      });
    } else {
      failed(r);
    }
  }

  void failed(const DeviceOpen& r) {
    const double since_start = ns_to_s(now_ns() - start_ns_);
    const double since_loss = ns_to_s(now_ns() - lost_ns_);
    if (!ever_connected_ && (r.status == DeviceOpen::Status::Fatal || since_start >= wait_s_)) {
      const std::string msg = r.status == DeviceOpen::Status::Fatal || wait_s_ == 0
                                  ? r.error
                                  : r.error + " — gave up after waiting " + format_seconds(wait_s_);
      node_.diagnostic(msgs::Severity::Fatal, "device_unavailable", msg, what_);  // logs the one line too
      node_.stop(2);
      return;
    }
    if (ever_connected_ && give_up_s_ > 0 && since_loss >= give_up_s_) {
      const std::string msg = what_ + " did not come back within " + format_seconds(give_up_s_) + ": " + r.error;
      node_.diagnostic(msgs::Severity::Fatal, "device_lost", msg, what_);
      node_.stop(1);
      return;
    }
    // Quiet retries: at start, a device that appears within quiet_wait (the simulator's pty link
    // is created a moment after the driver starts); after a loss, within loss_grace (its warning
    // is still pending and says it).
    const bool quiet = ever_connected_ ? loss_timer_ >= 0 : since_start < quiet_s_;
    if (quiet) {
      node_.log().debug("{}; retrying", r.error);
    } else if (r.error != last_error_) {  // one line per distinct problem, not per retry
      last_error_ = r.error;
      node_.diagnostic(msgs::Severity::Warning, "device_retry", r.error + "; retrying", what_);
    }
    backoff_ = backoff_ <= 0 ? backoff_min_ : std::min(backoff_ * 2, backoff_max_);
    retry_timer_ = node_.after(backoff_, [this] { attempt(); });
  }

  void on_connected(int fd) {
    fd_ = fd;
    connected_ = true;
    backoff_ = 0;
    last_error_.clear();
    ++session_;
    const std::int64_t now = now_ns();
    double gap = 0;
    if (ever_connected_) {
      ++reconnects_;
      gap = ns_to_s(now - lost_ns_);
      last_gap_s_ = gap;
      disconnected_s_ += gap;
    }
    ever_connected_ = true;
    tracker_.reset();
    button_tracker_.reset();
    clock_.reset();
    buttons_.reset_buttons();
    last_rx_ns_ = 0;
    node_.watch_fd(fd_, POLLIN, [this](short revents) { on_readable(revents); });
    if (send_start_) {
      const unsigned char start = '=';
      if (::write(fd_, &start, 1) != 1)
        node_.log().warn("could not send BT_START to {}: {}", what_, std::strerror(errno));
    }
    node_.log().info("connected to {} (session {}{}){}", what_, session_,
                     reconnects_ ? ", after " + format_seconds(gap) + " without it" : std::string(),
                     send_start_ ? ", sent BT_START" : "");
    publish_event(msgs::PenEventKind::Connected, 0, 0, 0,
                  reconnects_ ? "reconnected to " + what_ : "connected to " + what_, now, gap);
  }

  void close_device() {
    if (retry_timer_ >= 0) {
      node_.cancel(retry_timer_);
      retry_timer_ = -1;
    }
    if (fd_ >= 0) {
      node_.unwatch_fd(fd_);
      ::close(fd_);
      fd_ = -1;
    }
    connected_ = false;
  }

  void lost(const std::string& why) {
    const std::int64_t now = now_ns();
    packets_.clear();
    parser_.flush(packets_);
    handle_packets(now);
    close_device();
    lost_ns_ = now;
    // The warning waits loss_grace: when the node is stopped meanwhile, the other end stopped
    // with the graph (stop() says so at info level).
    loss_why_ = why;
    if (loss_timer_ >= 0) node_.cancel(loss_timer_);
    loss_timer_ = node_.after(loss_grace_s_, [this] {
      loss_timer_ = -1;
      node_.diagnostic(msgs::Severity::Warning, "device_lost", "lost " + what_ + " (" + loss_why_ + "); reconnecting",
                       what_);
    });
    publish_event(msgs::PenEventKind::Disconnected, 0, 0, 0, "lost " + what_ + " (" + why + ")", now, 0);
    backoff_ = 0;
    retry_timer_ = node_.after(backoff_min_, [this] { attempt(); });
  }

  void tcdrain_quick() {
    // The byte is in the kernel's buffer already; give the line a moment without blocking long.
    pollfd p{fd_, POLLOUT, 0};
    ::poll(&p, 1, 20);
  }

  // ---- data --------------------------------------------------------------------------------
  void on_readable(short revents) {
    std::uint8_t buf[4096];
    for (;;) {
      const ssize_t r = ::read(fd_, buf, sizeof buf);
      if (r > 0) {
        const std::int64_t now = now_ns();
        packets_.clear();
        parser_.feed(buf, static_cast<std::size_t>(r), packets_);
        handle_packets(now);
        if (static_cast<std::size_t>(r) < sizeof buf) break;
        continue;
      }
      if (r == 0) {
        lost("end of stream");
        return;
      }
      if (errno == EAGAIN || errno == EWOULDBLOCK) break;
      if (errno == EINTR) continue;
      lost(std::strerror(errno));
      return;
    }
    if (revents & (POLLHUP | POLLERR | POLLNVAL)) lost("hang-up");
  }

  void handle_packets(std::int64_t now) {
    for (const Packet& p : packets_) {
      if (p.kind == PacketKind::Imu)
        handle_imu(p, now);
      else
        handle_button(p, now);
    }
  }

  void handle_imu(const Packet& p, std::int64_t now) {
    // Time since the previous packet restores whole counter wraps (≥ 256 lost), after allowing
    // for a radio stall of up to max_stall seconds that delays a packet without losing any.
    const double elapsed_s = last_rx_ns_ ? ns_to_s(now - last_rx_ns_) : 0;
    const double period = clock_.converged() ? clock_.period_s() : period_s_;  // settled estimate, else nominal
    const double hint = elapsed_s > max_stall_s_ ? (elapsed_s - max_stall_s_) / period : NAN;
    const auto step = tracker_.next(p.counter, hint);
    if (step.duplicate) return;
    last_rx_ns_ = now;
    lost_packets_ += step.lost;
    ++imu_packets_;
    const std::int64_t device_ns = clock_.update(step.index, now);
    const Eigen::Vector3d a = scales_.accel.to_pen(p.accel), g = scales_.gyro.to_pen(p.gyro),
                          m = scales_.mag.to_pen(p.mag);
    const PitchRoll tilt = pitch_roll_from_accel(a);  // α_a of eq. 4.19
    auto& b = imu_.builder();
    const msgs::Int16x3 ar(p.accel[0], p.accel[1], p.accel[2]), gr(p.gyro[0], p.gyro[1], p.gyro[2]),
        mr(p.mag[0], p.mag[1], p.mag[2]);
    const msgs::Vec3 av(a.x(), a.y(), a.z()), gv(g.x(), g.y(), g.z()), mv(m.x(), m.y(), m.z());
    msgs::ImuSampleBuilder ib(b);
    ib.add_counter(p.counter);
    ib.add_accel_raw(&ar);
    ib.add_gyro_raw(&gr);
    ib.add_mag_raw(&mr);
    ib.add_accel(&av);
    ib.add_gyro(&gv);
    ib.add_mag(&mv);
    ib.add_host_receive_ns(now);
    ib.add_device_ns(device_ns);
    ib.add_pitch(tilt.pitch);
    ib.add_roll(tilt.roll);
    ib.add_lost_before(static_cast<std::uint32_t>(std::min<std::uint64_t>(step.lost, 0xFFFFFFFFu)));
    ib.add_sample_index(step.index);
    ib.add_session(session_);
    imu_.publish(ib.Finish(), device_ns);
    ++interval_packets_;
  }

  void handle_button(const Packet& p, std::int64_t now) {
    const auto step = button_tracker_.next(p.counter);
    if (step.duplicate) return;
    lost_button_packets_ += step.lost;
    ++button_packets_;
    for (const auto& e : buttons_.update(p.buttons)) {
      const auto kind = static_cast<msgs::PenEventKind>(static_cast<std::uint8_t>(e.kind));
      std::string text;
      if (e.kind == ButtonEventKind::ToolSelected) text = std::string("tool ") + to_string(e.tool);
      publish_event(kind, e.buttons, e.changed, static_cast<std::uint8_t>(e.tool), text, now, 0, p.counter);
    }
  }

  void publish_event(msgs::PenEventKind kind, std::uint8_t buttons, std::uint8_t changed, std::uint8_t tool,
                     const std::string& text, std::int64_t now, double gap, std::uint8_t counter = 0) {
    auto& b = events_.builder();
    const auto t = b.CreateString(text);
    msgs::PenEventBuilder eb(b);
    eb.add_kind(kind);
    eb.add_buttons(buttons);
    eb.add_changed(changed);
    eb.add_tool(tool ? static_cast<msgs::Tool>(tool)
                     : static_cast<msgs::Tool>(static_cast<std::uint8_t>(buttons_.tool())));
    eb.add_counter(counter);
    eb.add_text(t);
    eb.add_host_receive_ns(now);
    eb.add_session(session_);
    eb.add_gap_s(gap);
    events_.publish(eb.Finish(), now);
  }

  void publish_stats() {
    const std::int64_t now = now_ns();
    const double dt = last_stats_ns_ ? ns_to_s(now - last_stats_ns_) : 0;
    const double rate = dt > 0 ? static_cast<double>(interval_packets_) / dt : 0;
    last_stats_ns_ = now;
    interval_packets_ = 0;
    const auto& ps = parser_.stats();
    auto& b = link_.builder();
    const auto dev = b.CreateString(what_);
    msgs::PenLinkStatsBuilder lb(b);
    lb.add_device(dev);
    lb.add_connected(connected_);
    lb.add_session(session_);
    lb.add_bytes(ps.bytes);
    lb.add_imu_packets(imu_packets_);
    lb.add_button_packets(button_packets_);
    lb.add_rate_hz(rate);
    lb.add_device_rate_hz(clock_.samples() > 16 ? clock_.rate_hz() : 0);
    lb.add_checksum_errors(ps.checksum_errors);
    lb.add_lost_packets(lost_packets_);
    lb.add_lost_button_packets(lost_button_packets_);
    lb.add_resyncs(ps.resyncs);
    lb.add_discarded_bytes(ps.discarded_bytes);
    lb.add_duplicates(tracker_.duplicates() + button_tracker_.duplicates());
    lb.add_reconnects(reconnects_);
    lb.add_disconnected_s(disconnected_s_ + (ever_connected_ && !connected_ ? ns_to_s(now - lost_ns_) : 0));
    lb.add_last_gap_s(last_gap_s_);
    link_.publish(lb.Finish(), now);
  }

  static std::string format_seconds(double s) {
    char b[32];
    std::snprintf(b, sizeof b, "%.3g s", s);
    return b;
  }

  Node& node_;
  std::string device_, bdaddr_, what_;
  int channel_ = 1;
  double period_s_ = 0.01, wait_s_ = 10, backoff_min_ = 0.1, backoff_max_ = 2, give_up_s_ = 0, stats_period_ = 1;
  double max_stall_s_ = 1.0;
  bool send_start_ = true;
  ImuScales scales_;
  ButtonMapper buttons_;
  PacketParser parser_;
  CounterTracker tracker_, button_tracker_;
  DeviceClock clock_;
  std::vector<Packet> packets_;
  Output<msgs::ImuSample> imu_;
  Output<msgs::PenEvent> events_;
  Output<msgs::PenLinkStats> link_;

  int fd_ = -1;
  bool connected_ = false, ever_connected_ = false;
  int retry_timer_ = -1, loss_timer_ = -1;
  double quiet_s_ = 2, loss_grace_s_ = 0.5;
  std::string loss_why_;
  double backoff_ = 0;
  std::string last_error_;
  std::int64_t start_ns_ = 0, lost_ns_ = 0, last_rx_ns_ = 0, last_stats_ns_ = 0;
  std::uint32_t session_ = 0, reconnects_ = 0;
  double disconnected_s_ = 0, last_gap_s_ = 0;
  std::uint64_t imu_packets_ = 0, button_packets_ = 0, lost_packets_ = 0, lost_button_packets_ = 0,
                interval_packets_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  NodeInterface iface(
      "pen_driver",
      "smart-pen driver: serial tty or BlueZ RFCOMM → ImuSample, PenEvent, PenLinkStats (App. B packets)");
  const double deg = 3.141592653589793 / 180.0;
  iface
      .output<msgs::ImuSample>("imu",
                               "one message per IMU packet: raw counts, SI values (pen frame), device time, pitch/roll")
      .output<msgs::PenEvent>("events", "buttons, strokes, tool selection, connect/disconnect")
      .output<msgs::PenLinkStats>("link", "link health every stats_period")
      .param("device", "", "serial device of the pen, e.g. /dev/rfcomm0 or the simulator's --link")
      .param("bdaddr", "", "connect directly over RFCOMM to this Bluetooth address instead (XX:XX:XX:XX:XX:XX)")
      .param("channel", 1, "RFCOMM channel (with bdaddr)")
      .param("rate_hz", 100.0, "nominal packet rate (first guess of the device clock)")
      .param("link_latency", 22 * 10 / 230400.0,
             "minimum capture-to-receive latency subtracted by the device clock (s; 22 bytes at 230400 baud)")
      .param("wait_for_device", 10.0, "at start, keep trying a missing device this long before failing (s)")
      .param("quiet_wait", 2.0,
             "at start, retry a missing device this long without a warning (s; the simulator's link may not exist yet)")
      .param("loss_grace", 0.5,
             "report a lost device after this long, unless the node stops meanwhile (s; the simulator stops with the "
             "graph)")
      .param("reconnect_min", 0.1, "first reconnect delay after a loss (s); doubles per failed attempt")
      .param("reconnect_max", 2.0, "longest reconnect delay (s)")
      .param("max_stall", 1.0,
             "longest delivery stall (s) not mistaken for 256+ lost packets when counting counter wraps")
      .param("give_up_after", 0.0, "exit when a lost device stays away this long (s; 0 = keep trying)")
      .param("accel_scale", 9.80665 / 1024.0, "m/s² per accelerometer count (LIS3LV02DL: 1024 LSB/g)")
      .param("gyro_scale", 0.070 * deg, "rad/s per gyroscope count (L3G4200D at 2000 dps: 70 mdps/LSB)")
      .param("mag_scale", 1e-7, "T per magnetometer count (MAG3110: 0.1 µT/LSB)")
      .param("accel_axes", "+x+y+z", "accelerometer axes in the pen frame: sensor axis i = ±pen axis")
      .param("gyro_axes", "+x+y+z", "gyroscope axes in the pen frame")
      .param("mag_axes", "+x+y+z", "magnetometer axes in the pen frame")
      .param("accel_bias", std::vector<double>{0, 0, 0}, "subtracted from the accelerometer, m/s² (pen frame)")
      .param("gyro_bias", std::vector<double>{0, 0, 0}, "subtracted from the gyroscope, rad/s")
      .param("mag_bias", std::vector<double>{0, 0, 0}, "subtracted from the magnetometer, T")
      .param("button_actions", std::vector<std::string>{"stroke", "next_tool", "prev_tool", "tool:draw"},
             "action of mode buttons 0..3: stroke, next_tool, prev_tool, tool:NAME, none")
      .param("send_start", true, "send BT_START ('=') on every connect")
      .param("stats_period", 1.0, "period of the link statistics (s)");
  return graph_file::run_node(argc, argv, iface, [](Node& node) {
    auto driver = std::make_shared<Driver>(node);  // throws std::invalid_argument → exit 2
    node.on_start([driver] { driver->start(); });
    node.on_stop([driver] { driver->stop(); });
  });
}
