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

#include "ftimu/core/config/setting.hpp"
#include "ftimu/core/estimation/imu_sample.hpp"

namespace ftimu {

// clang-format off
#define FTIMU_INGRESS_SETTINGS(X)                                                                  \
  X(double, accel_range, "m/s^2", kPositive, kLive,                                                \
    "largest accelerometer reading per axis; beyond it the sample is refused (32 g: no part "      \
    "of the class reads more)", 313.8)                                                             \
  X(double, gyro_range, "rad/s", kPositive, kLive,                                                 \
    "largest gyro reading per axis; beyond it the sample is refused (4000 deg/s)", 69.8)           \
  X(double, mag_range, "log unit", kPositive, kLive,                                               \
    "largest magnetometer reading per axis; beyond it only the magnetometer is dropped (above "    \
    "any part in uT, gauss or mG)", 1e5)                                                           \
  X(double, max_angular_accel, "rad/s^2", kPositive, kLive,                                        \
    "the gyro's change since the last accepted sample may be this times the time between "         \
    "them (twice the largest of the real recordings)", 2000.0)                                     \
  X(double, min_gyro_step, "rad/s", kPositive, kLive,                                              \
    "the gyro's change per sample is refused only beyond this, at any rate", 10.0)                 \
  X(int, max_step_rejects, "samples", in_closed(0, 100), kLive,                                    \
    "gyro steps refused in a row before the new level is taken (a step that stays is the "         \
    "fault monitor's to judge)", 2)                                                                \
  /* Below the step bound, the filter's spike guard (spike_guard.hpp). */                          \
  X(double, spike_angle, "rad", kPositive, kLive,                                                  \
    "a gyro change that would turn the attitude by more than this in its sample period is held "   \
    "back one sample, and dropped if the next sample takes it back (0.2 deg)", 0.0035)             \
  X(double, spike_sigmas, "1", kPositive, kLive,                                                   \
    "and is more than this many times the IMU's own learned sample-to-sample change "              \
    "(vibration)", 6.0)                                                                            \
  X(double, spike_learn_time, "s", kPositive, kLive,                                               \
    "time constant over which the sample-to-sample change is learned", 2.0)                        \
  X(int, spike_max_samples, "samples", in_closed(1, 4), kLive,                                     \
    "longest run of such samples held; not back after it, they are taken as they read (the "     \
    "fault monitor judges a change that stays)", 2)
// clang-format on

struct IngressConfig {
  FTIMU_INGRESS_SETTINGS(FTIMU_SETTING_FIELD)
  bool operator==(const IngressConfig&) const = default;
};
FTIMU_SETTINGS(IngressConfig, FTIMU_INGRESS_SETTINGS)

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
  // The last accepted sample is a gyro step beyond the bound that stayed for
  // max_step_rejects samples: taken (the level may be real), but the fault monitor
  // is told, as direct evidence against this IMU's gyro (voter_output.cpp).
  bool took_step() const { return took_step_; }
  // A reopened link: the next sample has no predecessor to be compared with.
  void restart() { have_last_ = false, step_rejects_ = 0, took_step_ = false, last_seen_ns_ = 0; }

 private:
  IngressConfig config_;
  IngressCounters counters_;
  bool have_last_ = false;
  Vec3 last_gyro_ = Vec3::Zero();
  std::int64_t last_t_ns_ = 0;     // of the last accepted sample
  std::int64_t last_seen_ns_ = 0;  // of the last sample the step test saw
  int step_rejects_ = 0;
  bool took_step_ = false;
};

}  // namespace ftimu
