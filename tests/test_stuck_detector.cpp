// The exact-repeat detector (stuck_detector.hpp): frozen and zeroed axes, and the
// run length a coarse live axis reaches by chance. Seeded noise, injected time.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <random>

#include "ftimu/core/estimation/imu_sample.hpp"
#include "ftimu/core/fdir/stuck_detector.hpp"

using namespace ftimu;

namespace {

constexpr std::int64_t kPeriod = 5'000'000;  // ns: 200 Hz
constexpr double kWindow = 0.1;              // s: the accelerometer's stuck_window

// One axis quantised to whole LSB with Gaussian noise of `sigma` LSB about `mean`
// (a coarse part at rest), the other two fine (never repeating).
struct CoarseAxis {
  std::mt19937 rng;
  std::normal_distribution<double> noise;
  double mean;
  explicit CoarseAxis(double sigma, unsigned seed, double m = 0.2)
      : rng(seed), noise(0.0, sigma), mean(m) {}
  Vec3 next(std::int64_t k) { return {std::round(mean + noise(rng)), 1e-3 * k, -1e-3 * k}; }
};

// The longest run of equal x values a sequence holds (the test's data must contain
// runs beyond the window, or it could not fail).
struct RunMeter {
  double last = std::numeric_limits<double>::quiet_NaN();
  int run = 0, longest = 0;
  void add(double x) {
    run = x == last ? run + 1 : 1;
    longest = std::max(longest, run);
    last = x;
  }
};

}  // namespace

TEST_CASE("stuck detector: exact repeats of an axis mean frozen or zero", "[stuck]") {
  detail::StuckDetector s;
  Vec3 v(1.0, 2.0, 3.0);
  bool stuck = false;
  for (int k = 0; k <= 20; ++k) {
    v.x() += 1e-3;  // x and y live, z frozen
    v.y() = (k % 2) ? 2.0 : 2.001;
    stuck = s.update(v, k * 5'000'000LL, 0.1);
    if (k < 20) CHECK_FALSE(stuck);
  }
  CHECK(stuck);
  detail::StuckDetector live;
  for (int k = 0; k <= 40; ++k)
    CHECK_FALSE(live.update(Vec3(k, -k, 0.5 * k), k * 5'000'000LL, 0.1));
}

TEST_CASE("stuck detector: a repeat across a gap in the samples is not a frozen axis", "[stuck]") {
  // Found by the daemon's unplug tests: a magnetometer quantised at 0.15 µT read
  // the same z before and after a 1 s link loss, and was isolated as frozen.
  detail::StuckDetector s;
  CHECK_FALSE(s.update(Vec3(25.8, -0.45, 42.45), 1'990'000'000, 0.15));
  CHECK_FALSE(s.update(Vec3(26.1, 0.75, 42.45), 3'000'000'000, 0.15));
  CHECK_FALSE(s.update(Vec3(25.35, 0.6, 42.45), 3'010'000'000, 0.15));
  // A real freeze after the gap is still found, a window after it began.
  bool stuck = false;
  for (int k = 2; k <= 20; ++k)
    stuck = s.update(Vec3(25.0 + k, k, 42.45), 3'000'000'000 + k * 10'000'000LL, 0.15);
  CHECK(stuck);
}

TEST_CASE("stuck detector: a live axis with noise below one LSB is not called frozen", "[stuck]") {
  // σ 0.5 LSB: a gyro at rest reported in whole mrad/s. One hour at 200 Hz holds
  // dozens of runs past 0.1 s, each an IMU isolated on the ground for nothing under
  // a fixed window.
  detail::StuckDetector s;
  CoarseAxis axis(0.5, 11);
  RunMeter meter;
  int stuck = 0;
  const std::int64_t n = 3600LL * 200;
  for (std::int64_t k = 0; k < n; ++k) {
    const Vec3 v = axis.next(k);
    meter.add(v.x());
    if (s.update(v, k * kPeriod, kWindow)) ++stuck;
  }
  REQUIRE(meter.longest > 20);  // runs past 0.1 s: the data can fail the test
  CHECK(stuck == 0);
  CHECK(s.required_run(0) > 40);
  CHECK(s.required_run(1) == 0);  // the fine axes keep the plain window
}

TEST_CASE("stuck detector: a frozen coarse axis is caught after the run it learned", "[stuck]") {
  detail::StuckDetector s;
  CoarseAxis axis(0.7, 12);
  std::int64_t k = 0;
  for (; k < 60 * 200; ++k) REQUIRE_FALSE(s.update(axis.next(k), k * kPeriod, kWindow));
  const int need = s.required_run(0);
  REQUIRE(need > 20);   // longer than the window's 20 samples ...
  REQUIRE(need < 100);  // ... and still a fraction of a second
  const double frozen = axis.next(k).x();
  std::int64_t first = -1;
  for (int j = 0; j < 200 && first < 0; ++j, ++k) {
    Vec3 v = axis.next(k);
    v.x() = frozen;
    if (s.update(v, k * kPeriod, kWindow)) first = j + 1;  // samples of the frozen run so far
  }
  REQUIRE(first > 0);
  // The run also holds the samples before the freeze that read the same code.
  CHECK(first <= need);
  CHECK(first >= need - 8);
}

TEST_CASE("stuck detector: a part frozen from power-on is caught after the window", "[stuck]") {
  // Nothing learned: a run being judged never teaches the detector.
  detail::StuckDetector s;
  int first = -1;
  for (int k = 0; k < 100 && first < 0; ++k)
    if (s.update(Vec3(0.0, 1e-3 * k, 2.0), k * kPeriod, kWindow)) first = k;
  CHECK(first == 20);  // 0.1 s after the first sample
}

TEST_CASE("stuck detector: a fault does not teach it that long repeats are normal", "[stuck]") {
  detail::StuckDetector s;
  std::int64_t k = 0;
  auto live = [&](int n) {
    for (int j = 0; j < n; ++j, ++k)
      REQUIRE_FALSE(s.update(Vec3(1e-3 * k, 0.5 * k, -k), k * kPeriod, kWindow));
  };
  auto frozen_until_caught = [&]() {
    for (int j = 0; j < 400; ++j, ++k)
      if (s.update(Vec3(7.0, 0.5 * k, -k), k * kPeriod, kWindow)) return j;
    return -1;
  };
  live(2000);
  CHECK(frozen_until_caught() == 20);
  for (int j = 0; j < 2000; ++j, ++k)
    s.update(Vec3(7.0, 0.5 * k, -k), k * kPeriod, kWindow);  // 10 s frozen
  live(200);
  CHECK(s.required_run(0) == 0);
  CHECK(frozen_until_caught() == 20);
}

TEST_CASE("stuck detector: an axis far quieter than one LSB reports nothing once learned",
          "[stuck]") {
  // σ 0.2 LSB: almost every sample reads the same code, so a frozen value looks like
  // a live one; the comparison of the IMUs is left to find such a fault. From power
  // on it is judged like any axis until its runs have been seen.
  detail::StuckDetector s;
  CoarseAxis axis(0.2, 13, 0.0);
  std::int64_t k = 0;
  for (; k < 10 * 200; ++k) s.update(axis.next(k), k * kPeriod, kWindow);
  REQUIRE(s.required_run(0) == std::numeric_limits<int>::max());
  for (; k < 600 * 200; ++k) REQUIRE_FALSE(s.update(axis.next(k), k * kPeriod, kWindow));
}
