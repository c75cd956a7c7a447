// The accelerometer's prefilter (accel_prefilter.hpp): its empty start, the lag a bias
// error leaves in it, and the trust it reports.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "ftimu/core/estimation/accel_prefilter.hpp"
#include "ftimu/core/estimation/attitude_model.hpp"
#include "ftimu/core/estimation/rotation.hpp"

using namespace ftimu;

namespace {

constexpr double kDt = 0.005;  // 200 Hz
constexpr double kTau = 3.0;
const Vec3 kGravityForce(0.0, 0.0, -kStandardGravity);  // at rest, level

}  // namespace

TEST_CASE("an empty prefilter's output is the mean of its samples, a trusted one its start",
          "[prefilter]") {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 3.0);  // m/s²: a vibrating airframe
  AccelPrefilterState empty, trusted;
  // Both start from a sample 30° off (the first raw sample in a bank).
  const Vec3 first = Quat(Eigen::AngleAxisd(0.52, Vec3::UnitX())) * kGravityForce;
  restart_prefilter(empty, first, 0.0, 0.25);
  restart_prefilter(trusted, first, 1.0, 0.25);
  for (int i = 0; i < 200; ++i) {  // 1 s of level samples
    const Vec3 a = kGravityForce + Vec3(noise(rng), noise(rng), noise(rng));
    step_prefilter(empty, Mat3::Identity(), a, Vec3::Zero(), kDt, kTau);
    step_prefilter(trusted, Mat3::Identity(), a, Vec3::Zero(), kDt, kTau);
  }
  const double empty_off = angle_between(prefilter_output(empty), kGravityForce);
  const double trusted_off = angle_between(prefilter_output(trusted), kGravityForce);
  INFO("empty " << empty_off << " rad, trusted " << trusted_off << " rad off level");
  CHECK(empty_off < 0.06);   // the mean of 200 samples of 3 m/s² noise: σ ≈ 0.02 rad
  CHECK(trusted_off > 0.4);  // after τ/3 the start still holds 96 % of the weight
}

TEST_CASE("the lag a bias error leaves in the prefilter is the one its model predicts",
          "[prefilter]") {
  // A level board at rest whose gyro reads a bias the estimate does not know: q_g turns
  // at the bias, and the low-passed gravity lags behind it by about 2τ·b.
  const Vec3 bias(0.02, -0.015, 0.0);
  AccelPrefilterState s;
  restart_prefilter(s, kGravityForce, 1.0, 0.25);
  PrefilteredAccel out;
  for (int i = 1; i <= static_cast<int>(30.0 / kDt); ++i) {
    const Mat3 to_strapdown = body_to_earth(quat_exp(bias * (i * kDt)));
    out = step_prefilter(s, to_strapdown, kGravityForce, Vec3::Zero(), kDt, kTau);
  }
  // The model: the prediction turned by the lag a bias of b̂ + δb leaves, δb the error.
  const Vec3 predicted = seen_from_offset(kGravityForce, out.lag + out.lag_per_bias * bias);
  const double lag = angle_between(out.force, kGravityForce);
  const double miss = angle_between(out.force, predicted);
  INFO("lag " << lag << " rad, model off by " << miss << " rad");
  CHECK(lag == Approx(2.0 * kTau * bias.norm()).epsilon(0.05));
  CHECK(miss < 0.02 * lag);
  // With the bias known, nothing is left to lag: the estimate's own lag is zero.
  CHECK(out.lag.norm() < 1e-12);
}

TEST_CASE("a shake the first stage removes costs less trust than an acceleration that passes",
          "[prefilter]") {
  // The same spread of the force (2 m/s² rms on x), at 5 Hz and at 0.05 Hz.
  auto variance_after = [](double hz) {
    AccelPrefilterState s;
    restart_prefilter(s, kGravityForce, 1.0, 0.25);
    PrefilteredAccel out;
    for (int i = 0; i < static_cast<int>(60.0 / kDt); ++i) {
      const double a = 2.0 * std::sqrt(2.0) * std::sin(2.0 * kPi * hz * i * kDt);
      out = step_prefilter(s, Mat3::Identity(), kGravityForce + Vec3(a, 0.0, 0.0), Vec3::Zero(),
                           kDt, kTau);
    }
    return out.var;
  };
  const double shake = variance_after(5.0), sway = variance_after(0.05);
  INFO("per-step variance: shake " << shake << ", sway " << sway << " (m/s²)²");
  CHECK(sway > 100.0 * shake);
}

TEST_CASE("a restart keeps what the motion showed of the spreads", "[prefilter]") {
  AccelPrefilterState s;
  restart_prefilter(s, kGravityForce, 1.0, 0.25);
  for (int i = 0; i < 2000; ++i) {
    const double a = 4.0 * std::sin(2.0 * kPi * 0.3 * i * kDt);
    step_prefilter(s, Mat3::Identity(), kGravityForce + Vec3(a, 0.0, 0.0), Vec3::Zero(), kDt, kTau);
  }
  const double spread = s.spread, leak = s.leak;
  REQUIRE(spread > 0.25);
  restart_prefilter(s, kGravityForce, 0.0, 0.25);
  CHECK(s.spread == spread);
  CHECK(s.leak == leak);
  CHECK(s.weight2 == 0.0);
  CHECK(is_valid(s));
  // An empty start is judged a mean of few samples: far less trusted at first.
  const PrefilteredAccel first =
      step_prefilter(s, Mat3::Identity(), kGravityForce, Vec3::Zero(), kDt, kTau);
  CHECK(first.var > 100.0 * spread);
}
