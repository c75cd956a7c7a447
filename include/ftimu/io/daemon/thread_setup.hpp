// Scheduling of the daemon's threads (SCHED_FIFO priority, CPU affinity) from
// daemon.threads, and the words for when the system refuses it.
//
// The daemon probes at start-up, on the main thread, what the system allows, so
// that a refusal gives one warning that says why and what to change (instead of
// one errno per thread), and then hands each thread only what will work. The
// threads apply their setting themselves (no allocation, no text).
#pragma once

#include <string>
#include <vector>

#include "ftimu/core/config/daemon_config.hpp"

namespace ftimu::io {

// What the system allows of `wanted`, with a warning per refusal (empty when
// all is granted). Call on the main thread before the threads start.
struct ThreadGrant {
  DaemonThreadConfig granted;
  std::vector<std::string> warnings;
};
ThreadGrant grant_thread_setup(const DaemonThreadConfig& wanted, const std::string& name);

// Applies `t` to the calling thread. Returns 0 or the errno of the first
// refusal (priority first, then affinity). Async-signal-safe in spirit: no heap.
int apply_thread_setup(const DaemonThreadConfig& t) noexcept;

}  // namespace ftimu::io
