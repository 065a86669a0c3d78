// fires/runtime/log.hpp — logging with the node id as prefix, and a per-key rate limiter so a
// flood of bad input produces at most one line per second per topic.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>

#include <spdlog/spdlog.h>

namespace fires::runtime {

/// Creates the process logger. When the process runs under `fires launch` (FIRES_LAUNCHED set)
/// the launcher adds time and node id itself, so only the level is printed here.
/// level: "trace", "debug", "info", "warn", "error".
std::shared_ptr<spdlog::logger> make_logger(const std::string& node_id, const std::string& level = "info");

/// Allows an event for a key at most once per interval; counts what it suppressed.
class RateLimiter {
 public:
  explicit RateLimiter(std::int64_t interval_ns = 1'000'000'000) : interval_ns_(interval_ns) {}

  /// True when the caller may log now; `suppressed` receives how many events were skipped since
  /// the last allowed one.
  bool allow(const std::string& key, std::int64_t now, std::uint64_t* suppressed = nullptr);

 private:
  struct Entry {
    std::int64_t last = 0;
    std::uint64_t skipped = 0;
    bool seen = false;
  };
  std::int64_t interval_ns_;
  std::map<std::string, Entry> entries_;
};

}  // namespace fires::runtime
