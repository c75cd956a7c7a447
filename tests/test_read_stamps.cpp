// stamp_read: the samples of one serial read get their sampling times back from
// the boards' own clocks, so that a late read loses no sample in the pairer and
// moves no stamp.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>

#include "ftimu/core/protocol/read_stamps.hpp"

using namespace ftimu;

namespace {
constexpr std::int64_t kMs = 1'000'000;

template <std::size_t K = 3>
std::array<ReadSample, K> chunk_at(std::uint64_t first_us, std::uint64_t step_us) {
  std::array<ReadSample, K> c{};
  for (std::size_t k = 0; k < c.size(); ++k) c[k].device_time_us = first_us + k * step_us;
  return c;
}

ReadClock clock_after(std::int64_t last_ns) {
  ReadClock clock;
  clock.last_ns = last_ns;
  return clock;
}
}  // namespace

TEST_CASE("read stamps: a read of three frames stamps them a device period apart",
          "[read_stamps]") {
  auto c = chunk_at(7'000'000, 5000);  // 200 Hz board, 7 s after its boot
  ReadClock clock = clock_after(980 * kMs);
  const ReadStamps st = stamp_read(c, 1000 * kMs, clock);
  CHECK(c[2].sample.t_ns == 1000 * kMs);  // the first read: the newest at the read's time
  CHECK(c[1].sample.t_ns == 995 * kMs);
  CHECK(c[0].sample.t_ns == 990 * kMs);
  CHECK(clock.last_ns == 1000 * kMs);
  CHECK(clock.locked);
  CHECK(st.clamped == 0);
  CHECK(st.device_times_used);
  CHECK_FALSE(st.relocked);
}

TEST_CASE("read stamps: the first frame of a link takes the read's time", "[read_stamps]") {
  std::array<ReadSample, 1> c{};
  c[0].device_time_us = 42;
  ReadClock clock = clock_after(5 * kMs);
  stamp_read(c, 10 * kMs, clock);
  CHECK(c[0].sample.t_ns == 10 * kMs);
  CHECK(clock.last_ns == 10 * kMs);
}

TEST_CASE("read stamps: a late read moves no stamp, a prompter one sets the offset",
          "[read_stamps]") {
  // Two frames per read every 10 ms, 0.5 ms after the newest was sampled, except
  // that every fifth read comes 6 ms late and the 13th 0.2 ms after its sample.
  ReadClock clock;
  for (int k = 0; k < 40; ++k) {
    auto c = chunk_at<2>(1'000'000 + 10'000 * static_cast<std::uint64_t>(k), 5000);
    const std::int64_t sampled_ns =
        50 * kMs + static_cast<std::int64_t>(c[1].device_time_us) * 1000;
    const std::int64_t delay = k == 13 ? kMs / 5 : (k % 5 == 4 ? 6 * kMs : kMs / 2);
    const ReadStamps st = stamp_read(c, sampled_ns + delay, clock);
    INFO("read " << k);
    CHECK(st.clamped == 0);
    CHECK(c[1].sample.t_ns - c[0].sample.t_ns == 5 * kMs);  // the boards' own spacing
    // Never before the sample, never after the read, and late by no more than the
    // least delay (0.5 ms; 0.2 ms once read 13 showed it) plus one leak (1 % of the
    // up to 16 ms since the previous read): stamping by the read's time put the late
    // reads 6 ms late.
    const std::int64_t late = c[1].sample.t_ns - sampled_ns;
    CHECK(late >= (k < 13 ? kMs / 2 : kMs / 5));
    CHECK(late <= std::min(delay, kMs / 2 + kMs / 5));
  }
}

TEST_CASE("read stamps: a board clock 0.5 % slow is followed", "[read_stamps]") {
  ReadClock clock;
  for (int k = 0; k < 6000; ++k) {  // 60 s, one frame per 10 ms read
    std::array<ReadSample, 1> c{};
    c[0].device_time_us = static_cast<std::uint64_t>(k) * 9950;  // 0.5 % slow
    const std::int64_t read_ns = static_cast<std::int64_t>(k) * 10 * kMs + kMs / 2;
    const ReadStamps st = stamp_read(c, read_ns, clock);
    REQUIRE_FALSE(st.relocked);
    CHECK(c[0].sample.t_ns <= read_ns);
    CHECK(c[0].sample.t_ns >= read_ns - kMs / 10);  // within 0.1 ms of the read
  }
}

TEST_CASE("read stamps: a board that restarts its clock is measured afresh", "[read_stamps]") {
  ReadClock clock;
  auto before = chunk_at(60'000'000, 5000);
  stamp_read(before, 100 * kMs, clock);
  auto after = chunk_at(20'000, 5000);  // rebooted: device time from zero again
  const ReadStamps st = stamp_read(after, 300 * kMs, clock);
  CHECK(st.relocked);
  CHECK(st.clock_jumped);  // the daemon logs it
  CHECK(st.clamped == 0);
  CHECK(after[2].sample.t_ns == 300 * kMs);
  CHECK(after[0].sample.t_ns == 290 * kMs);
}

TEST_CASE("read stamps: a link silent for seconds is measured afresh, and is no clock jump",
          "[read_stamps]") {
  ReadClock clock;
  auto before = chunk_at(60'000'000, 5000);
  stamp_read(before, 100 * kMs, clock);
  auto after = chunk_at(63'000'000, 5000);  // 3 s later on both clocks
  const ReadStamps st = stamp_read(after, 3100 * kMs, clock);
  CHECK(st.relocked);
  CHECK_FALSE(st.clock_jumped);
  auto first = chunk_at(1000, 5000);
  ReadClock fresh;
  CHECK_FALSE(stamp_read(first, 100 * kMs, fresh).clock_jumped);  // a first lock
}

TEST_CASE("read stamps: time never goes back past the previous read", "[read_stamps]") {
  // The previous read already stamped 994 ms: the chunk's oldest would be 990 ms.
  auto c = chunk_at(0, 5000);
  ReadClock clock = clock_after(994 * kMs);
  const ReadStamps st = stamp_read(c, 1000 * kMs, clock);
  CHECK(c[0].sample.t_ns == 994 * kMs + 1000);  // 1 µs after, counted
  CHECK(c[1].sample.t_ns == 995 * kMs);
  CHECK(c[2].sample.t_ns == 1000 * kMs);
  CHECK(st.clamped == 1);
}

TEST_CASE("read stamps: device times that do not increase are not trusted", "[read_stamps]") {
  // A board clock that restarted mid-chunk (its reset): the read's time, 1 µs apart.
  std::array<ReadSample, 3> c{};
  c[0].device_time_us = 9'000'000;
  c[1].device_time_us = 100;
  c[2].device_time_us = 5100;
  ReadClock clock;
  const ReadStamps st = stamp_read(c, 1000 * kMs, clock);
  CHECK_FALSE(st.device_times_used);
  CHECK_FALSE(clock.locked);
  CHECK(c[0].sample.t_ns == 1000 * kMs);
  CHECK(c[1].sample.t_ns == 1000 * kMs + 1000);
  CHECK(c[2].sample.t_ns == 1000 * kMs + 2000);
  CHECK(st.clamped == 2);
}

TEST_CASE("read stamps: a chunk spanning more than the limit is not trusted", "[read_stamps]") {
  auto c = chunk_at(0, 2'000'000);  // 2 s apart: a device clock jump, not a late read
  ReadClock clock;
  const ReadStamps st = stamp_read(c, 10'000 * kMs, clock);
  CHECK_FALSE(st.device_times_used);
  CHECK(c[0].sample.t_ns == 10'000 * kMs);
}
