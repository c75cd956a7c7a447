// The lever arm between IMUs, learned in flight (issue 18: the healthy spread of
// real units includes each one's mounting point).
//
// Why: IMUs strapped at different points of a rotating body read different specific
// forces. With r_i the position of IMU i from a common point,
//     a_i = a_0 + ω̇ × r_i + ω × (ω × r_i),
// so in a manoeuvre the accelerometers part although both are healthy. On the ANSFL
// Phantom (four Xsens DOTs) one unit sits 0.10 m from the others along y on every
// flight: its difference to a neighbour is 0.73 → 0.25 m/s² rms on z and 1.9 → 0.7
// m/s² at the 99th percentile once the lever arm is removed. That difference was the
// accelerometer automaton's false faults on those flights.
//
// How: the body rate ω (the mean of the gyros the monitor trusts) is low-passed with
// `rate_time_constant` and differentiated. Each IMU's accelerometer deviation from
// the mean of the learning set is regressed on A = [ω̇]× + [ω]×², both band-passed
// alike: a low-pass of 5 rate time constants, then the running mean of
// `time_constant` / 10 removed, so static offsets of a part stay with the learned
// offsets and out of r. The fit is a recursive least squares with an exponential
// memory of `time_constant`, each sample weighed by the unit's learned unexplained
// variance, and a ridge prior r = 0 (σ = `max_offset`): without rotation it stays at
// the prior (within the noise), and no estimate goes beyond max_offset. The positions
// are relative to the centroid of the learning set (their deviations sum to zero),
// so each reading is moved to that common point:
//     a_i ← a_i − (ω̇ × r_i + ω × (ω × r_i)).
// Only the low-frequency lever-arm term is removed; vibration stays in the spread.
// Learning runs only while the accelerometer automaton is Normal (the caller's rule),
// so a fault is never learned as a position.
// Pure: no I/O, no clock, fixed sizes.
#pragma once

#include <array>
#include <cstdint>

#include "ftimu/core/estimation/rotation.hpp"
#include "ftimu/core/fdir/imu_set.hpp"

namespace ftimu {

struct LeverArmConfig;

namespace detail {

class LeverArmEstimator {
 public:
  // The body rate of this set: `rate` the mean of the trusted gyros (rad/s), at
  // `t_ns`. Without a trusted gyro (`valid` false) the motion terms hold.
  void update_rate(const Vec3& rate, bool valid, std::int64_t t_ns, const LeverArmConfig& cfg);
  // A set that is not one instant of every IMU (a slower IMU between its samples): the
  // motion terms hold, nothing is learned, and the next update spans the time since the
  // last one.
  void hold() { dt_ = 0.0; }

  // IMU i's accelerometer moved to the common point (m/s²).
  Vec3 compensate(int i, const Vec3& accel) const;

  // Learns from the accelerometers of `imus` (≥ 2; accel[i] for each): called once per
  // set, after update_rate, while the accelerometer automaton agrees.
  void learn(const std::array<Vec3, kMaxImus>& accel, ImuSet imus, const LeverArmConfig& cfg);

  // Ends the band-pass history of IMU i (it left the set, or its filter restarted);
  // its learned position stays.
  void forget(int i) { unit_[static_cast<std::size_t>(i)].primed = false; }

  const Vec3& position(int i) const { return unit_[static_cast<std::size_t>(i)].r; }
  const Vec3& rate() const { return rate_lp_; }
  const Vec3& angular_accel() const { return rate_dot_; }
  // s the last update_rate spanned (0: the terms held, nothing to learn from).
  double dt() const { return dt_; }

 private:
  struct Unit {
    Vec3 r = Vec3::Zero();       // position from the common point (m)
    Mat3 info = Mat3::Zero();    // Σ λ^k AᵀA, the regression's information
    Vec3 moment = Vec3::Zero();  // Σ λ^k Aᵀe
    double residual_var = 1.0;   // learned mean square of what r does not explain (m²/s⁴)
    double residual_age = 0.0;   // s of learning it
    Vec3 accel_lp = Vec3::Zero();
    Vec3 accel_mean = Vec3::Zero();
    double primed_age = 0.0;  // s since the band-pass started
    bool primed = false;
  };
  Mat3 motion() const;  // A = [ω̇]× + [ω]×²

  std::array<Unit, kMaxImus> unit_{};
  Vec3 rate_lp_ = Vec3::Zero();
  Vec3 rate_dot_ = Vec3::Zero();
  Mat3 motion_lp_ = Mat3::Zero();    // A low-passed as the accelerometers are for learning
  Mat3 motion_mean_ = Mat3::Zero();  // slow running mean of that (the band-pass)
  double motion_age_ = 0.0;          // s of the band-pass of A
  std::int64_t last_ns_ = -1;
  double dt_ = 0.0;
  bool rate_valid_ = false;
};

}  // namespace detail
}  // namespace ftimu
