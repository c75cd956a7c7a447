// One IMU's recent compared readings (reading_history.hpp): which frame is read for an
// instant a lag earlier, and the magnetometer's nearest sample.
#include <catch2/catch.hpp>

#include "ftimu/core/fdir/reading_history.hpp"

using namespace ftimu;
using detail::ReadingHistory;

namespace {

constexpr std::int64_t kPeriod = 5'000'000;  // 200 Hz

// Frames 0..n-1 at k·kPeriod, each reading k on every axis; a magnetometer every other.
ReadingHistory frames(int n) {
  ReadingHistory h;
  for (int k = 0; k < n; ++k) {
    const Vec3 v = Vec3::Constant(k);
    const Vec3 m = Vec3::Constant(100 + k);
    h.push(k * kPeriod, v, v, k % 2 == 0 ? &m : nullptr);
  }
  return h;
}

}  // namespace

TEST_CASE("reading history: less than surely a period back reads the latest frame",
          "[reading_history]") {
  const ReadingHistory h = frames(10);
  const std::int64_t newest = 9 * kPeriod;
  CHECK(h.frame_for(newest - 4'000'000, 4'000'000) == 0);
  // 7 ms back but known only to ±2 ms: not surely a period.
  CHECK(h.frame_for(newest - 7'000'000, 3'000'000) == 0);
  // Surely a period back: the nearest frame, one back.
  CHECK(h.frame_for(newest - 7'000'000, 5'000'000) == 1);
}

TEST_CASE("reading history: a lag of whole periods reads that many frames back",
          "[reading_history]") {
  const ReadingHistory h = frames(10);
  const std::int64_t newest = 9 * kPeriod;
  const int k = h.frame_for(newest - 10'000'000, 9'000'000);
  CHECK(k == 2);
  Vec3 v;
  REQUIRE(h.at(Sensor::kGyro, k, v));
  CHECK(v.x() == 7.0);
  REQUIRE(h.at(Sensor::kAccel, k, v));
  CHECK(v.y() == 7.0);
  // 12 ms back: the nearest frame is 10 ms back; 13 ms: 15 ms back.
  CHECK(h.frame_for(newest - 12'000'000, 11'000'000) == 2);
  CHECK(h.frame_for(newest - 13'000'000, 12'000'000) == 3);
}

TEST_CASE("reading history: the magnetometer reads its sample nearest the frame",
          "[reading_history]") {
  const ReadingHistory h = frames(10);  // magnetometer on frames 0, 2, 4, 6, 8
  Vec3 m;
  REQUIRE(h.at(Sensor::kMag, 0, m));  // frame 9: the nearest is frame 8
  CHECK(m.x() == 108.0);
  REQUIRE(h.at(Sensor::kMag, 2, m));  // frame 7: 6 and 8 as near, the later one
  CHECK(m.x() == 108.0);
  REQUIRE(h.at(Sensor::kMag, 3, m));  // frame 6 itself
  CHECK(m.x() == 106.0);
}

TEST_CASE("reading history: an empty or magnetometer-less history reads nothing",
          "[reading_history]") {
  ReadingHistory h;
  Vec3 v;
  CHECK_FALSE(h.at(Sensor::kGyro, 0, v));
  CHECK(h.frame_for(0, 0) == 0);
  h.push(0, Vec3::Ones(), Vec3::Ones(), nullptr);
  CHECK(h.at(Sensor::kGyro, 0, v));
  CHECK_FALSE(h.at(Sensor::kMag, 0, v));
  CHECK_FALSE(h.at(Sensor::kGyro, 1, v));
  h.clear();
  CHECK_FALSE(h.at(Sensor::kGyro, 0, v));
}

TEST_CASE("reading history: it keeps its last 64 frames", "[reading_history]") {
  const ReadingHistory h = frames(100);
  CHECK(h.size() == ReadingHistory::kSize);
  Vec3 v;
  REQUIRE(h.at(Sensor::kGyro, ReadingHistory::kSize - 1, v));
  CHECK(v.x() == 100.0 - ReadingHistory::kSize);
  // An instant older than all of them reads the oldest kept.
  CHECK(h.frame_for(0, 99 * kPeriod) == ReadingHistory::kSize - 1);
}
