#include <catch2/catch.hpp>

#include <Eigen/Eigenvalues>

#include "alloc_counter.hpp"
#include "ftimu/core/estimation/attitude_filter.hpp"
#include "ftimu/core/estimation/attitude_metrics.hpp"
#include "synthetic_imu.hpp"

using namespace ftimu;

namespace {
double deg(double d) {
  return d * kPi / 180.0;
}
}  // namespace

TEST_CASE("a static IMU converges to its attitude and holds it", "[attitude]") {
  test::StaticImu imu;
  imu.attitude = quat_from_euler_zyx(deg(12), deg(-7), deg(135));
  AttitudeFilter filter;
  double worst_after_settling = 0.0;
  for (int i = 0; i < 200 * 120; ++i) {
    const AttitudeEstimate& e = filter.step(imu.sample(i));
    REQUIRE(e.initialized);
    // Heading starts from one noisy TRIAD sample and settles with the magnetometer's
    // time constant (~20 s); tilt settles within seconds.
    if (i > 200 * 60)
      worst_after_settling = std::max(worst_after_settling, angle_between(e.q, imu.attitude));
    if (i == 200 * 5) CHECK(inclination_error(e.q, imu.attitude) < deg(0.2));
  }
  CHECK(worst_after_settling < deg(0.3));
  CHECK(filter.counters().initialisations == 1);
}

TEST_CASE("a constant gyro bias is estimated within 0.01 rad/s in 30 s of rest", "[attitude]") {
  test::StaticImu imu;
  imu.attitude = quat_from_euler_zyx(deg(3), deg(4), deg(-60));
  imu.gyro_bias = Vec3(0.03, -0.02, 0.015);
  AttitudeFilter filter;
  for (int i = 0; i <= 200 * 30; ++i) filter.step(imu.sample(i));
  const Vec3 b = filter.estimate().bias;
  INFO("bias estimate " << b.transpose());
  CHECK((b - imu.gyro_bias).cwiseAbs().maxCoeff() < 0.01);
  // The bias-corrected rate of a body at rest is then near zero.
  CHECK(filter.estimate().rate.norm() < 0.02);
}

TEST_CASE("over one hour at 200 Hz the covariance stays symmetric positive definite and q unit",
          "[attitude][long]") {
  test::StaticImu imu;
  imu.attitude = quat_from_euler_zyx(deg(-20), deg(10), deg(10));
  imu.gyro_bias = Vec3(0.004, 0.002, -0.003);
  AttitudeFilter filter;
  double worst_asymmetry = 0.0, worst_norm_error = 0.0, min_eigen = 1.0;
  for (std::int64_t i = 0; i < 200LL * 3600; ++i) {
    // Rotate slowly about the vertical so that all axes are exercised.
    if (i % 2000 == 0)
      imu.attitude = (Quat(Eigen::AngleAxisd(deg(1), Vec3::UnitZ())) * imu.attitude).normalized();
    const AttitudeEstimate& e = filter.step(imu.sample(i));
    if (i % 1000 == 0) {
      const auto& P = filter.state().ukf.covariance();
      worst_asymmetry = std::max(worst_asymmetry, (P - P.transpose()).cwiseAbs().maxCoeff());
      min_eigen = std::min(
          min_eigen, Eigen::SelfAdjointEigenSolver<AttitudeUkf::Cov>(P).eigenvalues().minCoeff());
      worst_norm_error =
          std::max(worst_norm_error, std::abs(filter.state().ukf.estimate().q.norm() - 1.0));
      REQUIRE(e.q.coeffs().allFinite());
    }
  }
  CHECK(worst_asymmetry < 1e-18);  // symmetrised after every predict and update
  CHECK(min_eigen > 0.0);
  CHECK(worst_norm_error < 1e-12);
  CHECK(filter.counters().ukf.cholesky_repairs == 0);
  CHECK(filter.counters().ukf.covariance_resets == 0);
}

TEST_CASE("a filter step allocates nothing on the heap", "[attitude][alloc]") {
  test::StaticImu imu;
  AttitudeFilter filter;
  std::vector<ImuSample> samples;
  for (int i = 0; i < 10001; ++i) {
    samples.push_back(imu.sample(i));
    if (i % 3 == 0) samples.back().mag_valid = false;  // exercise the accelerometer-only path too
  }
  filter.step(samples[0]);
  const std::uint64_t before = test::allocation_count();
  for (int i = 1; i < 10001; ++i) filter.step(samples[static_cast<std::size_t>(i)]);
  CHECK(test::allocation_count() - before == 0);
}

TEST_CASE("rows without a magnetometer sample skip the magnetometer update", "[attitude]") {
  test::StaticImu imu;
  AttitudeFilter filter;
  filter.step(imu.sample(0));
  ImuSample s = imu.sample(1);
  s.mag_valid = false;
  CHECK(filter.step(s).mag_use == MagUse::kAbsent);
  CHECK(filter.step(imu.sample(2)).mag_use == MagUse::kFused);
}

TEST_CASE("a gap longer than the limit re-initialises, a short one does not", "[attitude]") {
  test::StaticImu imu;
  AttitudeFilter filter;
  for (int i = 0; i < 200; ++i) filter.step(imu.sample(i));
  filter.step(imu.sample(240));  // 0.2 s gap: within the 0.25 s default
  CHECK(filter.counters().gaps == 0);
  filter.step(imu.sample(400));  // 0.8 s gap
  CHECK(filter.counters().gaps == 1);
  CHECK(filter.counters().initialisations == 2);
}

TEST_CASE("out-of-order and corrupted samples are dropped and counted", "[attitude]") {
  test::StaticImu imu;
  AttitudeFilter filter;
  for (int i = 0; i < 10; ++i) filter.step(imu.sample(i));
  const Quat before = filter.estimate().q;
  filter.step(imu.sample(5));
  ImuSample nan_gyro = imu.sample(11);
  nan_gyro.gyro.x() = std::nan("");
  filter.step(nan_gyro);
  CHECK(filter.counters().out_of_order == 1);
  CHECK(filter.counters().bad_samples == 1);
  CHECK(filter.estimate().q.coeffs() == before.coeffs());
  CHECK(filter.step(imu.sample(12)).q.coeffs().allFinite());
}

TEST_CASE("an accelerometer reading zero leaves a gyro-only step, not NaN", "[attitude]") {
  test::StaticImu imu;
  AttitudeFilter filter;
  for (int i = 0; i < 400; ++i) filter.step(imu.sample(i));
  for (int i = 400; i < 600; ++i) {
    ImuSample s = imu.sample(i);
    s.accel.setZero();
    s.mag.setZero();
    const AttitudeEstimate& e = filter.step(s);
    REQUIRE(e.q.coeffs().allFinite());
  }
  CHECK(angle_between(filter.estimate().q, imu.attitude) < deg(1));
}

TEST_CASE("the split predict, innovation, update equals step", "[attitude]") {
  test::StaticImu a_imu, b_imu;
  a_imu.attitude = b_imu.attitude = quat_from_euler_zyx(0.1, 0.2, 0.3);
  AttitudeFilter a, b;
  for (int i = 0; i < 500; ++i) {
    const ImuSample s = a_imu.sample(i);
    b_imu.sample(i);  // keep the RNGs in step
    a.step(s);
    if (b.predict(s)) {
      b.innovation(s);
      const double nis_before_update = b.estimate().accel_nis;
      b.update();
      CHECK(b.estimate().accel_nis == nis_before_update);
    }
    REQUIRE(a.estimate().q.coeffs() == b.estimate().q.coeffs());
  }
}

TEST_CASE("the magnetometer turns heading but does not tilt roll and pitch", "[attitude]") {
  test::StaticImu imu;
  imu.attitude = quat_from_euler_zyx(0, 0, 0);
  AttitudeFilter filter;
  for (int i = 0; i < 2000; ++i) filter.step(imu.sample(i));
  // The field's vertical part changes (e.g. a nearby magnet), within the rejection limits.
  imu.field_ned = Vec3(0.22, 0.0, 0.42) + Vec3(0.0, 0.0, 0.04);
  for (int i = 2000; i < 8000; ++i) filter.step(imu.sample(i));
  const Vec3 e = filter.estimate().euler();
  CHECK(std::abs(e.x()) < deg(0.3));
  CHECK(std::abs(e.y()) < deg(0.3));
}

TEST_CASE("a magnetic disturbance beyond the limits is rejected, then relearned when it stays",
          "[attitude]") {
  test::StaticImu imu;
  FilterConfig config;
  config.mag_relearn_after = 5.0;
  AttitudeFilter filter(config);
  for (int i = 0; i < 1000; ++i) filter.step(imu.sample(i));
  imu.field_ned *= 1.6;  // 60 % stronger: beyond mag_reject_norm
  CHECK(filter.step(imu.sample(1000)).mag_use == MagUse::kRejected);
  int relearned_at = -1;
  for (int i = 1001; i < 3000 && relearned_at < 0; ++i)
    if (filter.step(imu.sample(i)).mag_use == MagUse::kRelearned) relearned_at = i;
  CHECK(std::abs(relearned_at - 2000) <= 2);
  for (int i = relearned_at + 1; i < 3000; ++i) filter.step(imu.sample(i));
  CHECK(filter.step(imu.sample(3000)).mag_use == MagUse::kFused);
  CHECK(filter.counters().mag_relearned == 1);
}

TEST_CASE("at rest the zero-rate update learns a 5 °/s gyro bias within seconds",
          "[attitude][rest]") {
  struct Out {
    double bias_error, attitude_error, tilt_error;
    std::uint32_t updates;
    bool at_rest;
  };
  auto run = [](const FilterConfig& config, double seconds) {
    test::StaticImu imu;
    imu.attitude = quat_from_euler_zyx(deg(3), deg(-4), deg(40));
    imu.gyro_bias = Vec3(0.087, -0.05, 0.03);  // the MPU-9250's ±5 °/s zero-rate tolerance
    AttitudeFilter filter(config);
    for (int i = 0; i <= static_cast<int>(200 * seconds); ++i) filter.step(imu.sample(i));
    return Out{(filter.estimate().bias - imu.gyro_bias).cwiseAbs().maxCoeff(),
               angle_between(filter.estimate().q, imu.attitude),
               tilt_between(filter.estimate().q, imu.attitude), filter.counters().rest_updates,
               filter.estimate().at_rest};
  };
  FilterConfig off;
  off.rest_window = 0.0;
  SECTION("after 3 s") {
    const Out with = run(FilterConfig{}, 3.0), without = run(off, 3.0);
    INFO("bias error " << with.bias_error << " vs " << without.bias_error << ", attitude error "
                       << with.attitude_error << " vs " << without.attitude_error);
    // Windows of 0.5 s; the first has no predecessor, so four updates by 3 s.
    CHECK(with.updates == 4);
    CHECK(with.at_rest);
    CHECK(with.bias_error < 0.01);  // σ of the update: rest_max_rate / √4
    CHECK(without.updates == 0);
    // Learned from the accelerometer and magnetometer alone (through the prefilter's lag,
    // accel_prefilter.hpp) the bias is three times as far off after 3 s, the attitude
    // twice (before the lag was modelled: 0.05 rad/s and tens of degrees).
    CHECK(without.bias_error > 3.0 * with.bias_error);
    CHECK(with.attitude_error < deg(5.0));
    CHECK(without.attitude_error > 2.0 * with.attitude_error);
  }
  SECTION("after 20 s") {
    const Out with = run(FilterConfig{}, 20.0);
    CHECK(with.bias_error < 1e-3);
    // The tilt: the bias turns it; the heading is the magnetometer's (it wanders 0.2-0.4°
    // at rest with the synthetic field's noise).
    CHECK(with.tilt_error < deg(0.3));
  }
}

TEST_CASE("a vibrating board gets no zero-rate update", "[attitude][rest]") {
  test::StaticImu imu;
  imu.gyro_bias = Vec3(0.05, 0.0, 0.0);
  AttitudeFilter filter;
  for (int i = 0; i <= 200 * 5; ++i) {
    ImuSample s = imu.sample(i);
    s.accel.z() += 0.5 * std::sin(2.0 * kPi * 90.0 * ns_to_seconds(s.t_ns));  // rotors running
    filter.step(s);
  }
  CHECK(filter.counters().rest_updates == 0);
  CHECK_FALSE(filter.estimate().at_rest);
}
