// The rotation constructions that do not run every step (rotation.hpp says why
// they are out of line).
#include "ftimu/core/estimation/rotation.hpp"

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

Quat attitude_from_accel(const Vec3& accel) {
  const Vec3 down_body = -accel.normalized();  // earth down in body coordinates
  // Minimal rotation taking body-frame `down_body` onto earth z, as body to earth.
  return canonical(Quat::FromTwoVectors(down_body, Vec3::UnitZ()));
}

}  // namespace ftimu
