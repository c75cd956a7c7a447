// The rotation constructions that do not run every step (rotation.hpp says why
// they are out of line).
#include "ftimu/core/estimation/rotation.hpp"

#include <algorithm>

namespace ftimu {

Quat quat_from_euler_zyx(double roll, double pitch, double yaw) {
  const Quat qz(Eigen::AngleAxisd(yaw, Vec3::UnitZ()));
  const Quat qy(Eigen::AngleAxisd(pitch, Vec3::UnitY()));
  const Quat qx(Eigen::AngleAxisd(roll, Vec3::UnitX()));
  return (qz * qy * qx).normalized();
}

Quat attitude_from_accel_mag(const Vec3& accel, const Vec3& mag, double declination_rad) {
  const Vec3 down = -accel.normalized();
  const Vec3 east = down.cross(mag).normalized();
  const Vec3 north = east.cross(down);
  Mat3 r;  // rows: earth axes in body coordinates, so r maps body to earth
  r.row(0) = north.transpose();
  r.row(1) = east.transpose();
  r.row(2) = down.transpose();
  const Quat q_mag(r);
  return (Quat(Eigen::AngleAxisd(declination_rad, Vec3::UnitZ())) * q_mag).normalized();
}

namespace {

// The shortest-arc rotation taking direction a onto direction b: the arithmetic of
// Eigen's Quaternion::setFromTwoVectors, so the same digits, without its SVD. For
// (nearly) opposite directions, a rotation by π about an axis normal to both: Eigen
// finds it with a 2×3 SVD, whose instantiation alone took 6 s to compile; b's
// unitOrthogonal() is normal to b and, as a is within 1e-6 rad of −b there, to a
// within 1e-6 rad, far below any accelerometer's noise.
Quat shortest_arc(const Vec3& a, const Vec3& b) {
  const Vec3 v0 = a.normalized();
  const Vec3 v1 = b.normalized();
  const double c = v1.dot(v0);
  Quat q;
  if (c < -1.0 + Eigen::NumTraits<double>::dummy_precision()) {
    const double w2 = 0.5 * (1.0 + std::max(c, -1.0));
    q.w() = std::sqrt(w2);
    q.vec() = v1.unitOrthogonal() * std::sqrt(1.0 - w2);
    return q;
  }
  const double s = std::sqrt((1.0 + c) * 2.0);
  q.vec() = v0.cross(v1) * (1.0 / s);
  q.w() = 0.5 * s;
  return q;
}

}  // namespace

Quat attitude_from_accel(const Vec3& accel) {
  const Vec3 down_body = -accel.normalized();  // earth down in body coordinates
  // Minimal rotation taking body-frame `down_body` onto earth z, as body to earth.
  return canonical(shortest_arc(down_body, Vec3::UnitZ()));
}

}  // namespace ftimu
