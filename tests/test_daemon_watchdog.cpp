// The systemd watchdog of the daemon: WATCHDOG=1 is sent at half the
// interval only while every real-time thread goes round its loop, so a thread
// frozen on purpose (the daemon's fault-injection hook) stops the pings until
// it runs again, and the log names the thread.
#include <catch2/catch.hpp>

#include <algorithm>

#include "daemon_harness.hpp"
#include "notify_socket.hpp"

using namespace ftimu;
using ftimu::test::DaemonHarness;

namespace {

std::size_t count_in(const std::vector<std::int64_t>& t, std::int64_t from, std::int64_t to) {
  return static_cast<std::size_t>(
      std::count_if(t.begin(), t.end(), [&](std::int64_t x) { return x >= from && x < to; }));
}

std::size_t occurrences(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

void frozen_thread_starves_the_watchdog(int thread, const std::string& name) {
  test::TempDir dir;
  test::NotifySocket sd(dir.file("notify"));
  sim::Scenario s;
  s.duration = 3.5;
  s.seed = 3;
  DaemonHarness h(VoteMode::kDuplex, ImuProtocol::kMavlink, s);
  // WatchdogSec=200ms: pings due every 100 ms.
  h.set_notifier(std::make_shared<io::SdNotifier>(sd.path(), 200'000'000));
  constexpr std::int64_t kFreeze = 1'000'000'000;
  std::int64_t frozen_at = 0;
  h.run(1.0, [&](io::EmuStep& step) {
    if (step.k == 200) {  // 1 s into the flight
      frozen_at = io::monotonic_ns();
      h.daemon().freeze_thread(thread, kFreeze);
    }
  });
  const std::vector<std::int64_t> pings = sd.times_of("WATCHDOG=1");
  const std::vector<std::int64_t> ready = sd.times_of("READY=1");
  INFO(h.log_text());
  REQUIRE(frozen_at > 0);
  REQUIRE(ready.size() == 1);
  // Fed while all runs: about 10 pings in the second before the freeze.
  CHECK(count_in(pings, frozen_at - 1'000'000'000, frozen_at) >= 7);
  // The freeze starts at the thread's next heartbeat (<= 50 ms) and the first
  // check after it may still see the last beats (<= 100 ms): from then on, none.
  CHECK(count_in(pings, frozen_at + 250'000'000, frozen_at + kFreeze - 50'000'000) == 0);
  // And fed again once it runs.
  CHECK(count_in(pings, frozen_at + kFreeze + 250'000'000, frozen_at + kFreeze + 1'250'000'000) >=
        7);
  const std::string log = h.log_text();
  CHECK(log.find("watchdog not fed: " + name + " (no heartbeat for ") != std::string::npos);
  CHECK(log.find("every thread runs again: watchdog fed") != std::string::npos);
  // Only the freeze starves it: not the start-up, before the threads first ran.
  CHECK(occurrences(log, "watchdog not fed") == 1);
  CHECK(sd.times_of("STOPPING=1").size() == 1);
}

}  // namespace

TEST_CASE("daemon e2e: a frozen voter thread stops the watchdog pings until it runs again",
          "[daemon_e2e]") {
  frozen_thread_starves_the_watchdog(2, "voter thread");
}

TEST_CASE("daemon e2e: a frozen reader thread stops the watchdog pings until it runs again",
          "[daemon_e2e]") {
  frozen_thread_starves_the_watchdog(1, "reader thread of imu 2");
}
