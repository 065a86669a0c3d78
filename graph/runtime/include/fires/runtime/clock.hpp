// fires/runtime/clock.hpp — the one clock of the system: CLOCK_MONOTONIC nanoseconds (docs/architecture.md §4).
#pragma once

#include <cstdint>
#include <ctime>

namespace fires::runtime {

/// Current CLOCK_MONOTONIC time in nanoseconds.
inline std::int64_t now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

inline double ns_to_s(std::int64_t ns) { return static_cast<double>(ns) * 1e-9; }
inline std::int64_t s_to_ns(double s) { return static_cast<std::int64_t>(s * 1e9); }

}  // namespace fires::runtime
