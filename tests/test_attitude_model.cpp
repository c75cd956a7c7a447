#include <catch2/catch.hpp>
#include <random>

#include "ftimu/core/estimation/attitude_filter.hpp"

using namespace ftimu;

namespace {

VecM<6> random_offset(std::mt19937& rng, double attitude_sigma, double bias_sigma) {
  std::normal_distribution<double> n(0.0, 1.0);
  VecM<6> d;
  for (int i = 0; i < 3; ++i) d(i) = attitude_sigma * n(rng);
  for (int i = 3; i < 6; ++i) d(i) = bias_sigma * n(rng);
  return d;
}

AttitudeState random_state(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  AttitudeState x;
  x.q = quat_exp(Vec3(n(rng), n(rng), n(rng)));
  x.b = 0.05 * Vec3(n(rng), n(rng), n(rng));
  return x;
}

// Eq. 3 on the manifold, written the plain way: what GyroProcess must agree with.
AttitudeState propagate(const AttitudeState& x, const Vec3& omega, double dt, double decay) {
  return {x.q * quat_exp((omega - x.b) * dt), x.b * decay};
}

}  // namespace

TEST_CASE("the tangent-space gyro process equals propagating the sigma point itself",
          "[attitude_model]") {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    const AttitudeState x = random_state(rng);
    const Vec3 omega = random_offset(rng, 2.0, 0.0).head<3>();  // up to several rad/s
    const double dt = 0.005, decay = std::exp(-dt / 100.0);
    const GyroProcess process(x, omega, dt, decay);
    const AttitudeState centre = process.centre();
    const AttitudeState expected_centre = propagate(x, omega, dt, decay);
    CHECK(angle_between(centre.q, expected_centre.q) < 1e-12);
    CHECK((centre.b - expected_centre.b).norm() < 1e-15);
    const double spread = trial % 2 ? 0.3 : 1e-3;
    VecM<6> d = random_offset(rng, spread, 0.1 * spread);
    if (trial % 5 == 0) d.head<3>().setZero();  // a bias-only sigma point
    const VecM<6> expected = AttitudeManifold::minus(
        propagate(AttitudeManifold::plus(x, d), omega, dt, decay), expected_centre);
    INFO("trial " << trial);
    CHECK((process(d) - expected.head<3>()).norm() < 1e-12 * (1.0 + expected.norm()));
    CHECK((process.tail_gain() * d.tail<3>() - expected.tail<3>()).norm() < 1e-15);
  }
}

TEST_CASE("an output seen from a sigma offset equals the output of the sigma point",
          "[attitude_model]") {
  std::mt19937 rng(11);
  const Vec3 gravity_earth(0.0, 0.0, -kStandardGravity);
  for (int trial = 0; trial < 200; ++trial) {
    const AttitudeState x = random_state(rng);
    const Vec3 dtheta = random_offset(rng, trial % 2 ? 0.5 : 1e-3, 0.0).head<3>();
    const Vec3 at_estimate = earth_to_body(x.q) * gravity_earth;
    const Vec3 expected = earth_to_body(x.q * AttitudeManifold::chart_exp(dtheta)) * gravity_earth;
    INFO("trial " << trial);
    CHECK((seen_from_offset(at_estimate, dtheta) - expected).norm() < 1e-12);
  }
  CHECK(seen_from_offset(Vec3(1, 2, 3), Vec3::Zero()) == Vec3(1, 2, 3));
}

TEST_CASE("the UKF predicts the same from the tangent-space process as from the plain one",
          "[attitude_model]") {
  std::mt19937 rng(3);
  AttitudeUkf plain, local;
  AttitudeUkf::Memory plain_s, local_s;
  AttitudeUkf::Cov P = AttitudeUkf::Cov::Identity();
  P.topLeftCorner<3, 3>() *= 0.05;
  P.bottomRightCorner<3, 3>() *= 1e-4;
  P(0, 4) = P(4, 0) = 1e-4;  // correlated attitude and bias, as after some updates
  const AttitudeState x0 = random_state(rng);
  plain_s.reset(x0, P);
  local_s.reset(x0, P);
  const AttitudeUkf::Cov Q = AttitudeUkf::Cov::Identity() * 1e-8;
  for (int k = 0; k < 100; ++k) {
    const Vec3 omega = random_offset(rng, 1.0, 0.0).head<3>();
    const double dt = 0.005, decay = 0.99995;
    plain.predict(
        plain_s, [&](const AttitudeState& x) { return propagate(x, omega, dt, decay); }, Q);
    const GyroProcess process(local_s.estimate(), omega, dt, decay);
    local.predict_local(local_s, process.centre(), process, Q);
  }
  CHECK(angle_between(plain_s.estimate().q, local_s.estimate().q) < 1e-10);
  CHECK((plain_s.estimate().b - local_s.estimate().b).norm() < 1e-12);
  CHECK((plain_s.covariance() - local_s.covariance()).norm() < 1e-12);
}

TEST_CASE("the UKF's innovation from sigma offsets equals the one from sigma points",
          "[attitude_model]") {
  std::mt19937 rng(5);
  AttitudeUkf ukf;
  AttitudeUkf::Memory mem;
  AttitudeUkf::Cov P = AttitudeUkf::Cov::Identity() * 0.02;
  P(1, 3) = P(3, 1) = 1e-3;
  const AttitudeState x = random_state(rng);
  mem.reset(x, P);
  const Vec3 gravity_earth(0.0, 0.0, -kStandardGravity);
  const Vec3 y(0.3, -0.2, -9.7);
  const Mat3 R = Mat3::Identity() * 0.01;
  const auto from_points = ukf.innovation<3>(
      mem, [&](const AttitudeState& s) { return Vec3(earth_to_body(s.q) * gravity_earth); }, y, R);
  const Vec3 at_estimate = earth_to_body(x.q) * gravity_earth;
  const auto from_offsets = ukf.innovation_local<3>(
      mem, [&](const VecM<6>& d) { return seen_from_offset(at_estimate, d.head<3>()); }, y, R);
  CHECK((from_points.predicted - from_offsets.predicted).norm() < 1e-12);
  CHECK((from_points.S - from_offsets.S).norm() < 1e-12);
  CHECK((from_points.cross - from_offsets.cross).norm() < 1e-12);
  CHECK(from_points.nis == Approx(from_offsets.nis).epsilon(1e-10));
  // innovation_head<3> skips the points whose attitude offset is zero (the lower triangle
  // of L): they measure exactly h(x⁻), so not a bit may change.
  Innovation<6, 3> head;
  ukf.innovation_head<3>(
      head, mem, [&](const Vec3& d) { return seen_from_offset(at_estimate, d); }, y, R);
  CHECK(head.predicted == from_offsets.predicted);
  CHECK(head.residual == from_offsets.residual);
  CHECK(head.S == from_offsets.S);
  CHECK(head.cross == from_offsets.cross);
  CHECK(head.whitened == from_offsets.whitened);
  CHECK(head.nis == from_offsets.nis);
}
