// The pen simulator's params: Params{} gives the simulator's own defaults, every field reaches
// the SimConfig, and bad values fail with one sentence; its ground truth carries the pen state; a
// BT_STOP written right before the host hangs up reaches the firmware.
#include <doctest/doctest.h>
#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "fires/pen_sim/messages.hpp"
#include "fires/pen_sim/pen_sim.hpp"

using namespace fires::pen_sim;

TEST_CASE("pen simulator params: defaults, conversion, errors") {
  std::vector<std::string> names;
  Params defaults;
  defaults.visit([&](const char* n, auto&, const char* doc) {
    names.emplace_back(n);
    CHECK(std::string(doc).size() > 5);
  });
  CHECK(names.size() == 36);
  const SimConfig d;
  const SimConfig c = defaults.config();
  CHECK(c.motion == d.motion);
  CHECK(c.rate_hz == d.rate_hz);
  CHECK(c.power_presses == d.power_presses);
  CHECK(c.timing.idle_timeout_s == d.timing.idle_timeout_s);
  CHECK(c.faults.burst_every == d.faults.burst_every);
  CHECK(c.imu.seed == d.imu.seed);
  CHECK(c.imu.gyro.bias == d.imu.gyro.bias);
  CHECK(c.imu.accel.axes.index == d.imu.accel.axes.index);

  Params p = defaults;
  p.seed = 9;
  p.power_presses = {0.5, 0.2, 3.0, 6.0};
  p.accel_axes = "-y+x+z";
  p.disconnect_at = {2.0};
  const SimConfig q = p.config();
  CHECK(q.faults.seed == 9);
  CHECK(q.imu.seed == 9);  // one seed for the faults and the sensor noise
  REQUIRE(q.power_presses.size() == 2);
  CHECK(q.power_presses[1] == std::pair<double, double>{3.0, 6.0});
  CHECK(q.imu.accel.axes.sign[0] == -1);
  CHECK(q.disconnect_at == std::vector<double>{2.0});

  p = defaults;
  p.power_presses = {1.0};
  CHECK_THROWS_WITH_AS(p.config(), doctest::Contains("time,hold pairs"), std::invalid_argument);
  p = defaults;
  p.burst_every = 3;
  CHECK_THROWS_WITH_AS(p.config(), doctest::Contains("burst_every must be ≥ 4"), std::invalid_argument);
  p = defaults;
  p.gyro_axes = "+x+x+z";
  CHECK_THROWS_AS(p.config(), std::invalid_argument);
}

TEST_CASE("pen simulator ground truth: the pen state of one IMU sample as a GroundTruth message") {
  ImuRecord r;
  r.n = 42;
  r.sample_ns = 1'234'567'890;
  r.state.tip = {0.1, -0.2, 0.5};
  r.state.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  r.state.velocity = {1, 2, 3};
  r.state.angular_velocity = {0, 0, 0.5};
  r.state.buttons = 1;
  const auto g = ground_truth(r);
  CHECK(g.camera_id == "imu");
  CHECK(g.time_ns == 1'234'567'890);
  CHECK(g.frame_index == 42);
  REQUIRE(g.tip);
  CHECK(g.tip->y() == -0.2);
  REQUIRE(g.orientation);
  CHECK(g.orientation->w() == doctest::Approx(std::cos(0.15)));
  CHECK(g.orientation->z() == doctest::Approx(std::sin(0.15)));
  CHECK(g.velocity->z() == 3);
  CHECK(g.angular_velocity->z() == 0.5);
  CHECK(g.leds.size() == r.state.leds().size());
  CHECK(g.drawing);
  r.state.buttons = 2;
  CHECK_FALSE(ground_truth(r).drawing);
}

namespace {
std::int64_t mono_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}
}  // namespace

// A host that writes BT_STOP and closes its end at once (the driver's clean stop): the byte is in
// the pty before the hang-up, so the pen must act on it — even when the simulator's periodic
// service() notices the hang-up before the fd's readable callback runs (the order that lost the
// byte under ASan in test_pen_link). The simulator is driven as in node mode: on_readable() only
// while the fd is watched (between the fd_opened and fd_closed hooks).
TEST_CASE("pen simulator: BT_STOP written just before the host closes is never lost (50 write-and-close rounds)") {
  const std::string log =
      (std::filesystem::temp_directory_path() / ("fires-pen-sim-stop-" + std::to_string(::getpid()) + ".jsonl"))
          .string();
  SimConfig cfg;
  cfg.motion = "static";
  cfg.time_scale = 20;  // the firmware's 1.2 s power-on initialisation in 60 ms
  cfg.log_path = log;
  bool watched = false;
  Simulator::Hooks hooks;
  hooks.fd_opened = [&](int) { watched = true; };
  hooks.fd_closed = [&](int) { watched = false; };
  Simulator sim(cfg, hooks);
  sim.start(mono_ns());
  auto run_for = [&](double seconds, int host_fd) {
    const std::int64_t end = mono_ns() + static_cast<std::int64_t>(seconds * 1e9);
    std::uint8_t sink[4096];
    while (mono_ns() < end) {
      sim.service(mono_ns());
      if (watched) {
        pollfd p{sim.fd(), POLLIN, 0};
        if (::poll(&p, 1, 0) > 0 && (p.revents & POLLIN)) sim.on_readable(mono_ns());
      }
      if (host_fd >= 0)
        while (::read(host_fd, sink, sizeof sink) > 0) {
        }
      ::usleep(500);
    }
  };
  run_for(0.1, -1);        // power-on and initialisation
  REQUIRE(sim.fd() >= 0);  // the pen is on: its pty exists
  const std::string slave = ::ptsname(sim.fd());
  constexpr int kRounds = 50;
  for (int round = 0; round < kRounds; ++round) {
    const int host = ::open(slave.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
    REQUIRE(host >= 0);
    termios t{};
    REQUIRE(::tcgetattr(host, &t) == 0);
    ::cfmakeraw(&t);
    ::cfsetispeed(&t, B230400);
    ::cfsetospeed(&t, B230400);
    ::tcsetattr(host, TCSANOW, &t);
    run_for(0.005, host);  // the simulator sees the host
    REQUIRE(::write(host, "=", 1) == 1);
    run_for(0.01, host);  // streaming
    REQUIRE(::write(host, ":", 1) == 1);
    ::close(host);
    sim.service(mono_ns());  // the hang-up seen first, by the periodic service
    run_for(0.005, -1);
  }
  sim.finish(mono_ns(), "test over");
  int starts = 0, stops = 0, dropped = 0;
  std::ifstream f(log);
  for (std::string line; std::getline(f, line);) {
    if (line.find("\"ev\":\"state\"") == std::string::npos) continue;
    starts += line.find("\"cause\":\"BT_START\"") != std::string::npos;
    stops += line.find("\"cause\":\"BT_STOP\"") != std::string::npos;
    dropped += line.find("\"cause\":\"host disconnected\"") != std::string::npos;
  }
  std::filesystem::remove(log);
  CHECK(sim.summary().commands == 2 * kRounds);
  CHECK(starts == kRounds);
  CHECK(stops == kRounds);
  CHECK(dropped == 0);
}
