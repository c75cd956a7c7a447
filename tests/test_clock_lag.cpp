// Each IMU's clock lag learned in flight (clock_lag.hpp): two or three gyros on one
// rotating body, one read by stamps that are late. Seeded noise, injected time.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "ftimu/core/fdir/clock_lag.hpp"
#include "ftimu/core/fdir/fdir_config.hpp"

using namespace ftimu;

namespace {

constexpr double kRate = 200.0;  // Hz

// A body rocking on all three axes (0.3-1.1 Hz, up to 2 rad/s), scaled.
Vec3 rocking(double t, double scale = 1.0) {
  return scale * Vec3(2.0 * std::sin(2.0 * kPi * 0.7 * t),
                      1.5 * std::sin(2.0 * kPi * 1.1 * t + 1.0),
                      1.0 * std::sin(2.0 * kPi * 0.3 * t + 2.0));
}

struct Unit {
  double late = 0.0;              // s: its stamps are this late
  Mat3 error = Mat3::Identity();  // scale and cross-axis terms
  Vec3 bias = Vec3::Zero();       // rad/s
};

// `seconds` of `motion` read by `units` at kRate with 0.01 rad/s of noise per axis.
template <class Motion>
detail::ClockLagEstimator fly(const std::vector<Unit>& units, double seconds, Motion motion,
                              ClockLagConfig cfg = {}, unsigned seed = 11) {
  detail::ClockLagEstimator est;
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.01);
  ImuSet set;
  for (int i = 0; i < static_cast<int>(units.size()); ++i) set.insert(i);
  const int n = static_cast<int>(seconds * kRate);
  for (int k = 0; k < n; ++k) {
    const double t = k / kRate;
    std::array<Vec3, kMaxImus> gyro{};
    for (std::size_t i = 0; i < units.size(); ++i)
      gyro[i] = units[i].error * motion(t - units[i].late) + units[i].bias +
                Vec3(noise(rng), noise(rng), noise(rng));
    est.learn(gyro, set, 1.0 / kRate, cfg);
  }
  return est;
}

const auto kRocking = [](double t) { return rocking(t); };

}  // namespace

TEST_CASE("clock lag: a unit 10 ms late is learned within half a millisecond", "[clock_lag]") {
  const auto est = fly({Unit{}, Unit{0.010}}, 20.0, kRocking);
  CHECK(est.lag(1) - est.lag(0) == Approx(0.010).margin(0.0005));
  // Relative to the centroid of the set.
  CHECK(est.lag(0) + est.lag(1) == Approx(0.0).margin(1e-4));
  CHECK(est.lag_sigma(1) < 0.001);
}

TEST_CASE("clock lag: three units, one early and one late", "[clock_lag]") {
  const auto est = fly({Unit{0.0}, Unit{0.008}, Unit{-0.004}}, 20.0, kRocking);
  CHECK(est.lag(1) - est.lag(0) == Approx(0.008).margin(0.0005));
  CHECK(est.lag(2) - est.lag(0) == Approx(-0.004).margin(0.0005));
}

TEST_CASE("clock lag: a scale and cross-axis difference is not learned as a lag", "[clock_lag]") {
  // 3 % scale, 2° of misalignment about x and z, a bias: the units agree in time.
  Unit off;
  off.error = Mat3::Identity() * 1.03;
  off.error(1, 2) = -0.035;
  off.error(2, 1) = 0.035;
  off.error(0, 1) = 0.035;
  off.error(1, 0) = -0.035;
  off.bias = Vec3(0.02, -0.01, 0.03);
  const auto est = fly({Unit{}, off}, 30.0, kRocking);
  CHECK(std::abs(est.lag(1) - est.lag(0)) < 0.0005);
  // And with a lag beside those terms the lag is the lag.
  off.late = 0.010;
  const auto lagged = fly({Unit{}, off}, 30.0, kRocking);
  CHECK(lagged.lag(1) - lagged.lag(0) == Approx(0.010).margin(0.0005));
}

TEST_CASE("clock lag: without rotation no lag is learned", "[clock_lag]") {
  // The noise alone moves it by a fraction of a millisecond (0.1 ms here), far below a
  // sample period: no frame is read other than the latest (reading_history.hpp).
  const auto est = fly({Unit{}, Unit{0.010}}, 20.0, [](double) { return Vec3(0.01, 0.0, 0.0); });
  CHECK(std::abs(est.lag(0)) < 5e-4);
  CHECK(std::abs(est.lag(1)) < 5e-4);
}

TEST_CASE("clock lag: no lag goes beyond max_lag", "[clock_lag]") {
  ClockLagConfig cfg;
  cfg.max_lag = 0.005;
  const auto est = fly({Unit{}, Unit{0.030}}, 20.0, kRocking, cfg);
  CHECK(std::abs(est.lag(0)) <= cfg.max_lag);
  CHECK(std::abs(est.lag(1)) <= cfg.max_lag);
  CHECK(est.lag(1) > 0.0);
}

TEST_CASE("clock lag: off (time constant 0) learns nothing, and reset forgets", "[clock_lag]") {
  ClockLagConfig off;
  off.time_constant = 0.0;
  const auto none = fly({Unit{}, Unit{0.010}}, 10.0, kRocking, off);
  CHECK(none.lag(0) == 0.0);
  CHECK(none.lag(1) == 0.0);
  auto est = fly({Unit{}, Unit{0.010}}, 10.0, kRocking);
  REQUIRE(est.lag(1) > 0.004);
  est.reset();
  CHECK(est.lag(1) == 0.0);
}

TEST_CASE("clock lag: a unit leaving the set leaves the others learning", "[clock_lag]") {
  // Three units; after 2 s the third is out (isolated): the first two still learn the
  // 10 ms between them.
  detail::ClockLagEstimator est;
  const ClockLagConfig cfg;
  const ImuSet three = ImuSet::of(0) | ImuSet::of(1) | ImuSet::of(2);
  const ImuSet two = ImuSet::of(0) | ImuSet::of(1);
  for (int k = 0; k < static_cast<int>(20.0 * kRate); ++k) {
    const double t = k / kRate;
    std::array<Vec3, kMaxImus> gyro{rocking(t), rocking(t - 0.010), rocking(t)};
    const ImuSet set = t < 2.0 ? three : two;
    if (!set.contains(2)) est.forget(2);  // every set, as the voter does
    est.learn(gyro, set, 1.0 / kRate, cfg);
  }
  CHECK(est.lag(1) - est.lag(0) == Approx(0.010).margin(0.0005));
}
