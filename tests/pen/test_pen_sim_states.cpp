// The simulator's Appendix B state machine as a real process, observed from its ground-truth
// log: power-on and init, BT_START/BT_STOP from a host on the pty, the (shortened) idle timeout,
// long presses from streaming and from idle; the link (pty) exists only while the pen is on.
// Also: a host that leaves the line at the wrong speed reads garbage, as from a real UART.
#include <doctest/doctest.h>
#include <fcntl.h>
#include <signal.h>
#include <termios.h>
#include <unistd.h>

#include <filesystem>
#include <thread>

#include "pen_harness.hpp"

using namespace fires;
using namespace fires::runtime;
using namespace fires::launch;
using namespace fires::test;
using namespace fires::test::pen;
using nlohmann::json;

namespace {

/// A host on the pen's tty: raw mode at `speed`.
int open_host(const std::string& path, speed_t speed = B230400) {
  const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
  if (fd < 0) return -1;
  termios t{};
  tcgetattr(fd, &t);
  cfmakeraw(&t);
  cfsetispeed(&t, speed);
  cfsetospeed(&t, speed);
  tcsetattr(fd, TCSANOW, &t);
  return fd;
}

bool wait_exists(const std::string& path, double timeout_s) {
  const auto end = now_ns() + static_cast<std::int64_t>(timeout_s * 1e9);
  while (now_ns() < end) {
    if (std::filesystem::exists(path)) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

void send(int fd, char c) { REQUIRE(::write(fd, &c, 1) == 1); }
void sleep_s(double s) { std::this_thread::sleep_for(std::chrono::microseconds(static_cast<long>(s * 1e6))); }

}  // namespace

TEST_CASE("state machine: init, BT_START/BT_STOP, idle timeout, long press from streaming and idle") {
  // Simulated time runs 5× faster than wall time. Script (simulated s): press at 0 → init 0.5 s →
  // idle; host starts and stops streaming; idle times out after 6 s; press at 9 → idle at 9.5;
  // host starts streaming; long press 11..17 → off at 16; press at 18 → idle at 18.5; long press
  // 19..24.5 → off at 24 (before the idle timeout at 24.5).
  TempDir dir;
  const std::string link = dir / "pen.tty", log = dir / "truth.jsonl";
  Running sim({bin("fires-pen-sim"),
               "--link",
               link,
               "--log",
               log,
               "--time-scale",
               "5",
               "--init-time",
               "0.5",
               "--idle-timeout",
               "6",
               "--long-press",
               "5",
               "--power-presses",
               "0,0.2,9,0.2,11,6,18,0.2,19,5.5",
               "--duration",
               "26",
               "--motion",
               "static",
               "--json"});
  REQUIRE(wait_exists(link, 5));
  int fd = open_host(link);
  REQUIRE(fd >= 0);
  sleep_s(0.05);
  send(fd, '=');
  sleep_s(0.2);  // ≈ 1 simulated second of streaming
  send(fd, ':');
  sleep_s(0.05);
  ::close(fd);
  // The pen switches itself off after the idle timeout; it comes back with the press at 9.
  const auto t_wait = now_ns();
  while (std::filesystem::exists(link) && now_ns() - t_wait < 3'000'000'000) sleep_s(0.01);
  CHECK_FALSE(std::filesystem::exists(link));
  REQUIRE(wait_exists(link, 5));
  fd = open_host(link);
  REQUIRE(fd >= 0);
  sleep_s(0.05);
  send(fd, '=');
  REQUIRE(sim.wait_exit(20) == 0);
  ::close(fd);
  const auto T = TruthLog::load(log);
  std::vector<std::string> path;
  for (const auto& s : T.states) path.push_back(s["to"].get<std::string>() + "(" + s["cause"].get<std::string>() + ")");
  const std::vector<std::string> want = {"init(button)",    "idle(init done)",     "streaming(BT_START)",
                                         "idle(BT_STOP)",   "off(idle timeout)",   "init(button)",
                                         "idle(init done)", "streaming(BT_START)", "off(long press)",
                                         "init(button)",    "idle(init done)",     "off(long press)"};
  std::string got_path;
  for (const auto& p : path) got_path += p + " ";
  CAPTURE(got_path);
  CHECK(path == want);
  REQUIRE(T.states.size() == want.size());
  auto at = [&](std::size_t i) { return T.states[i]["t"].get<double>(); };
  CHECK(at(0) == doctest::Approx(0.0));
  CHECK(at(1) == doctest::Approx(0.5));
  CHECK(at(4) - at(3) == doctest::Approx(6.0));  // idle timeout measured from entering idle
  CHECK(at(5) == doctest::Approx(9.0));
  CHECK(at(6) == doctest::Approx(9.5));
  CHECK(at(8) == doctest::Approx(16.0));  // long press from streaming: 5 s after the press at 11
  CHECK(at(9) == doctest::Approx(18.0));
  CHECK(at(10) == doctest::Approx(18.5));
  CHECK(at(11) == doctest::Approx(24.0));  // long press from idle
  // LED per state (App. B): fast blink in init, on in idle, slow blink streaming, off.
  const std::map<std::string, std::string> led = {
      {"init", "green-blink-fast"}, {"idle", "green-on"}, {"streaming", "green-blink-slow"}, {"off", "off"}};
  for (const auto& s : T.states) CHECK(s["led"] == led.at(s["to"].get<std::string>()));
  // Data only while streaming: every IMU sample lies inside a streaming interval.
  CHECK(T.imu.size() > 50);
  for (const auto& r : T.imu) {
    const double t = r["t"].get<double>();
    const bool in1 = t > at(2) && t <= at(3), in2 = t > at(7) && t <= at(8);
    CHECK((in1 || in2));
  }
  // The pty exists only while the pen is on: three link-ups, three link-downs for power.
  int ups = 0, downs = 0;
  for (const auto& l : T.links) {
    if (l["up"] == true)
      ++ups;
    else if (l["cause"] == "power")
      ++downs;
  }
  CHECK(ups == 3);
  CHECK(downs == 3);
  CHECK(T.summary["final_state"] == "off");
}

TEST_CASE("a host at the wrong line speed reads garbage, as from a real UART") {
  TempDir dir;
  const std::string link = dir / "pen.tty", log = dir / "truth.jsonl";
  Running sim({bin("fires-pen-sim"), "--link", link, "--log", log, "--time-scale", "10", "--init-time", "0.1",
               "--duration", "20"});
  REQUIRE(wait_exists(link, 5));
  const int fd = open_host(link, B9600);
  REQUIRE(fd >= 0);
  sleep_s(0.05);
  send(fd, '=');
  sleep_s(0.5);
  std::string got;
  char buf[4096];
  for (ssize_t r; (r = ::read(fd, buf, sizeof buf)) > 0;) got.append(buf, static_cast<std::size_t>(r));
  send(fd, ':');
  sleep_s(0.05);
  ::close(fd);
  sim.signal(SIGTERM);
  REQUIRE(sim.wait_exit(10) == 0);
  const auto T = TruthLog::load(log);
  bool warned = false;
  for (const auto& e : T.other)
    if (e["ev"] == "termios" && e["ok"] == false && e["settings"].get<std::string>().rfind("9600 8N1", 0) == 0)
      warned = true;
  CHECK(warned);
  CHECK(T.summary["garbled_bytes"].get<std::uint64_t>() > 1000);
  // What arrived is not the pen's packet stream: almost no valid headers.
  REQUIRE(got.size() > 1000);
  std::size_t headers = 0;
  for (std::size_t i = 0; i + 1 < got.size(); ++i)
    if (got[i] == 0x20 && got[i + 1] == 0x0A) ++headers;
  CHECK(headers < got.size() / 22 / 10);
}
