// The daemon's one clock (docs/CONVENTIONS.md: int64 ns of CLOCK_MONOTONIC).
#pragma once

#include <time.h>

#include <cstdint>

namespace ftimu::io {

inline std::int64_t monotonic_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

inline timespec to_timespec(std::int64_t ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(ns % 1'000'000'000);
  return ts;
}

// Sleeps until the absolute CLOCK_MONOTONIC time `t_ns` (restarts on EINTR).
inline void sleep_until_ns(std::int64_t t_ns) {
  const timespec ts = to_timespec(t_ns);
  while (::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) != 0) {
  }
}

}  // namespace ftimu::io
