// The lever arm between IMUs learned in flight (lever_arm.hpp): two or three units on
// one rotating rigid body, their accelerometers apart by the rotation's terms. Seeded
// noise, injected time.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "ftimu/core/estimation/imu_sample.hpp"
#include "ftimu/core/fdir/fdir_config.hpp"
#include "ftimu/core/fdir/lever_arm.hpp"

using namespace ftimu;

namespace {

constexpr double kRate = 200.0;  // Hz
constexpr std::int64_t kPeriod = 5'000'000;

// A body rocking on all three axes (0.3-1.1 Hz, up to 2 rad/s) and its angular
// acceleration, exact.
struct Rocking {
  double scale = 1.0;
  Vec3 rate(double t) const {
    return scale * Vec3(2.0 * std::sin(2.0 * kPi * 0.7 * t),
                        1.5 * std::sin(2.0 * kPi * 1.1 * t + 1.0),
                        1.0 * std::sin(2.0 * kPi * 0.3 * t + 2.0));
  }
  Vec3 rate_dot(double t) const {
    return scale * Vec3(2.0 * 2.0 * kPi * 0.7 * std::cos(2.0 * kPi * 0.7 * t),
                        1.5 * 2.0 * kPi * 1.1 * std::cos(2.0 * kPi * 1.1 * t + 1.0),
                        1.0 * 2.0 * kPi * 0.3 * std::cos(2.0 * kPi * 0.3 * t + 2.0));
  }
};

// The specific force at point r of the body whose centre reads `f0`.
Vec3 at_point(const Rocking& m, double t, const Vec3& f0, const Vec3& r) {
  const Vec3 w = m.rate(t);
  return f0 + m.rate_dot(t).cross(r) + w.cross(w.cross(r));
}

struct Run {
  detail::LeverArmEstimator est;
  LeverArmConfig cfg;
  double rms_before = 0.0, rms_after = 0.0;  // of the units' difference, last 10 s
};

// `seconds` of flight with units at `pos` (and a constant offset `bias` on unit 2's
// accelerometer), accelerometer noise 0.3 m/s² per sample, gyro noise 0.02 rad/s.
Run fly(const Rocking& motion, std::array<Vec3, 2> pos, double seconds, Vec3 bias = Vec3::Zero(),
        unsigned seed = 7) {
  Run run;
  std::mt19937 rng(seed);
  std::normal_distribution<double> an(0.0, 0.3), gn(0.0, 0.02);
  const auto noise3 = [&](std::normal_distribution<double>& d) {
    return Vec3(d(rng), d(rng), d(rng));
  };
  const Vec3 f0(0.0, 0.0, -9.80665);
  const int n = static_cast<int>(seconds * kRate);
  int counted = 0;
  for (int k = 0; k < n; ++k) {
    const double t = k / kRate;
    const Vec3 gyro = motion.rate(t) + noise3(gn);
    run.est.update_rate(gyro, true, k * kPeriod, run.cfg);
    std::array<Vec3, kMaxImus> accel{};
    accel[0] = at_point(motion, t, f0, pos[0]) + noise3(an);
    accel[1] = at_point(motion, t, f0, pos[1]) + bias + noise3(an);
    if (k > n - static_cast<int>(10 * kRate)) {
      // The rotation terms alone (no noise): what compensation must remove.
      const Vec3 d = at_point(motion, t, f0, pos[0]) - at_point(motion, t, f0, pos[1]);
      const Vec3 c = run.est.compensate(0, at_point(motion, t, f0, pos[0])) -
                     run.est.compensate(1, at_point(motion, t, f0, pos[1]));
      run.rms_before += d.squaredNorm();
      run.rms_after += c.squaredNorm();
      ++counted;
    }
    run.est.learn(accel, ImuSet::of(0) | ImuSet::of(1), run.cfg);
  }
  run.rms_before = std::sqrt(run.rms_before / counted);
  run.rms_after = std::sqrt(run.rms_after / counted);
  return run;
}

}  // namespace

TEST_CASE("lever arm: two units 0.1 m apart are found from the rotation within 1 cm",
          "[lever_arm]") {
  const Vec3 apart(0.0, 0.1, 0.0);
  const Run r = fly(Rocking{}, {Vec3::Zero(), apart}, 60.0);
  const Vec3 learned = r.est.position(1) - r.est.position(0);
  INFO("learned " << learned.transpose());
  CHECK((learned - apart).norm() < 0.01);
  // Each about the centroid: the two positions sum to zero.
  CHECK((r.est.position(0) + r.est.position(1)).norm() < 1e-9);
  // The rotation's terms are mostly gone from the compared difference (the rest is
  // the lag of the low-passed rate).
  INFO("rms before " << r.rms_before << " after " << r.rms_after);
  CHECK(r.rms_before > 0.2);
  CHECK(r.rms_after < 0.5 * r.rms_before);
}

TEST_CASE("lever arm: without rotation the positions stay at the prior within the noise",
          "[lever_arm]") {
  // Only the gyro's noise excites the fit (0.02 rad/s, differentiated): what it learns
  // is the chance correlation of two noises, a centimetre or two, never the 0.1 m.
  const Run r = fly(Rocking{0.0}, {Vec3::Zero(), Vec3(0.0, 0.1, 0.0)}, 60.0);
  CHECK(r.est.position(0).norm() < 0.03);
  CHECK(r.est.position(1).norm() < 0.03);
}

TEST_CASE("lever arm: a static offset between the accelerometers is not taken for a position",
          "[lever_arm]") {
  const Run r = fly(Rocking{}, {Vec3::Zero(), Vec3::Zero()}, 60.0, Vec3(0.5, -0.3, 0.4));
  CHECK(r.est.position(0).norm() < 0.01);
  CHECK(r.est.position(1).norm() < 0.01);
}

TEST_CASE("lever arm: no learned position goes beyond max_offset", "[lever_arm]") {
  const Run r = fly(Rocking{}, {Vec3::Zero(), Vec3(0.0, 3.0, 0.0)}, 30.0);
  CHECK(r.est.position(1).norm() <= r.cfg.max_offset + 1e-12);
  CHECK(r.est.position(1).y() > 0.1);  // towards the far unit
}

TEST_CASE("lever arm: a set without a trusted gyro learns nothing and keeps the terms",
          "[lever_arm]") {
  detail::LeverArmEstimator est;
  const LeverArmConfig cfg;
  est.update_rate(Vec3(1.0, 0.0, 0.0), true, 0, cfg);
  est.update_rate(Vec3(1.2, 0.0, 0.0), true, kPeriod, cfg);
  const Vec3 rate = est.rate(), rate_dot = est.angular_accel();
  est.update_rate(Vec3::Zero(), false, 2 * kPeriod, cfg);
  CHECK(est.rate() == rate);
  CHECK(est.angular_accel() == rate_dot);
  std::array<Vec3, kMaxImus> accel{Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3::Zero()};
  for (int k = 0; k < 3; ++k) est.learn(accel, ImuSet::of(0) | ImuSet::of(1), cfg);
  CHECK(est.position(0).isZero());
  CHECK(est.position(1).isZero());
}
