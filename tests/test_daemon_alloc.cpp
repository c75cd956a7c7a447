// Issue 7's proof that the real-time path does not touch the heap: a minute of
// flight through the daemon's real threads (both readers with their UKFs, the
// voter with automata and UDP output), with the events that exercise the rare
// paths (a gyro fault and its isolation, an unplugged and replugged IMU, a
// reload of the thresholds, the warm state published), counting every operator new made on a reader
// or voter thread after start-up. The housekeeping thread formats log text and may allocate; it is
// not counted.
#include <catch2/catch.hpp>

#include <filesystem>

#include "alloc_counter.hpp"
#include "daemon_harness.hpp"

using namespace ftimu;
using ftimu::test::DaemonHarness;

TEST_CASE("daemon e2e: a minute of flight allocates nothing on the real-time threads",
          "[daemon_e2e]") {
  sim::Scenario s;
  s.duration = 60.0;
  s.seed = 11;
  s.faults.push_back(sim::parse_fault("imu=2,sensor=gyro,axis=y,type=bias,t=20,value=0.4"));
  DaemonHarness h(VoteMode::kDuplex, ImuProtocol::kMavlink, s);
  h.config().daemon.mavlink.enabled = true;  // the MAVLink output path too
  h.config().daemon.mavlink.port = 9;        // discard: nobody listens
  // The warm state's publishing on the reader and voter threads too (the file is the
  // housekeeping thread's).
  h.config().daemon.state.path = h.dir().file("state");
  std::uint64_t at_start = 0;
  Config reloaded;
  const io::EmulatorStats st = h.run(1.0, [&](io::EmuStep& step) {
    if (step.k == 200) {  // 1 s: start-up is over
      test::watch_realtime_threads(true);
      at_start = test::realtime_allocation_count();
    }
    if (step.k == 6000) h.link(0).unplug();  // 30 s
    if (step.k == 6400) h.link(0).replug();  // 32 s
    if (step.k == 8000) {                    // 40 s: a live reload of every tuning
      reloaded = h.daemon().config();
      reloaded.fdir.gyro.alert_threshold *= 1.5;
      reloaded.filter.accel_gate *= 1.1;
      reloaded.daemon.log_level = "debug";  // the harness logs the acknowledgements
      const io::ReloadReport r = h.daemon().reload(reloaded);
      CHECK(r.pending.empty());
    }
  });
  const std::uint64_t during = test::realtime_allocation_count() - at_start;
  test::watch_realtime_threads(false);
  const std::vector<test::Received> rx = h.received();
  INFO(h.log_text() << h.daemon().stats_line());
  CHECK(st.steps == 12001);
  CHECK(rx.size() > 11000);  // the flight went through (the unplug costs some)
  CHECK(h.daemon().link(0).losses.load() == 1);
  CHECK(h.log_text().find("applied reload 1") != std::string::npos);
  CHECK(during == 0);
  CHECK(std::filesystem::file_size(h.dir().file("state")) == kWarmStateSize);
  // The IMUs stream at daemon.sample_rate: no rate warning (in the minute's 12 windows).
  CHECK(h.log_text().find("streams at") == std::string::npos);
}

TEST_CASE("alloc counter: counts what a thread named as the daemon's RT threads allocates",
          "[alloc]") {
  auto allocate_on = [](const char* name) {
    std::thread t([name] {
      ::pthread_setname_np(::pthread_self(), name);
      auto* volatile p = new int(1);
      delete p;
    });
    t.join();
  };
  test::watch_realtime_threads(true);
  const std::uint64_t before = test::realtime_allocation_count();
  allocate_on("ftimud-voter");
  const std::uint64_t after_voter = test::realtime_allocation_count();
  allocate_on("ftimud-imu2");
  const std::uint64_t after_reader = test::realtime_allocation_count();
  allocate_on("ftimud-house");
  allocate_on("other");
  const std::uint64_t after_others = test::realtime_allocation_count();
  test::watch_realtime_threads(false);
  CHECK(after_voter == before + 1);
  CHECK(after_reader == after_voter + 1);
  CHECK(after_others == after_reader);
}
