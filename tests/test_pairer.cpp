// FramePairer: sets by time within the tolerance, a missing IMU never stalls the
// output, stale frames are refused and counted, nothing is allocated.
#include <catch2/catch.hpp>

#include "alloc_counter.hpp"
#include "ftimu/core/fdir/voter.hpp"

using namespace ftimu;

namespace {
ImuFrame frame_at(int imu, std::int64_t t_ns) {
  ImuFrame f;
  f.imu = static_cast<std::uint8_t>(imu);
  f.sample.t_ns = t_ns;
  f.estimate.t_ns = t_ns;
  return f;
}
constexpr std::int64_t kMs = 1'000'000;
}  // namespace

TEST_CASE("pairer: frames within half a period form one set", "[pairer]") {
  FramePairer p(2, PairingConfig{}, 0.005);
  AlignedFrames s;
  REQUIRE(p.push(frame_at(0, 100 * kMs)));
  CHECK_FALSE(p.pop(100 * kMs, s));         // IMU 2 has not reported yet
  REQUIRE(p.push(frame_at(1, 101 * kMs)));  // 1 ms of clock jitter
  REQUIRE(p.pop(101 * kMs, s));
  REQUIRE(s.frame[0]);
  REQUIRE(s.frame[1]);
  CHECK(s.frame[0]->sample.t_ns == 100 * kMs);
  CHECK(s.frame[1]->sample.t_ns == 101 * kMs);
  CHECK(s.t_ns == 100 * kMs + kMs / 2);  // the mean of the set's times
  CHECK_FALSE(p.pop(200 * kMs, s));
}

TEST_CASE("pairer: a row one IMU lacks is a missed sample of that IMU", "[pairer]") {
  FramePairer p(2, PairingConfig{}, 0.005);
  AlignedFrames s;
  p.push(frame_at(0, 0));
  p.push(frame_at(0, 5 * kMs));
  p.push(frame_at(1, 5 * kMs));  // IMU 2 skipped t = 0: it has moved on
  REQUIRE(p.pop(5 * kMs, s));
  CHECK(s.frame[0] != nullptr);
  CHECK(s.frame[1] == nullptr);
  CHECK(s.t_ns == 0);
  REQUIRE(p.pop(5 * kMs, s));
  CHECK(s.frame[0] != nullptr);
  CHECK(s.frame[1] != nullptr);
}

TEST_CASE("pairer: a silent IMU delays a set by max_wait at most", "[pairer]") {
  PairingConfig c;
  c.max_wait_periods = 2.0;  // 10 ms at 200 Hz
  FramePairer p(3, c, 0.005);
  AlignedFrames s;
  p.push(frame_at(0, 50 * kMs));
  p.push(frame_at(2, 50 * kMs));
  CHECK_FALSE(p.pop(59 * kMs, s));
  REQUIRE(p.pop(60 * kMs, s));
  CHECK(s.frame[1] == nullptr);
  CHECK(s.frame[0] != nullptr);
  CHECK(s.frame[2] != nullptr);
  // Too late to join the set already emitted: refused and counted.
  CHECK_FALSE(p.push(frame_at(1, 51 * kMs)));
  CHECK(p.dropped() == 1);
  // Out of order within one IMU: refused.
  REQUIRE(p.push(frame_at(0, 70 * kMs)));
  CHECK_FALSE(p.push(frame_at(0, 65 * kMs)));
  CHECK(p.dropped() == 2);
  // An IMU index beyond the configured count: refused.
  CHECK_FALSE(p.push(frame_at(5, 80 * kMs)));
}

TEST_CASE("pairer: the tolerance follows the sample period, so 1 kHz frames all pair", "[pairer]") {
  // The defaults in seconds were half a period at 200 Hz (2.5 ms): at 1 kHz that
  // refused two frames in three as "too old". In periods they hold at any rate.
  for (const double rate : {100.0, 200.0, 1000.0, 4000.0}) {
    const auto period = static_cast<std::int64_t>(1e9 / rate);
    FramePairer p(2, PairingConfig{}, 1.0 / rate);
    AlignedFrames s;
    int complete = 0;
    for (int k = 0; k < 500; ++k) {
      const std::int64_t t = 1'000'000'000 + k * period;
      REQUIRE(p.push(frame_at(0, t)));
      REQUIRE(p.push(frame_at(1, t + period / 5)));  // a fifth of a period apart
      while (p.pop(t + period / 5, s)) complete += (s.frame[0] && s.frame[1]) ? 1 : 0;
    }
    INFO("rate " << rate);
    CHECK(complete == 500);
    CHECK(p.dropped() == 0);
  }
}

TEST_CASE("pairer: an IMU's next frame that arrives early starts the next set", "[pairer]") {
  // 400 Hz (1.25 ms tolerance): a late writer brings one set at 98.4 ms and the next
  // on time at 99.46 ms. Both IMUs were in the first set: their next frames are the
  // next period's, not late members of the set already gone.
  FramePairer p(2, PairingConfig{}, 0.0025);
  AlignedFrames s;
  constexpr std::int64_t kUs = 1000;
  REQUIRE(p.push(frame_at(0, 98'399 * kUs)));
  REQUIRE(p.push(frame_at(1, 98'434 * kUs)));
  REQUIRE(p.pop(98'500 * kUs, s));
  REQUIRE(p.push(frame_at(0, 99'460 * kUs)));
  REQUIRE(p.push(frame_at(1, 99'527 * kUs)));
  REQUIRE(p.pop(99'600 * kUs, s));
  CHECK(s.frame[0]->sample.t_ns == 99'460 * kUs);
  CHECK(s.frame[1]->sample.t_ns == 99'527 * kUs);
  // A frame not newer than its IMU's newest is refused, popped or not.
  CHECK_FALSE(p.push(frame_at(0, 99'460 * kUs)));
  CHECK(p.dropped() == 1);
}

TEST_CASE("pairer: pointers stay valid until the next pop, buffer is bounded", "[pairer]") {
  FramePairer p(2, PairingConfig{}, 0.005);
  for (int k = 0; k < FramePairer::kCapacity; ++k) REQUIRE(p.push(frame_at(0, k * 5 * kMs)));
  CHECK_FALSE(p.push(frame_at(0, 1000 * kMs)));  // full
  AlignedFrames s;
  REQUIRE(p.pop(1000 * kMs, s));
  const ImuFrame* first = s.frame[0];
  REQUIRE(p.push(frame_at(0, 1000 * kMs)));  // reuses the freed slot
  CHECK(first->sample.t_ns == 0);            // the popped copy is untouched
}

TEST_CASE("pairer: push and pop allocate nothing", "[pairer][alloc]") {
  FramePairer p(3, PairingConfig{}, 0.005);
  AlignedFrames s;
  const auto before = ftimu::test::allocation_count();
  for (int k = 0; k < 2000; ++k) {
    for (int i = 0; i < 3; ++i)
      if (!(i == 2 && k % 7 == 0)) p.push(frame_at(i, k * 5 * kMs));
    while (p.pop(k * 5 * kMs, s)) {
    }
  }
  CHECK(ftimu::test::allocation_count() == before);
}

namespace {
// Frames of two IMUs at their own rates, pushed in time order and popped as the daemon's
// voter does (now = the newest stamp): every frame is paired once, with the nearest
// frame of the other stream when one is within half the shorter period.
struct MixedRun {
  int sets = 0, paired = 0, dropped = 0, missed = 0;
  std::int64_t max_apart = 0, max_wait = 0;
};
MixedRun run_mixed(std::int64_t p0, std::int64_t p1, std::int64_t phase1, double seconds,
                   int lose_every = 0) {
  FramePairer pairer(2, PairingConfig{}, std::array<double, 2>{p0 * 1e-9, p1 * 1e-9});
  MixedRun r;
  AlignedFrames s;
  std::int64_t t0 = 0, t1 = phase1;
  int n0 = 0;
  const auto end = static_cast<std::int64_t>(seconds * 1e9);
  while (t0 < end || t1 < end) {
    const bool first = t0 <= t1;
    const std::int64_t t = first ? t0 : t1;
    if (first) {
      ++n0;
      if (lose_every == 0 || n0 % lose_every != 0) pairer.push(frame_at(0, t));
      t0 += p0;
    } else {
      pairer.push(frame_at(1, t));
      t1 += p1;
    }
    while (pairer.pop(t, s)) {
      ++r.sets;
      r.missed += s.missed[0] + s.missed[1];
      std::int64_t newest = 0;
      for (const ImuFrame* f : s.frame)
        if (f) newest = std::max(newest, f->sample.t_ns);
      r.max_wait = std::max(r.max_wait, t - newest);
      if (s.frame[0] && s.frame[1]) {
        ++r.paired;
        r.max_apart =
            std::max(r.max_apart, std::abs(s.frame[0]->sample.t_ns - s.frame[1]->sample.t_ns));
      }
    }
  }
  r.dropped = static_cast<int>(pairer.dropped());
  return r;
}
}  // namespace

TEST_CASE("pairer: IMUs at different rates pair by their own periods", "[pairer]") {
  SECTION("200 Hz and 250 Hz, 1 ms apart: four frames in five paired, none missed") {
    const MixedRun r = run_mixed(5 * kMs, 4 * kMs, kMs, 10.0);
    CHECK(r.dropped == 0);
    CHECK(r.missed == 0);
    CHECK(r.max_apart <= 2 * kMs);  // half the shorter period
    CHECK(r.paired >= 10 * 200 * 4 / 5 - 1);
    CHECK(r.max_wait <= 2 * kMs);  // a 250 Hz set waits for a 200 Hz frame that joins it
  }
  SECTION("200 Hz and 1 kHz: each 200 Hz frame with its nearest, no fast set waits a period") {
    const MixedRun r = run_mixed(5 * kMs, kMs, kMs / 5, 10.0);
    CHECK(r.dropped == 0);
    CHECK(r.missed == 0);
    CHECK(r.paired >= 10 * 200 - 1);
    CHECK(r.max_apart <= kMs / 5);
    CHECK(r.sets >= 10 * 1000 - 1);  // the last one still waits
    // Only the sets near a 200 Hz frame's expected time wait, until that frame comes
    // (a set of a silent IMU would wait max_wait_periods, 10 ms).
    CHECK(r.max_wait < kMs);
  }
  SECTION("a lost 200 Hz sample beside a 1 kHz stream is one missed sample") {
    const MixedRun r = run_mixed(5 * kMs, kMs, kMs / 5, 10.0, 7);  // every 7th lost
    CHECK(r.missed == 2000 / 7);
    CHECK(r.dropped == 0);
  }
}

TEST_CASE("pairer: at one rate a row one IMU lacks counts one missed sample", "[pairer]") {
  const MixedRun r = run_mixed(5 * kMs, 5 * kMs, kMs, 10.0, 7);
  CHECK(r.missed == 2000 / 7);
  CHECK(r.dropped == 0);
}
