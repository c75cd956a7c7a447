// Counts heap allocations made through global operator new (defined in
// alloc_counter.cpp, which replaces it for the whole test binary).
#pragma once

#include <cstdint>

namespace ftimu::test {
std::uint64_t allocation_count();

// Allocations made on threads whose name starts with one of the daemon's
// real-time thread names ("ftimud-imu", "ftimud-voter"), counted only while
// watch_realtime_threads(true): looking the name up costs a system call per
// allocation, which the rest of the suite need not pay.
void watch_realtime_threads(bool on);
std::uint64_t realtime_allocation_count();
}  // namespace ftimu::test
