// Test harness for the pen: runs the real fires-pen-sim process and the real fires-pen-driver
// node on a pty, collects what the driver publishes in an in-process sink node, and reads the
// simulator's ground-truth log.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "fires/runtime/clock.hpp"
#include "fires/runtime/node.hpp"
#include "fires/test/process.hpp"

namespace fires::test::pen {

/// The simulator's ground-truth log, split by event kind.
struct TruthLog {
  std::vector<nlohmann::json> imu, buttons, states, commands, links, host, bursts, discards, other;
  nlohmann::json start, summary;
  /// Loads PATH (JSON lines). Fails the test when missing or malformed.
  static TruthLog load(const std::string& path);
  /// IMU records by sample number n.
  const nlohmann::json* imu_n(std::uint64_t n) const;
};

std::array<std::int16_t, 3> raw3(const nlohmann::json& j);

/// What the driver published.
struct Collected {
  std::mutex mu;
  std::vector<std::unique_ptr<msgs::ImuSampleT>> imu;
  std::vector<std::unique_ptr<msgs::PenEventT>> events;
  std::vector<std::unique_ptr<msgs::PenLinkStatsT>> link;
  std::atomic<std::size_t> imu_count{0};
  std::atomic<std::uint32_t> session{0};
  std::atomic<std::uint64_t> last_index{0};
  std::atomic<std::size_t> session_count{0};  // samples of the current session
};

/// Simulator + driver + sink. Start order: sim, driver, sink.
class PenRig {
 public:
  /// sim_args: extra fires-pen-sim options; driver_params: YAML flow-map entries ("rate_hz: 1000").
  PenRig(std::vector<std::string> sim_args, const std::string& driver_params);
  ~PenRig();

  /// Waits until `pred()` holds (checked every 10 ms) or timeout; false on timeout.
  template <class Pred>
  bool wait_until(Pred pred, double timeout_s) {
    const auto end = runtime::now_ns() + static_cast<std::int64_t>(timeout_s * 1e9);
    while (runtime::now_ns() < end) {
      if (pred()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return pred();
  }
  /// Stops the driver cleanly (SIGTERM: it sends BT_STOP), then the sink, then the simulator;
  /// returns the exit codes (driver, sim) and loads the log.
  void stop();
  int driver_exit = -1, sim_exit = -1;
  std::string driver_output, sim_output;

  Collected got;
  TruthLog truth;
  TempDir dir;
  std::string link, log;

 private:
  std::unique_ptr<Running> sim_, driver_;
  std::unique_ptr<runtime::Node> sink_;
  std::thread sink_thread_;
  bool stopped_ = false;
};

}  // namespace fires::test::pen
