#include "fires/runtime/log.hpp"

#include <cstdlib>

#include <spdlog/sinks/stdout_sinks.h>

namespace fires::runtime {

std::shared_ptr<spdlog::logger> make_logger(const std::string& node_id, const std::string& level) {
  auto sink = std::make_shared<spdlog::sinks::stderr_sink_mt>();
  auto logger = std::make_shared<spdlog::logger>(node_id, sink);
  if (std::getenv("FIRES_LAUNCHED"))
    logger->set_pattern("%l: %v");
  else
    logger->set_pattern("%H:%M:%S.%e [%n] %l: %v");
  logger->set_level(spdlog::level::from_str(level));
  logger->flush_on(spdlog::level::trace);
  return logger;
}

bool RateLimiter::allow(const std::string& key, std::int64_t now, std::uint64_t* suppressed) {
  auto& e = entries_[key];
  if (e.seen && now - e.last < interval_ns_) {
    ++e.skipped;
    return false;
  }
  if (suppressed) *suppressed = e.skipped;
  e.seen = true;
  e.last = now;
  e.skipped = 0;
  return true;
}

}  // namespace fires::runtime
