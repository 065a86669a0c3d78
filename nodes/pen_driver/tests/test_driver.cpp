// The pen driver stage without ZeroMQ: a manual clock and timers, and a real socket pair as the
// pen's link (the other end plays the pen with the firmware simulator's packet encoder). BT_START /
// BT_STOP, decoding with lost-packet counts, button events, loss and reconnect with backoff, the
// quiet start, giving up, and a pending (RFCOMM-style) connect.
#include <doctest/doctest.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cmath>
#include <deque>
#include <map>
#include <string>
#include <vector>

#include "fires/firmware_sim/protocol.hpp"
#include "fires/pen_driver/driver.hpp"

using namespace fires::pen_driver;
using fires::msgs::PenEventKind;
using fires::msgs::Tool;
namespace sim = fires::firmware_sim;

namespace {

struct FakeHost : Host {
  std::int64_t t = 1'000'000'000;
  struct Timer {
    std::int64_t due;
    double period;
    std::function<void()> cb;
  };
  std::map<int, Timer> timers;
  int next_timer = 1;
  std::map<int, std::pair<short, std::function<void(short)>>> watched;
  std::deque<DeviceOpen> opens;  // what open_device returns, in turn (Missing when empty)
  int open_calls = 0;
  std::string connect_error;
  std::vector<ImuOut> imus;
  std::vector<EventOut> events;
  std::vector<LinkStatsOut> stats;
  std::vector<std::pair<Severity, std::string>> reports;  // (severity, code + ": " + text)
  int exit_code = -1;

  std::int64_t now_ns() override { return t; }
  int after(double s, std::function<void()> cb) override {
    timers[next_timer] = {t + static_cast<std::int64_t>(std::llround(s * 1e9)), 0, std::move(cb)};
    return next_timer++;
  }
  int every(double s, std::function<void()> cb) override {
    timers[next_timer] = {t + static_cast<std::int64_t>(std::llround(s * 1e9)), s, std::move(cb)};
    return next_timer++;
  }
  void cancel(int id) override { timers.erase(id); }
  void watch(int fd, short ev, std::function<void(short)> cb) override { watched[fd] = {ev, std::move(cb)}; }
  void unwatch(int fd) override { watched.erase(fd); }
  DeviceOpen open_device() override {
    ++open_calls;
    if (opens.empty()) return {DeviceOpen::Status::Missing, -1, "pen device /dev/pen-test does not exist"};
    DeviceOpen r = opens.front();
    opens.pop_front();
    return r;
  }
  std::string finish_connect(int) override { return connect_error; }
  void imu(const ImuOut& s) override { imus.push_back(s); }
  void event(const EventOut& e) override { events.push_back(e); }
  void link_stats(const LinkStatsOut& s) override { stats.push_back(s); }
  void report(Severity s, const std::string& code, const std::string& text) override {
    reports.emplace_back(s, code + ": " + text);
  }
  void stop(int code) override { exit_code = code; }

  /// Delivers what the watched fds have (several rounds, the driver re-arms as it goes).
  void pump() {
    for (int round = 0; round < 4; ++round) {
      std::vector<pollfd> p;
      for (const auto& [fd, w] : watched) p.push_back({fd, w.first, 0});
      if (p.empty() || ::poll(p.data(), p.size(), 20) <= 0) return;
      for (const auto& q : p)
        if (q.revents && watched.count(q.fd)) {
          auto cb = watched[q.fd].second;
          cb(q.revents);
        }
    }
  }
  /// Advances the clock by s seconds, firing due timers in order.
  void advance(double s) {
    const std::int64_t end = t + static_cast<std::int64_t>(std::llround(s * 1e9));
    for (;;) {
      int id = -1;
      for (const auto& [k, tm] : timers)
        if (tm.due <= end && (id < 0 || tm.due < timers[id].due)) id = k;
      if (id < 0) break;
      Timer tm = timers[id];
      t = tm.due;
      if (tm.period > 0)
        timers[id].due += static_cast<std::int64_t>(std::llround(tm.period * 1e9));
      else
        timers.erase(id);
      tm.cb();
    }
    t = end;
  }
  int count(Severity s, const std::string& code) const {
    int n = 0;
    for (const auto& [sv, text] : reports) n += sv == s && text.rfind(code + ":", 0) == 0;
    return n;
  }
};

/// A connected socket pair: [0] for the driver, [1] plays the pen.
std::array<int, 2> link() {
  int sv[2];
  REQUIRE(::socketpair(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK, 0, sv) == 0);
  return {sv[0], sv[1]};
}

void send(int fd, const sim::Packet& p) { REQUIRE(::write(fd, p.data(), p.size()) == static_cast<ssize_t>(p.size())); }

std::string read_all(int fd) {
  char b[64];
  const ssize_t n = ::read(fd, b, sizeof b);
  return n > 0 ? std::string(b, static_cast<std::size_t>(n)) : std::string();
}

Params test_params() {
  Params p;
  p.device = "/dev/pen-test";
  return p;
}

sim::ImuCounts counts(std::int16_t ax) {
  sim::ImuCounts c;
  c.accel = {ax, 0, 1024};
  return c;
}

}  // namespace

TEST_CASE("pen driver stage: BT_START, IMU packets with lost counts, buttons, statistics, BT_STOP") {
  FakeHost h;
  const auto sv = link();
  h.opens.push_back({DeviceOpen::Status::Ok, sv[0], ""});
  Driver d(test_params(), h);
  d.start();
  CHECK(d.connected());
  CHECK(read_all(sv[1]) == "=");
  REQUIRE(h.events.size() == 1);
  CHECK(h.events[0].kind == PenEventKind::Connected);
  CHECK(h.events[0].session == 1);
  CHECK(h.events[0].text == "connected to /dev/pen-test");

  for (std::uint8_t c = 0; c < 3; ++c) send(sv[1], sim::encode_imu_packet(c, counts(static_cast<std::int16_t>(c))));
  send(sv[1], sim::encode_button_packet(0, 0b0001));    // stroke button down
  send(sv[1], sim::encode_imu_packet(5, counts(100)));  // counters 3 and 4 lost
  h.advance(0.001);
  h.pump();
  REQUIRE(h.imus.size() == 4);
  CHECK(h.imus[0].counter == 0);
  CHECK(h.imus[2].sample_index == 2);
  CHECK(h.imus[3].lost_before == 2);
  CHECK(h.imus[3].sample_index == 5);
  CHECK(h.imus[3].accel.x() == doctest::Approx(100 * 9.80665 / 1024));
  CHECK(h.imus[3].pitch == doctest::Approx(std::asin(100 / std::hypot(100.0, 1024.0))));
  CHECK(h.imus[3].host_receive_ns == h.t);
  CHECK(h.imus[3].session == 1);
  REQUIRE(h.events.size() == 3);
  CHECK(h.events[1].kind == PenEventKind::ButtonsChanged);
  CHECK(h.events[2].kind == PenEventKind::StrokeBegin);
  CHECK(h.events[2].tool == Tool::Draw);

  h.advance(1.0);  // the statistics timer
  REQUIRE(h.stats.size() == 1);
  CHECK(h.stats[0].connected);
  CHECK(h.stats[0].imu_packets == 4);
  CHECK(h.stats[0].button_packets == 1);
  CHECK(h.stats[0].lost_packets == 2);
  CHECK(h.stats[0].bytes == 5 * 22);
  CHECK(h.stats[0].rate_hz == 0);  // the first interval has no start

  d.stop();
  CHECK(read_all(sv[1]) == ":");
  CHECK_FALSE(d.connected());
  CHECK(h.stats.size() == 2);
  CHECK(h.count(Severity::Info, "") == 2);  // connected, sent BT_STOP
  ::close(sv[1]);
}

TEST_CASE("pen driver stage: long presses fire on the driver's timer while the button is held") {
  FakeHost h;
  const auto sv = link();
  h.opens.push_back({DeviceOpen::Status::Ok, sv[0], ""});
  Driver d(test_params(), h);  // default button_actions, long_press 0.5 s
  d.start();
  read_all(sv[1]);
  auto kinds_since = [&](std::size_t from) {
    std::string s;
    for (std::size_t i = from; i < h.events.size(); ++i)
      if (h.events[i].kind != PenEventKind::ButtonsChanged)
        s += std::string(s.empty() ? "" : " ") + fires::msgs::EnumNamePenEventKind(h.events[i].kind);
    return s;
  };
  std::size_t mark = h.events.size();
  send(sv[1], sim::encode_button_packet(0, 0b1000));  // button 3 down, and no packet until its release
  h.pump();
  CHECK(kinds_since(mark).empty());
  h.advance(0.499);
  CHECK(kinds_since(mark).empty());
  h.advance(0.002);  // the pen sent nothing: the driver's timer makes it a long press
  CHECK(kinds_since(mark) == "Redo");
  send(sv[1], sim::encode_button_packet(1, 0));
  h.pump();
  CHECK(kinds_since(mark) == "Redo");
  mark = h.events.size();
  send(sv[1], sim::encode_button_packet(2, 0b1000));  // short: Cancel at the release
  h.pump();
  h.advance(0.2);
  send(sv[1], sim::encode_button_packet(3, 0));
  h.pump();
  CHECK(kinds_since(mark) == "Cancel");
  mark = h.events.size();
  send(sv[1], sim::encode_button_packet(4, 0b0001));  // drawing; button 2 marks the stroke sharp
  send(sv[1], sim::encode_button_packet(5, 0b0101));
  send(sv[1], sim::encode_button_packet(6, 0b0001));
  send(sv[1], sim::encode_button_packet(7, 0));
  h.pump();
  h.advance(1.0);
  CHECK(kinds_since(mark) == "StrokeBegin SharpCorner StrokeEnd");
  // A button held when the link goes: no long press after the loss.
  mark = h.events.size();
  send(sv[1], sim::encode_button_packet(8, 0b0010));
  h.pump();
  ::close(sv[1]);
  h.pump();
  h.advance(1.0);
  CHECK(kinds_since(mark) == "Disconnected");
  d.stop();
}

TEST_CASE("pen driver stage: a lost link reconnects with backoff; the warning waits loss_grace") {
  FakeHost h;
  auto a = link();
  h.opens.push_back({DeviceOpen::Status::Ok, a[0], ""});
  Driver d(test_params(), h);
  d.start();
  CHECK(read_all(a[1]) == "=");  // (unread, the close would be a connection reset)
  ::close(a[1]);                 // the pen goes away
  h.pump();
  CHECK_FALSE(d.connected());
  REQUIRE(h.events.size() == 2);
  CHECK(h.events[1].kind == PenEventKind::Disconnected);
  CHECK(h.events[1].text == "lost /dev/pen-test (end of stream)");
  CHECK(h.count(Severity::Warning, "device_lost") == 0);
  // Retries 0.1 s after the loss, then with doubling delays (0.2, 0.4, 0.8 s after it), quietly while
  // the warning is pending.
  h.advance(0.1);
  CHECK(h.open_calls == 2);
  h.advance(0.2);
  CHECK(h.open_calls == 3);
  CHECK(h.count(Severity::Warning, "device_retry") == 0);
  h.advance(0.25);  // 0.55 s after the loss (one more attempt at 0.4 s)
  CHECK(h.count(Severity::Warning, "device_lost") == 1);
  auto b = link();
  h.opens.push_back({DeviceOpen::Status::Ok, b[0], ""});
  h.advance(0.4);  // the attempt at 0.8 s
  CHECK(d.connected());
  CHECK(d.session() == 2);
  CHECK(h.events.back().kind == PenEventKind::Connected);
  CHECK(h.events.back().text == "reconnected to /dev/pen-test");
  CHECK(h.events.back().gap_s == doctest::Approx(0.8));
  const auto s = d.stats(h.t);
  CHECK(s.reconnects == 1);
  CHECK(s.last_gap_s == doctest::Approx(0.8));
  CHECK(read_all(b[1]) == "=");
  d.stop();
  ::close(b[1]);
}

TEST_CASE("pen driver stage: a link closed just before stop is part of the shutdown, not a fault") {
  FakeHost h;
  auto a = link();
  h.opens.push_back({DeviceOpen::Status::Ok, a[0], ""});
  Driver d(test_params(), h);
  d.start();
  read_all(a[1]);
  ::close(a[1]);
  h.pump();
  h.advance(0.2);
  d.stop();
  h.advance(1.0);
  CHECK(h.count(Severity::Warning, "device_lost") == 0);
  bool said = false;
  for (const auto& [sv, text] : h.reports)
    said = said || text.find("closed while stopping (end of stream)") != std::string::npos;
  CHECK(said);
}

TEST_CASE("pen driver stage: a missing device is retried quietly, then with one warning, then exit 2") {
  FakeHost h;
  Params p = test_params();
  p.quiet_wait = 0.5;
  p.wait_for_device = 3.0;
  Driver d(p, h);
  d.start();
  h.advance(0.45);  // attempts at 0, 0.1, 0.3: quiet
  CHECK(h.open_calls == 3);
  CHECK(h.count(Severity::Warning, "device_retry") == 0);
  CHECK(h.count(Severity::Debug, "") == 3);
  h.advance(2.0);  // 0.7, 1.5 (backoff capped at reconnect_max 2 s): one warning for the same problem
  CHECK(h.count(Severity::Warning, "device_retry") == 1);
  CHECK(h.exit_code == -1);
  h.advance(2.0);  // 3.5 s ≥ wait_for_device
  CHECK(h.count(Severity::Fatal, "device_unavailable") == 1);
  CHECK(h.reports.back().second.find("gave up after waiting 3 s") != std::string::npos);
  CHECK(h.exit_code == 2);

  FakeHost f;
  f.opens.push_back({DeviceOpen::Status::Fatal, -1, "pen device /dev/pen-test is not a serial port (not a tty)"});
  Driver(test_params(), f).start();
  CHECK(f.exit_code == 2);
  CHECK(f.reports.back().second == "device_unavailable: pen device /dev/pen-test is not a serial port (not a tty)");
}

TEST_CASE("pen driver stage: a lost device that stays away past give_up_after ends the run with exit 1") {
  FakeHost h;
  auto a = link();
  h.opens.push_back({DeviceOpen::Status::Ok, a[0], ""});
  Params p = test_params();
  p.give_up_after = 1.0;
  Driver d(p, h);
  d.start();
  ::close(a[1]);
  h.pump();
  h.advance(0.9);
  CHECK(h.exit_code == -1);
  h.advance(1.0);
  CHECK(h.exit_code == 1);
  CHECK(h.count(Severity::Fatal, "device_lost") == 1);
}

TEST_CASE("pen driver stage: a pending connect completes when the socket is writable") {
  FakeHost h;
  auto a = link();
  h.opens.push_back({DeviceOpen::Status::Pending, a[0], ""});
  Params p;
  p.bdaddr = "00:11:22:33:44:55";
  p.channel = 3;
  Driver d(p, h);
  d.start();
  CHECK_FALSE(d.connected());
  h.pump();
  CHECK(d.connected());
  CHECK(h.events.back().text == "connected to pen 00:11:22:33:44:55 channel 3");
  d.stop();
  ::close(a[1]);

  FakeHost g;
  auto b = link();
  g.opens.push_back({DeviceOpen::Status::Pending, b[0], ""});
  g.connect_error = "pen 00:11:22:33:44:55 channel 3 refused the connection";
  Driver e(p, g);
  e.start();
  g.pump();
  CHECK_FALSE(e.connected());
  CHECK(g.count(Severity::Debug, "") == 1);  // within quiet_wait: retried without a warning
  CHECK(g.timers.size() == 2);               // the retry and the statistics
  ::close(b[1]);
}

TEST_CASE("pen driver stage: Params{} are the node's defaults; bad params are one sentence") {
  std::vector<std::string> names;
  Params defaults;
  defaults.visit([&](const char* n, auto&, const char* doc) {
    names.emplace_back(n);
    CHECK(std::string(doc).size() > 10);
  });
  CHECK(names.size() == 25);
  CHECK(defaults.accel_scale == doctest::Approx(9.80665 / 1024));
  FakeHost h;
  auto bad = [&](auto change, const char* what) {
    Params p = test_params();
    change(p);
    CHECK_THROWS_WITH_AS(Driver(p, h), doctest::Contains(what), std::invalid_argument);
  };
  bad([](Params& p) { p.device.clear(); }, "set exactly one of device");
  bad([](Params& p) { p.bdaddr = "00:11"; }, "set exactly one of device");
  bad([](Params& p) { p.rate_hz = 0; }, "rate_hz must be > 0");
  bad([](Params& p) { p.reconnect_max = 0.01; }, "reconnect_min ≤ reconnect_max");
  bad([](Params& p) { p.gyro_axes = "+x+x+z"; }, "");
  bad([](Params& p) { p.button_actions = {"fly"}; }, "unknown action 'fly'");
  bad([](Params& p) { p.long_press = -1; }, "long_press must be > 0 s");
  bad([](Params& p) { p.accel_bias.x() = NAN; }, "must be finite");
  Params p;
  p.bdaddr = "00:11";
  CHECK_THROWS_WITH_AS(Driver(p, h), doctest::Contains("is not a Bluetooth address"), std::invalid_argument);
}
