// Rotations under the conventions of CONVENTIONS.md: Hamilton quaternion, scalar
// first, body (FRD) to earth (NED): v_E = q ⊗ v_B ⊗ q*. The paper's C_BE(q)
// (eq. 1, earth to body) is therefore R(q)ᵀ.
//
// What runs every step stays inline here. The constructions from Euler angles and
// from an accelerometer (and magnetometer) run at start-up, in re-admission and in
// the simulator, and live in rotation.cpp: inline, Eigen's matrix-to-quaternion and
// FromTwoVectors (its SVD) were instantiated in every translation unit that sees
// this header, 4 of the 5.6 s each took to compile (docs/BENCHMARKS.md §7).
#pragma once

#include <Eigen/Geometry>
#include <cmath>

namespace ftimu {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;

inline constexpr double kStandardGravity = 9.80665;  // m/s²
inline constexpr double kPi = 3.14159265358979323846;

// R(q): body to earth.
inline Mat3 body_to_earth(const Quat& q) {
  return q.toRotationMatrix();
}
// C_BE(q) of the paper's eq. 1: earth to body.
inline Mat3 earth_to_body(const Quat& q) {
  return q.toRotationMatrix().transpose();
}

// q/|q| with one division (Eigen's normalized() divides each of the four
// coefficients); for renormalising a quaternion that rounding has moved off |q| = 1.
inline Quat unit(const Quat& q) {
  return Quat(q.coeffs() * (1.0 / std::sqrt(q.squaredNorm())));
}

// Exponential map: rotation vector (axis × angle, rad) to unit quaternion.
// Sigma-point spreads and per-sample rotations are small angles, where the Taylor
// series is exact to double precision and several times cheaper than sin/cos:
// below θ = 0.5 rad the first omitted terms are < 1e-12.
inline Quat quat_exp(const Vec3& v) {
  const double t2 = v.squaredNorm();
  double w;
  double s;  // sin(θ/2)/θ
  if (t2 < 0.25) {
    w = 1.0 +
        t2 * (-1.0 / 8.0 + t2 * (1.0 / 384.0 + t2 * (-1.0 / 46080.0 + t2 * (1.0 / 10321920.0))));
    s = 0.5 + t2 * (-1.0 / 48.0 +
                    t2 * (1.0 / 3840.0 + t2 * (-1.0 / 645120.0 + t2 * (1.0 / 185794560.0))));
  } else {
    const double angle = std::sqrt(t2);
    w = std::cos(0.5 * angle);
    s = std::sin(0.5 * angle) / angle;
  }
  return Quat(w, s * v.x(), s * v.y(), s * v.z());
}

// Logarithmic map: unit quaternion to rotation vector with angle in [0, π].
// For small angles the factor comes from the series of atan(x)/x, x = |v|/w,
// exact to double precision for x < 0.15 (θ < 17°; first omitted term x¹⁸/19 <
// 1e-16); otherwise atan2.
inline Vec3 quat_log(const Quat& q_in) {
  // q and −q are the same rotation; take the short way round.
  const double sign = q_in.w() < 0.0 ? -1.0 : 1.0;
  const double w = sign * q_in.w();
  const Vec3 v = sign * q_in.vec();
  const double s2 = v.squaredNorm();
  if (s2 < 0.0225 * w * w) {
    const double x2 = s2 / (w * w);
    // 2·atan(x)/x ÷ w, with atan(x)/x = Σ (−x²)ⁿ/(2n+1), n = 0..8
    constexpr double c[9] = {1.0,      1.0 / 3,  1.0 / 5,  1.0 / 7, 1.0 / 9,
                             1.0 / 11, 1.0 / 13, 1.0 / 15, 1.0 / 17};
    double series = c[8];
    for (int n = 7; n >= 0; --n) series = c[n] - x2 * series;
    return v * (2.0 / w * series);
  }
  const double sin_half = std::sqrt(s2);
  const double angle = 2.0 * std::atan2(sin_half, w);
  return v * (angle / sin_half);
}

// The same rotation with a non-negative scalar part (q and −q are equal rotations).
inline Quat canonical(const Quat& q) {
  return q.w() < 0.0 ? Quat(-q.w(), -q.x(), -q.y(), -q.z()) : q;
}

// Angle of the rotation that takes a onto b, rad in [0, π].
inline double angle_between(const Quat& a, const Quat& b) {
  return quat_log(a.conjugate() * b).norm();
}

// Angle between two directions (any non-zero lengths), rad in [0, π]: atan2 of the
// cross and dot products keeps its digits near 0 and π, where acos of the cosine loses
// half of them.
inline double angle_between(const Vec3& a, const Vec3& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

// Angle between the two attitudes' directions of gravity in their body frames (their
// tilts apart, whatever their headings), rad in [0, π].
inline double tilt_between(const Quat& a, const Quat& b) {
  return angle_between(Vec3(earth_to_body(a) * Vec3::UnitZ()),
                       Vec3(earth_to_body(b) * Vec3::UnitZ()));
}

// The rotation the fraction t of the way from a to b (unit quaternions) along the
// shorter arc: Eigen's slerp, a ⊗ (a⁻¹ ⊗ b)^t, computed with quat_log and quat_exp,
// whose series cover the small rotations the voter interpolates every step without
// the acos and three sines of Eigen's version.
inline Quat slerp(const Quat& a, const Quat& b, double t) {
  return a * quat_exp(t * quat_log(a.conjugate() * b));
}

// Euler ZYX: R = Rz(yaw) · Ry(pitch) · Rx(roll). Returned as (roll, pitch, yaw).
inline Vec3 euler_zyx(const Quat& q) {
  const double w = q.w(), x = q.x(), y = q.y(), z = q.z();
  const double roll = std::atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y));
  const double sinp = std::clamp(2.0 * (w * y - z * x), -1.0, 1.0);
  const double pitch = std::asin(sinp);
  const double yaw = std::atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z));
  return {roll, pitch, yaw};
}

// The inverse of euler_zyx: q = qz(yaw) ⊗ qy(pitch) ⊗ qx(roll).
Quat quat_from_euler_zyx(double roll, double pitch, double yaw);

// exp(−x) for x ≥ 0. Per-sample ratios dt/τ are ~1e-2 to 1e-6, where six series
// terms are exact to double precision (first omitted term x⁶/720 < 1.4e-15) and a
// libm call would cost more than the arithmetic around it.
inline double exp_neg(double x) {
  if (x >= 1e-2) return std::exp(-x);
  return 1.0 - x * (1.0 - x / 2.0 * (1.0 - x / 3.0 * (1.0 - x / 4.0 * (1.0 - x / 5.0))));
}

// Wrap an angle to (−π, π].
inline double wrap_pi(double a) {
  if (a > -kPi && a <= kPi) return a;  // the usual case, without the libm ceil
  return a - 2.0 * kPi * std::ceil((a - kPi) / (2.0 * kPi));
}

// Attitude from one specific-force and one magnetic reading (TRIAD): roll and
// pitch from the accelerometer (it reads −g, so body "down" is −a/|a|), heading
// from the magnetometer's horizontal part (magnetic north), then turned by the
// declination to true north. Needs a and m not parallel.
Quat attitude_from_accel_mag(const Vec3& accel, const Vec3& mag, double declination_rad);

// Attitude from the accelerometer alone: roll and pitch, heading zero.
Quat attitude_from_accel(const Vec3& accel);

}  // namespace ftimu
