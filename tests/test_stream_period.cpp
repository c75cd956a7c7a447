// StreamPeriod: an IMU's own sample period from its stamps, robust to missed samples
// and jitter, following a stream whose rate is not the nominal one.
#include <catch2/catch.hpp>

#include <random>

#include "ftimu/core/fdir/stream_period.hpp"

using ftimu::detail::StreamPeriod;

namespace {
constexpr std::int64_t kMs = 1'000'000;
}

TEST_CASE("stream period: unknown until the first interval without a nominal one",
          "[stream_period]") {
  StreamPeriod p;
  CHECK_FALSE(p.known());
  p.add(100 * kMs);
  CHECK_FALSE(p.known());
  p.add(104 * kMs);
  REQUIRE(p.known());
  CHECK(p.period_ns() == 4 * kMs);
  CHECK(p.last_ns() == 104 * kMs);
}

TEST_CASE("stream period: a stream at another rate than the nominal one is followed",
          "[stream_period]") {
  for (std::int64_t actual : {1 * kMs, 10 * kMs}) {  // 1 kHz and 100 Hz against 200 Hz
    StreamPeriod p(5 * kMs);
    int frames = 0;
    for (std::int64_t t = 0; p.period_ns() != actual; t += actual) {
      p.add(t);
      REQUIRE(++frames <= StreamPeriod::kIntervals);
    }
    // A faster stream within a quartile of the intervals, a slower one within three.
    CHECK(frames <= (actual < 5 * kMs ? StreamPeriod::kQuantile + 2 : StreamPeriod::kIntervals));
  }
}

TEST_CASE("stream period: missed samples and jitter leave the period", "[stream_period]") {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> jitter(0.0, 0.04);  // of a period
  const std::int64_t period = 4 * kMs;                 // 250 Hz
  StreamPeriod p(period);
  std::int64_t lo = period, hi = period;
  for (int k = 1; k < 20000; ++k) {
    if (u(rng) < 0.25) continue;  // 25 % of the samples lost (link.missed_fraction: 20 %)
    p.add(k * period + static_cast<std::int64_t>(jitter(rng) * static_cast<double>(period)));
    lo = std::min(lo, p.period_ns());
    hi = std::max(hi, p.period_ns());
  }
  CHECK(lo > period * 8 / 10);
  CHECK(hi < period * 12 / 10);
}

TEST_CASE("stream period: repeated and reordered stamps are not learned", "[stream_period]") {
  StreamPeriod p(5 * kMs);
  p.add(100 * kMs);
  p.add(100 * kMs);
  p.add(90 * kMs);
  CHECK(p.period_ns() == 5 * kMs);
  CHECK(p.last_ns() == 100 * kMs);
}
