// The gyro's velocity witness (velocity_witness.hpp): a healthy gyro and accelerometer
// integrate the vehicle's own velocity change, a biased gyro adds g·δb·t²/2.
// Injected time, no noise: the properties are exact up to the integration step.
#include <catch2/catch.hpp>

#include <cmath>

#include "ftimu/core/fdir/velocity_witness.hpp"

using namespace ftimu;
using detail::VelocityWitness;

namespace {

constexpr double kDt = 0.005;                    // s, 200 Hz
const Vec3 kStill(0.0, 0.0, -kStandardGravity);  // a level still accelerometer, m/s²

Quat turn(const Vec3& rate) {
  return quat_exp(rate * kDt).conjugate();
}

}  // namespace

TEST_CASE("velocity witness: does nothing before it is started", "[fdir][witness]") {
  VelocityWitness w;
  w.advance(turn(Vec3(0.5, 0.0, 0.0)), Vec3(1.0, 2.0, 3.0), kDt);
  CHECK_FALSE(w.started());
  CHECK(w.velocity.isZero());
  w.start(kStill);
  w.stop();
  CHECK_FALSE(w.started());
}

TEST_CASE("velocity witness: a turning body with healthy sensors integrates no velocity",
          "[fdir][witness]") {
  // Rolling and yawing at 2 and 0.5 rad/s for 2 s: gravity in body axes turns by −ω dt,
  // the accelerometer reads it so, and the witness turns its own gravity alike.
  const Vec3 rate(2.0, 0.0, 0.5);
  VelocityWitness w;
  w.start(kStill);
  Vec3 gravity_in_body = kStill;
  for (int k = 0; k < 400; ++k) {
    gravity_in_body = turn(rate) * gravity_in_body;
    w.advance(turn(rate), gravity_in_body, kDt);
  }
  CHECK(w.age == Approx(2.0));
  CHECK(w.velocity.norm() < 1e-9);
}

TEST_CASE("velocity witness: a vehicle's acceleration is its velocity change", "[fdir][witness]") {
  // 2 m/s² forward for 1.5 s, level: 3 m/s along body x.
  VelocityWitness w;
  w.start(kStill);
  for (int k = 0; k < 300; ++k) w.advance(Quat::Identity(), kStill + Vec3(2.0, 0.0, 0.0), kDt);
  CHECK(w.velocity.x() == Approx(3.0).epsilon(1e-9));
  CHECK(std::abs(w.velocity.y()) < 1e-12);
  CHECK(std::abs(w.velocity.z()) < 1e-12);
}

TEST_CASE("velocity witness: a gyro bias grows as g times the bias times t squared over two",
          "[fdir][witness]") {
  // A still, level IMU whose gyro reads a 0.5 rad/s bias on x: its gravity turns away from
  // the accelerometer's, which stays put. After 1 s: g·0.5·1²/2 ≈ 2.45 m/s, along y (the
  // tilt of a roll error; z takes the 1 − cos θ of a 0.5 rad error); a constant tilt
  // error θ would grow only as g·θ·t.
  const double bias = 0.5;
  VelocityWitness w;
  w.start(kStill);
  for (int k = 0; k < 200; ++k) w.advance(turn(Vec3(bias, 0.0, 0.0)), kStill, kDt);
  const double expected = kStandardGravity * bias * 1.0 * 1.0 / 2.0;
  CHECK(w.velocity.norm() == Approx(expected).epsilon(0.03));
  CHECK(std::abs(w.velocity.y()) > 0.9 * w.velocity.norm());
  // Twice the time, four times the velocity (up to the sine of a 1 rad error).
  for (int k = 0; k < 200; ++k) w.advance(turn(Vec3(bias, 0.0, 0.0)), kStill, kDt);
  CHECK(w.velocity.norm() > 3.5 * expected);
}
