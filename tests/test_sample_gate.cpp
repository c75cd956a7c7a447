// The ingress checks (sample_gate.hpp): what one bad sample may not do.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "ftimu/core/estimation/sample_gate.hpp"

using namespace ftimu;

namespace {

ImuSample sample(std::int64_t k, double gyro_y = 0.1, double period_s = 0.005) {
  ImuSample s;
  s.t_ns = static_cast<std::int64_t>(std::llround(static_cast<double>(k) * period_s * 1e9));
  s.accel = Vec3(0.1, -0.2, -9.8);
  s.gyro = Vec3(0.01, gyro_y, -0.02);
  s.mag = Vec3(20.0, 1.0, 40.0);
  s.mag_valid = true;
  return s;
}

}  // namespace

TEST_CASE("sample gate: a healthy stream passes untouched", "[sample_gate]") {
  SampleGate g;
  for (int k = 0; k < 1000; ++k) {
    ImuSample s = sample(k, 3.0 * std::sin(0.05 * k));  // 3 rad/s swings, 1.9 rad/s² per step
    const ImuSample before = s;
    REQUIRE(g.check(s) == SampleVerdict::kAccepted);
    CHECK(s.mag_valid);
    CHECK(s.gyro == before.gyro);
  }
  CHECK(g.counters().rejected() == 0);
  CHECK(g.counters().mag_dropped == 0);
}

TEST_CASE("sample gate: non-finite and absurd values are refused, by reason", "[sample_gate]") {
  SampleGate g;
  ImuSample s = sample(0);
  REQUIRE(g.check(s) == SampleVerdict::kAccepted);
  s = sample(1);
  s.gyro.y() = std::numeric_limits<double>::quiet_NaN();
  CHECK(g.check(s) == SampleVerdict::kNotFinite);
  s = sample(2);
  s.gyro.y() = 1e30;
  CHECK(g.check(s) == SampleVerdict::kOutOfRange);
  s = sample(3);
  s.accel.x() = 1e30;
  CHECK(g.check(s) == SampleVerdict::kOutOfRange);
  s = sample(4);
  s.accel.z() = -std::numeric_limits<double>::infinity();
  CHECK(g.check(s) == SampleVerdict::kNotFinite);
  CHECK(g.counters().not_finite == 2);
  CHECK(g.counters().out_of_range == 2);
  s = sample(5);
  CHECK(g.check(s) == SampleVerdict::kAccepted);
}

TEST_CASE("sample gate: a bad magnetometer drops only the magnetometer", "[sample_gate]") {
  SampleGate g;
  ImuSample s = sample(0);
  s.mag.x() = 1e30;
  CHECK(g.check(s) == SampleVerdict::kAccepted);
  CHECK_FALSE(s.mag_valid);
  s = sample(1);
  s.mag.z() = std::numeric_limits<double>::quiet_NaN();
  CHECK(g.check(s) == SampleVerdict::kAccepted);
  CHECK_FALSE(s.mag_valid);
  CHECK(g.counters().mag_dropped == 2);
  CHECK(g.counters().rejected() == 0);
}

TEST_CASE("sample gate: a one-sample gyro spike in range is refused, a step that stays is taken",
          "[sample_gate]") {
  SampleGate g;
  ImuSample s;
  for (int k = 0; k < 10; ++k) REQUIRE(g.check(s = sample(k)) == SampleVerdict::kAccepted);
  // 30 rad/s for one frame (in range for a ±2000 °/s part), then back.
  CHECK(g.check(s = sample(10, 30.0)) == SampleVerdict::kGyroStep);
  CHECK(g.check(s = sample(11)) == SampleVerdict::kAccepted);
  CHECK(g.counters().gyro_step == 1);
  // A level that stays (a real step, or a fault the monitor must judge) is taken after
  // max_step_rejects refusals.
  CHECK(g.check(s = sample(12, 30.0)) == SampleVerdict::kGyroStep);
  CHECK(g.check(s = sample(13, 30.0)) == SampleVerdict::kGyroStep);
  CHECK(g.check(s = sample(14, 30.0)) == SampleVerdict::kAccepted);
  CHECK(g.check(s = sample(15, 30.0)) == SampleVerdict::kAccepted);
}

TEST_CASE("sample gate: the gyro step bound grows with the time between samples", "[sample_gate]") {
  // 2000 rad/s² over 20 ms (a 50 Hz board, or samples lost) is 40 rad/s: a change of
  // 25 rad/s is possible there and not within 5 ms (the 10 rad/s floor).
  SampleGate slow, fast;
  ImuSample s;
  REQUIRE(slow.check(s = sample(0, 0.0, 0.02)) == SampleVerdict::kAccepted);
  CHECK(slow.check(s = sample(1, 25.0, 0.02)) == SampleVerdict::kAccepted);
  REQUIRE(fast.check(s = sample(0, 0.0, 0.005)) == SampleVerdict::kAccepted);
  CHECK(fast.check(s = sample(1, 25.0, 0.005)) == SampleVerdict::kGyroStep);
}

TEST_CASE("sample gate: after a restart the first sample is not compared", "[sample_gate]") {
  SampleGate g;
  ImuSample s;
  REQUIRE(g.check(s = sample(0)) == SampleVerdict::kAccepted);
  g.restart();  // a reopened link: the board may have been turning meanwhile
  CHECK(g.check(s = sample(1, 20.0)) == SampleVerdict::kAccepted);
}
