// config/pen-sim.yaml for real: validates, launches both nodes through the launcher, the driver
// publishes decoded samples and link stats, the simulator node publishes ground truth, and
// SIGINT stops everything (the pty link disappears).
#include <doctest/doctest.h>
#include <signal.h>

#include <filesystem>

#include <nlohmann/json.hpp>

#include "fires/launch/process.hpp"
#include "fires/motion/motion.hpp"
#include "fires/test/process.hpp"

using namespace fires;
using namespace fires::launch;
using namespace fires::test;
using nlohmann::json;

TEST_CASE("config/pen-sim.yaml validates, runs, publishes decoded samples and ground truth, stops on SIGINT") {
  auto v = run_capture({bin("fires"), "validate", source("config/pen-sim.yaml")}, 20);
  CAPTURE(v.out + v.err);
  REQUIRE(v.exit_code() == 0);

  TempDir dir;
  const std::string link = dir / "pen.tty";
  const auto ns = unique_namespace("pensim");
  Running launch({bin("fires"), "launch", source("config/pen-sim.yaml"), "--namespace", ns, "--set",
                  "pensim.link=" + link, "--set", "driver.device=" + link, "--set", "pensim.time_scale=4", "--set",
                  "pensim.init_time=0.2"});
  REQUIRE(launch.wait_for_output("graph ready", 20));
  auto r = run_capture({bin("fires"), "tap", "driver/imu", "--once", "--namespace", ns, "--timeout", "10"}, 20);
  CAPTURE(launch.output());
  CAPTURE(r.err);
  REQUIRE(r.exit_code() == 0);
  const auto imu = json::parse(r.out);
  CHECK(imu["type"] == "fires.msgs.ImuSample");
  CHECK(imu["data"]["session"] == 1);
  CHECK(std::abs(imu["data"]["accel"]["x"].get<double>()) < 2 * 9.81);
  // Ground truth follows the shared motion model on the graph's common clock: motion time =
  // (time_ns − graph_start_ns)·time_scale, as a synthetic camera evaluating the same motion uses.
  r = run_capture({bin("fires"), "tap", "pensim/_stats", "--once", "--namespace", ns, "--timeout", "10"}, 20);
  REQUIRE(r.exit_code() == 0);
  const auto epoch = json::parse(r.out)["data"]["graph_start_ns"].get<std::int64_t>();
  CHECK(epoch > 0);
  r = run_capture({bin("fires"), "tap", "pensim/truth", "--once", "--namespace", ns, "--timeout", "10"}, 20);
  REQUIRE(r.exit_code() == 0);
  const auto truth = json::parse(r.out)["data"];
  CHECK(truth["camera_id"] == "imu");
  const double t = static_cast<double>(truth["time_ns"].get<std::int64_t>() - epoch) * 1e-9 * 4;
  const auto want = fires::motion::PenMotion::builtin("figure-eight").at(t);
  const Eigen::Vector3d tip(truth["tip"]["x"].get<double>(), truth["tip"]["y"].get<double>(),
                            truth["tip"]["z"].get<double>());
  CHECK((tip - want.tip).norm() < 1e-6);  // ns rounding of the stamps only
  r = run_capture({bin("fires"), "tap", "driver/link", "--once", "--namespace", ns, "--timeout", "10"}, 20);
  REQUIRE(r.exit_code() == 0);
  const auto st = json::parse(r.out)["data"];
  CHECK(st["connected"] == true);
  CHECK(st["lost_packets"] == 0);
  CHECK(std::filesystem::exists(link));
  launch.signal(SIGINT);
  CHECK(launch.wait_exit(5) == 0);
  CHECK_FALSE(std::filesystem::exists(link));
  // (Both nodes stop at once, so whether the driver's BT_STOP reaches the simulator before its
  // pty closes is a race here; test_pen_link stops the driver first and checks BT_STOP.)
}
