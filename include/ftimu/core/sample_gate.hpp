// Ingress plausibility: each IMU sample is judged before any filter sees it
// (issue 23: one bad sample never reaches the controller).
//
// Why: a corrupted frame that passes its CRC (a board's own bug, a bit flip before
// the checksum, a driver that scales wrongly) can carry any value. Fed to the UKF, one
// gyro sample of 1e30 rad/s turned the published attitude by 90° within 25 ms while
// the status still said ok; one of 30 rad/s, in range for the part, moved it 4° for
// good. Such a sample is not a measurement: it is dropped here, counted by reason, and
// the filter predicts through the gap as for a missed sample (the pairer then sees that
// IMU's sample missing: a burst of rejections becomes a lossy link, a link fault).
//
// The checks, per sample:
// - every field finite (a NaN magnetometer only drops the magnetometer);
// - each axis within the range no part of the class exceeds (accelerometer ±32 g,
//   gyro ±4000 °/s; magnetometer 1e5 in the log's unit, beyond any part in µT, gauss
//   or mG);
// - the gyro's change since the last accepted sample within what a rigid vehicle can
//   do in that time, `max_angular_accel` · dt, and never less than `min_gyro_step`.
//   Real recordings (tests/data, ../shared/data) change by at most 1.5 rad/s per
//   sample on a quadrotor (four Xsens DOTs at 120 Hz: 175 rad/s²), 0.8 on a PX4 flight
//   (250 Hz) and 4.8 rad/s hand-held and tapped (BROAD, 286 Hz: 1,371 rad/s²): the
//   defaults (10 rad/s per sample, 2,000 rad/s²) are twice the largest of them. After
//   `max_step_rejects` rejections in a row the new level is taken: a step that stays
//   is the fault monitor's to judge, not a spike.
// Pure: no clock, no I/O, no allocation.
#pragma once

#include <cstdint>

#include "ftimu/core/imu_sample.hpp"

namespace ftimu {

struct IngressConfig {
  double accel_range = 313.8;         // m/s² per axis (32 g)
  double gyro_range = 69.8;           // rad/s per axis (4000 °/s)
  double mag_range = 1e5;             // per axis, in the log's unit
  double max_angular_accel = 2000.0;  // rad/s²: the gyro's step bound per second
  double min_gyro_step = 10.0;        // rad/s: the step bound at any rate
  int max_step_rejects = 2;           // rejections in a row before a new level is taken
};

enum class SampleVerdict : std::uint8_t {
  kAccepted = 0,
  kNotFinite,   // accelerometer or gyro not finite
  kOutOfRange,  // accelerometer or gyro beyond its range
  kGyroStep,    // gyro changed faster than a vehicle can turn
};

struct IngressCounters {
  std::uint64_t not_finite = 0;
  std::uint64_t out_of_range = 0;
  std::uint64_t gyro_step = 0;
  std::uint64_t mag_dropped = 0;  // samples kept without their magnetometer (not finite, range)
  std::uint64_t rejected() const { return not_finite + out_of_range + gyro_step; }
};

class SampleGate {
 public:
  SampleGate() = default;
  explicit SampleGate(const IngressConfig& config) : config_(config) {}
  void set_config(const IngressConfig& config) { config_ = config; }
  // The verdict on `s`; kAccepted: step the filter with it (its magnetometer may have
  // been dropped: mag_valid false). Anything else: leave it out.
  SampleVerdict check(ImuSample& s);
  const IngressCounters& counters() const { return counters_; }
  // A reopened link: the next sample has no predecessor to be compared with.
  void restart() { have_last_ = false, step_rejects_ = 0; }

 private:
  IngressConfig config_;
  IngressCounters counters_;
  bool have_last_ = false;
  Vec3 last_gyro_ = Vec3::Zero();
  std::int64_t last_t_ns_ = 0;
  int step_rejects_ = 0;
};

}  // namespace ftimu
