// The gyro's accelerometer witness where no magnetometer is (eq. 34's kind): the
// velocity that each IMU's own gyro and accelerometer integrate since the gyros last
// agreed, in the body frame.
//
// Why a velocity, not the accelerometer residual. A multirotor's specific force points
// along its thrust axis: banked 25° in a slalom, every accelerometer reads "level", and
// the residual measured − C_BE(q)g of a *correct* filter is g·sin 25° ≈ 4 m/s². Judged
// as tilt error, that residual favours whichever filter looks level: on the ANSFL
// Phantom flights a filter driven by a 0.5 rad/s gyro bias drifted towards level in one
// bank, its residual fell below the healthy one's, and the healthy IMU was isolated in
// 127 of 468 duplex runs (docs/FDIR.md, "The gyro's witness without a magnetometer").
// Over a second of such flight the accelerometer cannot tell the two tilts apart; what
// tells them apart is time. A vehicle's velocity stays bounded (the law that
// tools/multirotor_reference.py builds its reference from): the healthy IMU's integral
// of measured − predicted gravity is the vehicle's own velocity change, a few m/s that
// a slalom takes back, while a drifting tilt θ(t) = δb·t adds g·δb·t²/2 that nothing
// takes back.
//
// How: from a start at the filter's predicted gravity (what a still accelerometer reads,
// m/s², body frame), the gravity is turned by the IMU's own bias-corrected gyro, as the
// body-frame vector of a fixed earth vector turns (−ω dt), and the velocity integrates
// accelerometer − gravity, turned the same way. No filter update enters after the
// start: the UKF's own correction would otherwise hide a drift that it absorbs.
// The voter learns the healthy level of that velocity from a probe run of the same
// kind restarted every window (voter_channel.cpp), so a vehicle that manoeuvres hard
// needs a larger velocity to convict than one carried by hand.
#pragma once

#include "ftimu/core/estimation/rotation.hpp"

namespace ftimu::detail {

struct VelocityWitness {
  Vec3 gravity = Vec3::Zero();   // m/s², body frame: a still accelerometer's reading
  Vec3 velocity = Vec3::Zero();  // m/s, body frame: velocity change since the start
  double age = -1.0;             // s since the start; < 0: not started

  bool started() const { return age >= 0.0; }
  void stop() { age = -1.0; }
  // Starts from the gravity a filter predicts for this IMU (its accel_predicted).
  void start(const Vec3& still_reading);
  // One sample of dt s: `turn` takes a body-frame vector of a fixed earth vector to the
  // new body frame (exp(ω dt)⁻¹ for the bias-corrected rate ω, eq. 3's process model),
  // and the accelerometer read `accel` (m/s²). Does nothing before a start.
  void advance(const Quat& turn, const Vec3& accel, double dt);
};

}  // namespace ftimu::detail
