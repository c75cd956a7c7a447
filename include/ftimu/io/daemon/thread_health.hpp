// What the housekeeping thread needs to know of each real-time thread: that it
// is still going round its loop (the heartbeat that gates the systemd
// watchdog), and which live configuration it has applied (acknowledging a
// reload). Also the one fault-injection hook of the daemon: a request to
// freeze the thread for a while, with which the tests prove that a stalled
// thread stops the watchdog pings.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <thread>

namespace ftimu::io {

struct ThreadHealth {
  std::atomic<std::uint64_t> beats{0};              // loop iterations
  std::atomic<std::uint64_t> tuning_generation{0};  // last live configuration applied
  std::atomic<std::int64_t> freeze_request_ns{0};   // fault injection; 0 = none

  // Called by the thread once per loop iteration.
  void beat() noexcept {
    beats.fetch_add(1, std::memory_order_relaxed);
    if (freeze_request_ns.load(std::memory_order_relaxed) != 0) {
      const std::int64_t ns = freeze_request_ns.exchange(0, std::memory_order_relaxed);
      std::this_thread::sleep_for(std::chrono::nanoseconds(ns));
    }
  }
};

}  // namespace ftimu::io
