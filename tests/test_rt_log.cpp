// RT log ring: records cross threads in order, a full ring drops and counts
// instead of blocking, posting allocates nothing, and every code has a text.
#include <catch2/catch.hpp>

#include <thread>
#include <vector>

#include "alloc_counter.hpp"
#include "ftimu/io/daemon/rt_log.hpp"

using namespace ftimu::io;

TEST_CASE("rt log: records from a producer thread arrive in order", "[rt_log]") {
  RtLog log(2);
  constexpr int kCount = 20000;
  std::vector<std::int64_t> got;
  std::uint64_t refused = 0;
  std::thread producer([&] {
    for (int i = 0; i < kCount;) {
      if (log.channel(1).post(RtLogCode::kLinkSilent, RtLogLevel::kWarn, 1, i)) {
        ++i;
      } else {
        ++refused;  // full: the producer chose to retry (an RT thread would move on)
      }
    }
  });
  while (got.size() < static_cast<std::size_t>(kCount))
    log.drain([&](const RtLogRecord& r) { got.push_back(r.a); });
  producer.join();
  for (int i = 0; i < kCount; ++i) REQUIRE(got[static_cast<std::size_t>(i)] == i);
  CHECK(log.dropped() == refused);
}

TEST_CASE("rt log: a full ring drops and counts, never blocks", "[rt_log]") {
  RtLogChannel c;
  std::size_t accepted = 0;
  for (std::size_t i = 0; i < RtLogChannel::kCapacity + 100; ++i)
    accepted +=
        c.post(RtLogCode::kFrameRingFull, RtLogLevel::kWarn, 0, static_cast<std::int64_t>(i));
  CHECK(accepted == RtLogChannel::kCapacity);
  CHECK(c.dropped() == 100);
  std::int64_t first = -1;
  std::size_t n = c.drain([&](const RtLogRecord& r) {
    if (first < 0) first = r.a;
  });
  CHECK(n == RtLogChannel::kCapacity);
  CHECK(first == 0);  // the oldest are kept, the newest dropped
}

TEST_CASE("rt log: posting allocates nothing", "[rt_log]") {
  RtLogChannel c;
  c.post(RtLogCode::kLinkOpened, RtLogLevel::kInfo, 0);  // warm up
  const auto before = ftimu::test::allocation_count();
  for (int i = 0; i < 500; ++i)
    c.post(RtLogCode::kTransition, RtLogLevel::kWarn, 2, 1, (0 << 8) | 3);
  CHECK(ftimu::test::allocation_count() == before);
}

TEST_CASE("rt log: the housekeeping text names what happened", "[rt_log]") {
  RtLogRecord r;
  r.code = RtLogCode::kLinkLost;
  r.imu = 1;
  r.a = 5;  // EIO
  CHECK(format(r) == "imu 2 link lost (Input/output error); reopening");
  r.code = RtLogCode::kTransition;
  r.imu = 2;
  r.a = 1;
  r.b = (1 << 8) | 2;
  CHECK(format(r) == "automaton gyro: alert -> fault (imu 2)");
  // A link automaton names the IMU whose link it watches.
  r.a = 3 | 2 << 8;
  r.b = 0 << 8 | 1;
  r.imu = 0;
  CHECK(format(r) == "automaton link of imu 2: normal -> alert");
  r.code = RtLogCode::kMagDisturbed;
  r.imu = 0;
  r.a = 1;
  CHECK_THAT(format(r), Catch::StartsWith("magnetometers disturbed: every filter of the output "
                                          "rejects its field"));
  r.a = 0;
  CHECK(format(r) == "magnetometers' field back: heading aided");
  r.code = RtLogCode::kTransition;
  // A transition the preflight check made says so (EventCause << 16).
  r.a = 0 | 1 << 16;
  r.b = (1 << 8) | 2;
  r.imu = 2;
  CHECK(format(r) ==
        "automaton accel: alert -> fault (imu 2): preflight check, at rest a part "
        "reads beyond its type's tolerance");
  r.code = RtLogCode::kLinkOpenFailed;
  r.imu = 0;
  r.a = 2;
  r.b = 400;
  CHECK(format(r) == "imu 1 cannot open device (No such file or directory); retry in 400 ms");
  // With the daemon's device paths, the IMU's line names its device.
  CHECK(format(r, {"/dev/imu1", "/dev/imu2"}) ==
        "imu 1 (/dev/imu1) cannot open device (No such file or directory); retry in 400 ms");
  for (int code = 0; code <= static_cast<int>(RtLogCode::kSampleRejected); ++code) {
    r.code = static_cast<RtLogCode>(code);
    CHECK(format(r).find("unknown event") == std::string::npos);
  }
}
