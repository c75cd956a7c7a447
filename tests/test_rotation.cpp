#include <catch2/catch.hpp>

#include "ftimu/core/estimation/rotation.hpp"

using namespace ftimu;

namespace {
double deg(double d) {
  return d * kPi / 180.0;
}
}  // namespace

TEST_CASE("a 90 degree yaw turns body forward onto earth east", "[rotation]") {
  const Quat q = quat_from_euler_zyx(0, 0, deg(90));
  CHECK(q.w() == Approx(std::sqrt(0.5)));
  CHECK(q.z() == Approx(std::sqrt(0.5)));
  const Vec3 east = body_to_earth(q) * Vec3::UnitX();
  CHECK(east.x() == Approx(0).margin(1e-12));
  CHECK(east.y() == Approx(1));
  // C_BE of eq. 1 maps earth to body: earth north is body −right (−y).
  const Vec3 north_in_body = earth_to_body(q) * Vec3::UnitX();
  CHECK(north_in_body.y() == Approx(-1));
}

TEST_CASE("a level body reads minus g on its accelerometer z axis", "[rotation]") {
  const Vec3 f = earth_to_body(Quat::Identity()) * Vec3(0, 0, -kStandardGravity);
  CHECK(f.z() == Approx(-9.80665));
  // Nose up 30°: the accelerometer sees gravity partly along +x (forward).
  const Vec3 f_up =
      earth_to_body(quat_from_euler_zyx(0, deg(30), 0)) * Vec3(0, 0, -kStandardGravity);
  CHECK(f_up.x() == Approx(9.80665 * 0.5));
  CHECK(f_up.z() == Approx(-9.80665 * std::cos(deg(30))));
}

TEST_CASE("euler angles round-trip through the quaternion", "[rotation]") {
  for (double r : {-170.0, -45.0, 0.0, 30.0, 179.0})
    for (double p : {-80.0, -10.0, 0.0, 45.0, 85.0})
      for (double y : {-179.0, -90.0, 0.0, 60.0, 170.0}) {
        const Vec3 e = euler_zyx(quat_from_euler_zyx(deg(r), deg(p), deg(y)));
        CHECK(e.x() == Approx(deg(r)).margin(1e-9));
        CHECK(e.y() == Approx(deg(p)).margin(1e-9));
        CHECK(e.z() == Approx(deg(y)).margin(1e-9));
      }
}

TEST_CASE("hand-worked quaternion for roll 90 degrees", "[rotation]") {
  const Quat q = quat_from_euler_zyx(deg(90), 0, 0);
  CHECK(q.w() == Approx(std::sqrt(0.5)));
  CHECK(q.x() == Approx(std::sqrt(0.5)));
  // Body right wing (+y) points down (+z NED) after a right roll of 90°.
  const Vec3 wing = body_to_earth(q) * Vec3::UnitY();
  CHECK(wing.z() == Approx(1));
}

TEST_CASE("exp and log are inverse and match the closed form on both sides of the series",
          "[rotation]") {
  for (double angle : {0.0, 1e-9, 1e-4, 0.01, 0.1, 0.49, 0.5, 0.51, 0.7, 1.0, 2.0, 3.1}) {
    const Vec3 axis = Vec3(0.3, -0.5, 0.8).normalized();
    const Vec3 v = angle * axis;
    const Quat q = quat_exp(v);
    CHECK(q.norm() == Approx(1.0).margin(1e-14));
    const Quat ref(Eigen::AngleAxisd(angle, axis));
    CHECK(q.w() == Approx(ref.w()).margin(1e-13));
    CHECK((q.vec() - ref.vec()).norm() < 1e-13);
    CHECK((quat_log(q) - v).norm() < 1e-12);
  }
  // log takes the short way: −q is the same rotation.
  const Quat q = quat_exp(Vec3(0, 0, 0.3));
  const Quat minus_q(-q.w(), -q.x(), -q.y(), -q.z());
  CHECK((quat_log(minus_q) - Vec3(0, 0, 0.3)).norm() < 1e-12);
}

TEST_CASE("levelling from the accelerometer recovers roll and pitch", "[rotation]") {
  const Quat truth = quat_from_euler_zyx(deg(20), deg(-15), 0);
  const Vec3 f = earth_to_body(truth) * Vec3(0, 0, -kStandardGravity);
  const Vec3 e = euler_zyx(attitude_from_accel(f));
  CHECK(e.x() == Approx(deg(20)).margin(1e-9));
  CHECK(e.y() == Approx(deg(-15)).margin(1e-9));
}

TEST_CASE("TRIAD from accelerometer and magnetometer recovers the full attitude", "[rotation]") {
  const Vec3 field(0.22, 0.0, 0.42);  // magnetic north, dip ≈ 62°
  // Includes an upside-down board (BROAD's sensor z axis points up).
  for (const Vec3& rpy : {Vec3(deg(10), deg(5), deg(120)), Vec3(deg(180), deg(0), deg(-30)),
                          Vec3(deg(-60), deg(40), deg(10))}) {
    const Quat truth = quat_from_euler_zyx(rpy.x(), rpy.y(), rpy.z());
    const Vec3 f = earth_to_body(truth) * Vec3(0, 0, -kStandardGravity);
    const Vec3 m = earth_to_body(truth) * field;
    CHECK(angle_between(attitude_from_accel_mag(f, m, 0.0), truth) < 1e-9);
    // With a declination the heading is turned by it.
    const Quat with_decl = attitude_from_accel_mag(f, m, deg(5));
    CHECK(wrap_pi(euler_zyx(with_decl).z() - euler_zyx(truth).z()) == Approx(deg(5)).margin(1e-9));
  }
}

TEST_CASE("wrap_pi folds angles into the half-open interval", "[rotation]") {
  CHECK(wrap_pi(3 * kPi) == Approx(kPi));
  CHECK(wrap_pi(-kPi / 2) == Approx(-kPi / 2));
  CHECK(wrap_pi(2 * kPi + 0.1) == Approx(0.1));
}

TEST_CASE("tilt from the accelerometer brings body down onto earth down, upside down too",
          "[rotation]") {
  // Eigen's FromTwoVectors is the reference (the same digits) for a board near level;
  // upside down, exactly and a hair off it, is the opposite-vector branch, where
  // only the result is checked (Eigen's SVD may pick another axis normal to both).
  for (const Vec3& f : {Vec3(0.3, -0.2, -9.7), Vec3(0, 0, -kStandardGravity), Vec3(4, 5, 6),
                        Vec3(0, 0, kStandardGravity), Vec3(1e-7, 0, kStandardGravity)}) {
    const Quat q = attitude_from_accel(f);
    INFO("f = " << f.transpose());
    CHECK(std::abs(q.norm() - 1.0) < 1e-15);
    CHECK(q.w() >= 0.0);
    CHECK(angle_between(body_to_earth(q) * (-f), Vec3::UnitZ()) < 1e-6);
    const Quat eigen = Quat::FromTwoVectors(Vec3(-f.normalized()), Vec3::UnitZ());
    if (f.z() < 0) CHECK(q.coeffs() == canonical(eigen).coeffs());  // the same digits
  }
}
