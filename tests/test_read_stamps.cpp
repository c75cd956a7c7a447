// stamp_read: the samples of one serial read get their sampling times back from
// the boards' own clocks, so that a late read loses no sample in the pairer.
#include <catch2/catch.hpp>

#include <array>

#include "ftimu/core/read_stamps.hpp"

using namespace ftimu;

namespace {
constexpr std::int64_t kMs = 1'000'000;

std::array<ReadSample, 3> chunk_at(std::uint64_t first_us, std::uint64_t step_us) {
  std::array<ReadSample, 3> c{};
  for (std::size_t k = 0; k < c.size(); ++k) c[k].device_time_us = first_us + k * step_us;
  return c;
}
}  // namespace

TEST_CASE("read stamps: a read of three frames stamps them a device period apart",
          "[read_stamps]") {
  auto c = chunk_at(7'000'000, 5000);  // 200 Hz board, 7 s after its boot
  const ReadStamps st = stamp_read(c, 1000 * kMs, 980 * kMs);
  CHECK(c[2].sample.t_ns == 1000 * kMs);  // the newest at the read's time
  CHECK(c[1].sample.t_ns == 995 * kMs);
  CHECK(c[0].sample.t_ns == 990 * kMs);
  CHECK(st.last_ns == 1000 * kMs);
  CHECK(st.clamped == 0);
  CHECK(st.device_times_used);
}

TEST_CASE("read stamps: one frame per read takes the read's time", "[read_stamps]") {
  std::array<ReadSample, 1> c{};
  c[0].device_time_us = 42;
  const ReadStamps st = stamp_read(c, 10 * kMs, 5 * kMs);
  CHECK(c[0].sample.t_ns == 10 * kMs);
  CHECK(st.last_ns == 10 * kMs);
  CHECK_FALSE(st.device_times_used);
}

TEST_CASE("read stamps: time never goes back past the previous read", "[read_stamps]") {
  // The previous read already stamped 994 ms: the chunk's oldest would be 990 ms.
  auto c = chunk_at(0, 5000);
  const ReadStamps st = stamp_read(c, 1000 * kMs, 994 * kMs);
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
  const ReadStamps st = stamp_read(c, 1000 * kMs, 0);
  CHECK_FALSE(st.device_times_used);
  CHECK(c[0].sample.t_ns == 1000 * kMs);
  CHECK(c[1].sample.t_ns == 1000 * kMs + 1000);
  CHECK(c[2].sample.t_ns == 1000 * kMs + 2000);
  CHECK(st.clamped == 2);
}

TEST_CASE("read stamps: a chunk spanning more than the limit is not trusted", "[read_stamps]") {
  auto c = chunk_at(0, 2'000'000);  // 2 s apart: a device clock jump, not a late read
  const ReadStamps st = stamp_read(c, 10'000 * kMs, 0);
  CHECK_FALSE(st.device_times_used);
  CHECK(c[0].sample.t_ns == 10'000 * kMs);
}
