// Stillness windows for the zero-rate update (rest_detector.hpp), on seeded synthetic
// boards with injected time.
#include <catch2/catch.hpp>

#include <cmath>

#include "ftimu/core/estimation/rest_detector.hpp"
#include "synthetic_imu.hpp"

using namespace ftimu;

namespace {

struct Tally {
  int still = 0, moving = 0;
  RestWindow last;
};

// Feeds `seconds` of samples; `edit` may change each sample (vibration, rotation).
template <class Edit>
Tally run(test::StaticImu& imu, const FilterConfig& config, double seconds, Edit&& edit) {
  RestDetector detector;
  const RestThresholds limits(config);
  Tally t;
  for (int i = 0; i < static_cast<int>(seconds * imu.rate_hz); ++i) {
    ImuSample s = imu.sample(i);
    edit(s, ns_to_seconds(s.t_ns));
    RestWindow w;
    const RestVerdict v = detector.add(s, limits, w);
    if (v == RestVerdict::kStill) ++t.still, t.last = w;
    if (v == RestVerdict::kMoving) ++t.moving;
  }
  return t;
}

Tally run(test::StaticImu& imu, const FilterConfig& config, double seconds) {
  return run(imu, config, seconds, [](ImuSample&, double) {});
}

}  // namespace

TEST_CASE("rest detector: a still board is still from its second window, its mean gyro the bias",
          "[rest]") {
  test::StaticImu imu;
  imu.gyro_bias = Vec3(0.087, -0.05, 0.03);  // 5 °/s on x: an uncalibrated MEMS part
  const FilterConfig config;                 // 0.5 s windows
  const Tally t = run(imu, config, 5.0);
  // A window spans 0.5 s from its first sample and the next starts at the following
  // sample, so nine close in 5 s at 200 Hz; the first has no predecessor to compare with.
  CHECK(t.moving == 1);
  CHECK(t.still == 8);
  // σ of a 100-sample mean of σ = 0.002 rad/s noise: 2e-4 rad/s.
  CHECK((t.last.gyro_mean - imu.gyro_bias).cwiseAbs().maxCoeff() < 1e-3);
  CHECK(t.last.gyro_mean_var.maxCoeff() == Approx(0.002 * 0.002 / 100).epsilon(0.5));
  CHECK((t.last.accel_mean - Vec3(0, 0, -kStandardGravity)).norm() < 0.02);
}

TEST_CASE("rest detector: running rotors' vibration is never rest", "[rest]") {
  test::StaticImu imu;
  // 0.4 m/s² at 1P (120 Hz) on z: what a hovering quadrotor's board keeps after its
  // low-pass (σ 0.28 m/s², above rest_accel_std = 0.2).
  const Tally t = run(imu, FilterConfig{}, 5.0, [](ImuSample& s, double time) {
    s.accel.z() += 0.4 * std::sin(2.0 * kPi * 120.0 * time);
  });
  CHECK(t.still == 0);
}

TEST_CASE("rest detector: a shaking gyro is never rest", "[rest]") {
  test::StaticImu imu;
  const Tally t = run(imu, FilterConfig{}, 5.0, [](ImuSample& s, double time) {
    s.gyro.x() += 0.03 * std::sin(2.0 * kPi * 3.0 * time);  // σ 0.021 rad/s > 0.01
  });
  CHECK(t.still == 0);
}

TEST_CASE("rest detector: a frozen IMU, every reading repeated, is not rest", "[rest]") {
  // A stuck driver repeating the last frame of a manoeuvre: no noise at all, and a rate
  // that is not a bias. Learning it would turn the filter at that rate.
  test::StaticImu imu;
  const ImuSample stuck = [&] {
    ImuSample s = imu.sample(0);
    s.gyro = Vec3(0.5, -0.2, 0.1);
    return s;
  }();
  const Tally t = run(imu, FilterConfig{}, 5.0, [&](ImuSample& s, double) {
    const std::int64_t time = s.t_ns;
    s = stuck;
    s.t_ns = time;
  });
  CHECK(t.still == 0);
}

TEST_CASE("rest detector: a slow steady rotation, which a gyro alone cannot tell, is not rest",
          "[rest]") {
  const double rate = 0.02;  // rad/s: four times rest_max_rate
  SECTION("about a level axis: gravity turns in the body") {
    test::StaticImu imu;
    const Tally t = run(imu, FilterConfig{}, 5.0, [&](ImuSample& s, double time) {
      const Quat q(Eigen::AngleAxisd(rate * time, Vec3::UnitX()));
      s.accel = earth_to_body(q) * Vec3(0, 0, -kStandardGravity);
      s.mag = earth_to_body(q) * imu.field_ned;
      s.gyro += Vec3(rate, 0, 0);
    });
    CHECK(t.still == 0);
  }
  SECTION("about the vertical: only the field turns") {
    test::StaticImu imu;
    const Tally t = run(imu, FilterConfig{}, 5.0, [&](ImuSample& s, double time) {
      const Quat q(Eigen::AngleAxisd(rate * time, Vec3::UnitZ()));
      s.mag = earth_to_body(q) * imu.field_ned;
      s.gyro += Vec3(0, 0, rate);
    });
    CHECK(t.still == 0);
  }
}

TEST_CASE("rest detector: a rotation below rest_max_rate passes as rest (the update's σ)",
          "[rest]") {
  test::StaticImu imu;
  const double rate = 0.001;  // rad/s, a fifth of rest_max_rate
  const Tally t = run(imu, FilterConfig{}, 5.0, [&](ImuSample& s, double time) {
    const Quat q(Eigen::AngleAxisd(rate * time, Vec3::UnitX()));
    s.accel = earth_to_body(q) * Vec3(0, 0, -kStandardGravity) +
              (s.accel - Vec3(0, 0, -kStandardGravity));
    s.gyro += Vec3(rate, 0, 0);
  });
  CHECK(t.still == 8);
}

TEST_CASE("rest detector: windows are in seconds, so a 1 kHz board gives the same windows",
          "[rest]") {
  test::StaticImu imu;
  imu.rate_hz = 1000.0;
  const Tally t = run(imu, FilterConfig{}, 5.0);
  CHECK(t.moving == 1);
  CHECK(t.still == 8);
}

TEST_CASE("rest detector: a non-finite sample starts the test over, and rest_window 0 turns it off",
          "[rest]") {
  test::StaticImu imu;
  const Tally broken = run(imu, FilterConfig{}, 5.0, [](ImuSample& s, double time) {
    if (std::abs(time - 2.2) < 1e-9) s.gyro.x() = NAN;
  });
  // Still windows close at 1.005, 1.51 and 2.015 s; the NaN at 2.2 s drops the open
  // window and the predecessor, so the next (2.205-2.705 s) has nothing to compare with,
  // and those closing at 3.21, 3.715, 4.22 and 4.725 s are still again.
  CHECK(broken.still == 7);
  FilterConfig off;
  off.rest_window = 0.0;
  CHECK(run(imu, off, 5.0).still == 0);
}
