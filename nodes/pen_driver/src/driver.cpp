#include "fires/pen_driver/driver.hpp"

#include <poll.h>
#include <sys/ioctl.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "fires/pen_driver/tilt.hpp"

namespace fires::pen_driver {

using msgs::PenEventKind;
using msgs::Tool;

namespace {
double secs(std::int64_t ns) { return static_cast<double>(ns) * 1e-9; }

std::int64_t steady_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

std::string format_seconds(double s) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g s", s);
  return b;
}

DeviceClock::Options clock_options(const Params& p) {
  DeviceClock::Options co;
  co.nominal_rate_hz = p.rate_hz;
  co.link_latency_s = p.link_latency;
  return co;
}

ImuScales scales_of(const Params& p) {
  ImuScales s;
  s.accel.scale = p.accel_scale;
  s.gyro.scale = p.gyro_scale;
  s.mag.scale = p.mag_scale;
  s.accel.axes = AxisMap::parse(p.accel_axes);
  s.gyro.axes = AxisMap::parse(p.gyro_axes);
  s.mag.axes = AxisMap::parse(p.mag_axes);
  s.accel.bias = p.accel_bias;
  s.gyro.bias = p.gyro_bias;
  s.mag.bias = p.mag_bias;
  return s;
}

// Waits (at most max_s) until the kernel has sent what was written to fd (TIOCOUTQ: a tty's or a
// socket's unsent bytes), so a close right after a write does not cut the byte off on a slow line.
void drain_output(int fd, double max_s) {
  const std::int64_t end = steady_ns() + static_cast<std::int64_t>(max_s * 1e9);
  int queued = 0;
  while (::ioctl(fd, TIOCOUTQ, &queued) == 0 && queued > 0 && steady_ns() < end) ::usleep(1000);
}

const Params& validated(const Params& p) {
  p.validate();
  return p;
}
}  // namespace

void Params::validate() const {
  if (device.empty() == bdaddr.empty())
    throw std::invalid_argument("set exactly one of device (a tty such as /dev/rfcomm0) or bdaddr (XX:XX:XX:XX:XX:XX)");
  if (!bdaddr.empty() && !valid_bdaddr(bdaddr))
    throw std::invalid_argument("bdaddr '" + bdaddr + "' is not a Bluetooth address (want XX:XX:XX:XX:XX:XX)");
  if (!bdaddr.empty() && (channel < 1 || channel > 30)) throw std::invalid_argument("channel must be 1..30");
  if (!(rate_hz > 0)) throw std::invalid_argument("rate_hz must be > 0");
  if (!(link_latency >= 0)) throw std::invalid_argument("link_latency must be ≥ 0 s");
  if (!(quiet_wait >= 0) || !(loss_grace >= 0)) throw std::invalid_argument("quiet_wait and loss_grace must be ≥ 0 s");
  if (!(max_stall >= 0)) throw std::invalid_argument("max_stall must be ≥ 0 s");
  if (!(wait_for_device >= 0) || !(reconnect_min > 0) || !(reconnect_max >= reconnect_min) || !(give_up_after >= 0))
    throw std::invalid_argument("need wait_for_device ≥ 0, 0 < reconnect_min ≤ reconnect_max, give_up_after ≥ 0");
  if (!(accel_scale > 0 && gyro_scale > 0 && mag_scale > 0))
    throw std::invalid_argument("accel_scale, gyro_scale and mag_scale must be > 0");
  for (const auto* b : {&accel_bias, &gyro_bias, &mag_bias})
    if (!b->allFinite()) throw std::invalid_argument("accel_bias, gyro_bias and mag_bias must be finite");
  if (!(stats_period > 0)) throw std::invalid_argument("stats_period must be > 0 s");
  AxisMap::parse(accel_axes);
  AxisMap::parse(gyro_axes);
  AxisMap::parse(mag_axes);
  (void)ButtonMapper(button_actions, long_press);
}

std::string Params::what() const {
  return device.empty() ? "pen " + bdaddr + " channel " + std::to_string(channel) : device;
}

Driver::Driver(const Params& p, Host& host)
    : p_(validated(p)),
      host_(host),
      what_(p.what()),
      period_s_(1.0 / p.rate_hz),
      scales_(scales_of(p)),
      buttons_(p.button_actions, p.long_press),
      clock_(clock_options(p)) {
  packets_.reserve(512);
}

void Driver::start() {
  start_ns_ = host_.now_ns();
  attempt();
  stats_timer_ = host_.every(p_.stats_period, [this] { publish_stats(); });
}

void Driver::stop() {
  if (loss_timer_ >= 0) {
    // The link went away just before the stop: the pen simulator (or the pen) stopped with the
    // graph and closed its end first. Part of the shutdown, not a fault.
    host_.cancel(loss_timer_);
    loss_timer_ = -1;
    host_.report(Severity::Info, "", what_ + " closed while stopping (" + loss_why_ + ")");
  }
  if (fd_ >= 0 && connected_) {
    // Clean shutdown: tell the pen to stop streaming (BT_STOP) before letting go.
    const unsigned char stop = ':';
    if (::write(fd_, &stop, 1) == 1) drain_output(fd_, 0.05);
    host_.report(Severity::Info, "", "sent BT_STOP to " + what_);
  }
  close_device();
  if (stats_timer_ >= 0) {
    host_.cancel(stats_timer_);
    stats_timer_ = -1;
  }
  publish_stats();
}

// ---- connection management -------------------------------------------------------------------

void Driver::attempt() {
  retry_timer_ = -1;
  DeviceOpen r = host_.open_device();
  if (r.status == DeviceOpen::Status::Ok) {
    on_connected(r.fd);
  } else if (r.status == DeviceOpen::Status::Pending) {
    fd_ = r.fd;
    host_.watch(fd_, POLLOUT, [this](short) {
      const std::string err = host_.finish_connect(fd_);
      host_.unwatch(fd_);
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

void Driver::failed(const DeviceOpen& r) {
  const std::int64_t now = host_.now_ns();
  const double since_start = secs(now - start_ns_);
  const double since_loss = secs(now - lost_ns_);
  if (!ever_connected_ && (r.status == DeviceOpen::Status::Fatal || since_start >= p_.wait_for_device)) {
    const std::string msg = r.status == DeviceOpen::Status::Fatal || p_.wait_for_device == 0
                                ? r.error
                                : r.error + " — gave up after waiting " + format_seconds(p_.wait_for_device);
    host_.report(Severity::Fatal, "device_unavailable", msg);
    host_.stop(2);
    return;
  }
  if (ever_connected_ && p_.give_up_after > 0 && since_loss >= p_.give_up_after) {
    host_.report(Severity::Fatal, "device_lost",
                 what_ + " did not come back within " + format_seconds(p_.give_up_after) + ": " + r.error);
    host_.stop(1);
    return;
  }
  // Quiet retries: at start, a device that appears within quiet_wait (the simulator's pty link is
  // created a moment after the driver starts); after a loss, within loss_grace (its warning is
  // still pending and says it).
  const bool quiet = ever_connected_ ? loss_timer_ >= 0 : since_start < p_.quiet_wait;
  if (quiet) {
    host_.report(Severity::Debug, "", r.error + "; retrying");
  } else if (r.error != last_error_) {  // one line per distinct problem, not per retry
    last_error_ = r.error;
    host_.report(Severity::Warning, "device_retry", r.error + "; retrying");
  }
  backoff_ = backoff_ <= 0 ? p_.reconnect_min : std::min(backoff_ * 2, p_.reconnect_max);
  retry_timer_ = host_.after(backoff_, [this] { attempt(); });
}

void Driver::on_connected(int fd) {
  fd_ = fd;
  connected_ = true;
  backoff_ = 0;
  last_error_.clear();
  ++session_;
  const std::int64_t now = host_.now_ns();
  double gap = 0;
  if (ever_connected_) {
    ++reconnects_;
    gap = secs(now - lost_ns_);
    last_gap_s_ = gap;
    disconnected_s_ += gap;
  }
  ever_connected_ = true;
  tracker_.reset();
  button_tracker_.reset();
  clock_.reset();
  buttons_.reset_buttons();
  last_rx_ns_ = 0;
  host_.watch(fd_, POLLIN, [this](short revents) { on_readable(revents); });
  std::string sent;
  if (p_.send_start) {
    const unsigned char start = '=';
    if (::write(fd_, &start, 1) != 1)
      host_.report(Severity::Warning, "", "could not send BT_START to " + what_ + ": " + std::strerror(errno));
    else
      sent = ", sent BT_START";
  }
  host_.report(Severity::Info, "",
               "connected to " + what_ + " (session " + std::to_string(session_) +
                   (reconnects_ ? ", after " + format_seconds(gap) + " without it" : std::string()) + ")" + sent);
  event(PenEventKind::Connected, 0, 0, Tool::None, reconnects_ ? "reconnected to " + what_ : "connected to " + what_,
        now, gap);
}

void Driver::close_device() {
  if (retry_timer_ >= 0) {
    host_.cancel(retry_timer_);
    retry_timer_ = -1;
  }
  if (long_press_timer_ >= 0) {
    host_.cancel(long_press_timer_);
    long_press_timer_ = -1;
  }
  if (fd_ >= 0) {
    host_.unwatch(fd_);
    ::close(fd_);
    fd_ = -1;
  }
  connected_ = false;
}

void Driver::lost(const std::string& why) {
  const std::int64_t now = host_.now_ns();
  packets_.clear();
  parser_.flush(packets_);
  handle_packets(now);
  close_device();
  lost_ns_ = now;
  // The warning waits loss_grace: when the stage is stopped meanwhile, the other end stopped with
  // the graph (stop() says so at info level).
  loss_why_ = why;
  if (loss_timer_ >= 0) host_.cancel(loss_timer_);
  loss_timer_ = host_.after(p_.loss_grace, [this] {
    loss_timer_ = -1;
    host_.report(Severity::Warning, "device_lost", "lost " + what_ + " (" + loss_why_ + "); reconnecting");
  });
  event(PenEventKind::Disconnected, 0, 0, Tool::None, "lost " + what_ + " (" + why + ")", now, 0);
  backoff_ = 0;
  retry_timer_ = host_.after(p_.reconnect_min, [this] { attempt(); });
}

// ---- data ------------------------------------------------------------------------------------

void Driver::on_readable(short revents) {
  std::uint8_t buf[4096];
  for (;;) {
    const ssize_t r = ::read(fd_, buf, sizeof buf);
    if (r > 0) {
      const std::int64_t now = host_.now_ns();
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

void Driver::handle_packets(std::int64_t now) {
  for (const Packet& p : packets_) {
    if (p.kind == PacketKind::Imu)
      handle_imu(p, now);
    else
      handle_button(p, now);
  }
}

void Driver::handle_imu(const Packet& p, std::int64_t now) {
  // Time since the previous packet restores whole counter wraps (≥ 256 lost), after allowing for a
  // radio stall of up to max_stall seconds that delays a packet without losing any.
  const double elapsed_s = last_rx_ns_ ? secs(now - last_rx_ns_) : 0;
  const double period = clock_.converged() ? clock_.period_s() : period_s_;  // settled estimate, else nominal
  const double hint = elapsed_s > p_.max_stall ? (elapsed_s - p_.max_stall) / period : NAN;
  const auto step = tracker_.next(p.counter, hint);
  if (step.duplicate) return;
  last_rx_ns_ = now;
  lost_packets_ += step.lost;
  ++imu_packets_;
  ImuOut s;
  s.counter = p.counter;
  s.accel_raw = p.accel;
  s.gyro_raw = p.gyro;
  s.mag_raw = p.mag;
  s.device_ns = clock_.update(step.index, now);
  s.host_receive_ns = now;
  s.accel = scales_.accel.to_pen(p.accel);
  s.gyro = scales_.gyro.to_pen(p.gyro);
  s.mag = scales_.mag.to_pen(p.mag);
  const PitchRoll tilt = pitch_roll_from_accel(s.accel);  // α_a of eq. 4.19
  s.pitch = tilt.pitch;
  s.roll = tilt.roll;
  s.lost_before = static_cast<std::uint32_t>(std::min<std::uint64_t>(step.lost, 0xFFFFFFFFu));
  s.sample_index = step.index;
  s.session = session_;
  host_.imu(s);
  ++interval_packets_;
}

void Driver::handle_button(const Packet& p, std::int64_t now) {
  const auto step = button_tracker_.next(p.counter);
  if (step.duplicate) return;
  lost_button_packets_ += step.lost;
  ++button_packets_;
  button_events(buttons_.update(p.buttons, now), now, p.counter);
  schedule_long_press();
}

void Driver::button_events(const std::vector<ButtonEvent>& events, std::int64_t now, std::uint8_t counter) {
  for (const auto& e : events) {
    std::string text;
    if (e.kind == PenEventKind::ToolSelected) text = "tool " + tool_name(e.tool);
    event(e.kind, e.buttons, e.changed, e.tool, text, now, 0, counter);
  }
}

// The pen sends a button packet on a change only: a long press falls due on a timer.
void Driver::schedule_long_press() {
  if (long_press_timer_ >= 0) host_.cancel(long_press_timer_);
  long_press_timer_ = -1;
  const auto due = buttons_.next_deadline();
  if (!due) return;
  const double delay = std::max(0.0, secs(*due - host_.now_ns()));
  long_press_timer_ = host_.after(delay, [this] {
    long_press_timer_ = -1;
    const std::int64_t now = host_.now_ns();
    button_events(buttons_.tick(now), now, 0);
    schedule_long_press();
  });
}

void Driver::event(PenEventKind kind, std::uint8_t buttons, std::uint8_t changed, Tool tool, const std::string& text,
                   std::int64_t now, double gap, std::uint8_t counter) {
  EventOut e;
  e.kind = kind;
  e.buttons = buttons;
  e.changed = changed;
  e.tool = tool != Tool::None ? tool : buttons_.tool();
  e.counter = counter;
  e.text = text;
  e.host_receive_ns = now;
  e.session = session_;
  e.gap_s = gap;
  host_.event(e);
}

LinkStatsOut Driver::stats(std::int64_t now) {
  const double dt = last_stats_ns_ ? secs(now - last_stats_ns_) : 0;
  LinkStatsOut s;
  s.device = what_;
  s.connected = connected_;
  s.session = session_;
  const auto& ps = parser_.stats();
  s.bytes = ps.bytes;
  s.imu_packets = imu_packets_;
  s.button_packets = button_packets_;
  s.rate_hz = dt > 0 ? static_cast<double>(interval_packets_) / dt : 0;
  s.device_rate_hz = clock_.samples() > 16 ? clock_.rate_hz() : 0;
  s.checksum_errors = ps.checksum_errors;
  s.lost_packets = lost_packets_;
  s.lost_button_packets = lost_button_packets_;
  s.resyncs = ps.resyncs;
  s.discarded_bytes = ps.discarded_bytes;
  s.duplicates = tracker_.duplicates() + button_tracker_.duplicates();
  s.reconnects = reconnects_;
  s.disconnected_s = disconnected_s_ + (ever_connected_ && !connected_ ? secs(now - lost_ns_) : 0);
  s.last_gap_s = last_gap_s_;
  s.now_ns = now;
  return s;
}

void Driver::publish_stats() {
  const std::int64_t now = host_.now_ns();
  const LinkStatsOut s = stats(now);
  last_stats_ns_ = now;
  interval_packets_ = 0;
  host_.link_stats(s);
}

}  // namespace fires::pen_driver
