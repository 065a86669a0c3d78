// Bad input at the boundary: one clear sentence and exit code 2 for a missing device, a device
// that is not a tty, a missing permission, RFCOMM without an adapter, bad addresses and params;
// the simulator rejects bad options the same way.
#include <doctest/doctest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <sstream>

#include "fires/launch/process.hpp"
#include "fires/runtime/clock.hpp"
#include "fires/test/process.hpp"

using namespace fires;
using namespace fires::runtime;
using namespace fires::launch;
using namespace fires::test;

namespace {

/// Runs the driver alone (no subscribers: it starts at once) with `params`.
RunResult run_driver(const TempDir& dir, const std::string& params, double timeout_s = 20) {
  const std::string g = dir / "driver.yaml";
  write_file(g, "graph: drv\nnodes:\n  - id: driver\n    executable: fires-pen-driver\n    params: {" + params + "}\n");
  return run_capture({bin("fires-pen-driver"), "--graph", g, "--id", "driver", "--namespace", unique_namespace("drv")},
                     timeout_s);
}

/// Lines of the output that report an error.
std::vector<std::string> error_lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream ss(text);
  for (std::string l; std::getline(ss, l);)
    if (l.find("error") != std::string::npos || l.find("failed") != std::string::npos) out.push_back(l);
  return out;
}

}  // namespace

TEST_CASE("a missing device: retries, then one clear line and exit 2") {
  TempDir dir;
  const std::string path = dir / "rfcomm9";
  const auto t0 = now_ns();
  const auto r =
      run_driver(dir, "device: \"" + path + "\", wait_for_device: 0.4, reconnect_min: 0.05, reconnect_max: 0.1");
  const double took = ns_to_s(now_ns() - t0);
  CAPTURE(r.err);
  CHECK(r.exit_code() == 2);
  CHECK(took > 0.35);
  CHECK(took < 5);
  const auto errors = error_lines(r.err);
  REQUIRE(errors.size() == 1);
  CHECK(errors[0].find("pen device " + path + " does not exist") != std::string::npos);
  CHECK(errors[0].find("gave up after waiting 0.4 s") != std::string::npos);
}

TEST_CASE(
    "a missing device: retried without a warning for quiet_wait (the simulator's link comes a moment later), then "
    "one") {
  auto retry_lines = [](const std::string& text) {
    int n = 0;
    std::istringstream ss(text);
    for (std::string l; std::getline(ss, l);) n += l.find("retrying") != std::string::npos ? 1 : 0;
    return n;
  };
  TempDir dir;
  const std::string path = dir / "rfcomm9";
  const auto quiet = run_driver(
      dir, "device: \"" + path + "\", wait_for_device: 0.6, quiet_wait: 1.0, reconnect_min: 0.05, reconnect_max: 0.1");
  CAPTURE(quiet.err);
  CHECK(quiet.exit_code() == 2);
  CHECK(retry_lines(quiet.err) == 0);
  CHECK(error_lines(quiet.err).size() == 1);  // still the clear error when it never appears
  const auto warned = run_driver(
      dir, "device: \"" + path + "\", wait_for_device: 0.6, quiet_wait: 0.1, reconnect_min: 0.05, reconnect_max: 0.1");
  CAPTURE(warned.err);
  CHECK(warned.exit_code() == 2);
  CHECK(retry_lines(warned.err) == 1);  // one line per distinct problem after the quiet time
}

TEST_CASE("a device that is not a tty fails at once with exit 2") {
  TempDir dir;
  write_file(dir / "plain", "not a serial port");
  const auto r = run_driver(dir, "device: \"" + (dir / "plain") + "\"");
  CAPTURE(r.err);
  CHECK(r.exit_code() == 2);
  const auto errors = error_lines(r.err);
  REQUIRE(errors.size() == 1);
  CHECK(errors[0].find("is not a serial port (not a tty)") != std::string::npos);
}

TEST_CASE("a device without permission fails at once with exit 2") {
  if (::geteuid() == 0) {
    MESSAGE("skipped: running as root, which bypasses file permissions");
    return;
  }
  TempDir dir;
  write_file(dir / "locked", "");
  ::chmod((dir / "locked").c_str(), 0);
  const auto r = run_driver(dir, "device: \"" + (dir / "locked") + "\"");
  CHECK(r.exit_code() == 2);
  const auto errors = error_lines(r.err);
  REQUIRE(errors.size() == 1);
  CHECK(errors[0].find("no permission to open pen device") != std::string::npos);
}

TEST_CASE("RFCOMM: the BlueZ path runs up to a clear error when there is no adapter or no kernel support") {
  TempDir dir;
  const auto r = run_driver(dir, "bdaddr: \"00:11:22:33:44:55\", channel: 1");
  CAPTURE(r.err);
  const auto errors = error_lines(r.err);
  // On a machine with Bluetooth the connect is attempted and the pen does not answer; here
  // (containers, CI) the socket or the adapter is missing. Either way: one sentence, exit 2,
  // naming the address.
  CHECK(r.exit_code() == 2);
  REQUIRE(errors.size() == 1);
  CHECK(errors[0].find("00:11:22:33:44:55") != std::string::npos);
  const bool explained = errors[0].find("no Bluetooth support") != std::string::npos ||
                         errors[0].find("no Bluetooth adapter") != std::string::npos ||
                         errors[0].find("no usable Bluetooth adapter") != std::string::npos ||
                         errors[0].find("gave up after waiting") != std::string::npos;
  CHECK(explained);
}

TEST_CASE("bad parameters are rejected with one sentence and exit 2") {
  TempDir dir;
  auto check = [&](const std::string& params, const std::string& want) {
    const auto r = run_driver(dir, params);
    CAPTURE(params);
    CAPTURE(r.err);
    CHECK(r.exit_code() == 2);
    CHECK(r.err.find(want) != std::string::npos);
  };
  check("bdaddr: \"zz:11\"", "bdaddr 'zz:11' is not a Bluetooth address");
  check("device: /dev/null, bdaddr: \"00:11:22:33:44:55\"", "set exactly one of device");
  check("", "set exactly one of device");
  check("device: /dev/null, accel_axes: \"+x+x+z\"", "axis map '+x+x+z' must be three signed distinct axes");
  check("device: /dev/null, button_actions: [stroke, fly]", "unknown action 'fly'");
  check("device: /dev/null, rate_hz: 0", "rate_hz must be > 0");
}

TEST_CASE("the simulator rejects bad options with one sentence and exit 2; --help exits 0") {
  auto r = run_capture({bin("fires-pen-sim"), "--rate-hz", "fast"}, 10);
  CHECK(r.exit_code() == 2);
  CHECK(r.err == "fires-pen-sim: --rate-hz: 'fast' is not a valid double\n");
  r = run_capture({bin("fires-pen-sim"), "--motion", "/nonexistent/m.yaml"}, 10);
  CHECK(r.exit_code() == 2);
  CHECK(r.err.find("cannot read the trajectory file") != std::string::npos);
  r = run_capture({bin("fires-pen-sim"), "--drop-rate", "2"}, 10);
  CHECK(r.exit_code() == 2);
  CHECK(r.err.find("fault rates must be in [0, 1]") != std::string::npos);
  r = run_capture({bin("fires-pen-sim"), "--bogus"}, 10);
  CHECK(r.exit_code() == 2);
  r = run_capture({bin("fires-pen-sim"), "--help"}, 10);
  CHECK(r.exit_code() == 0);
  CHECK(r.out.find("--idle-timeout") != std::string::npos);
  r = run_capture({bin("fires-pen-driver"), "--help"}, 10);
  CHECK(r.exit_code() == 0);
  CHECK(r.out.find("bdaddr") != std::string::npos);
}
