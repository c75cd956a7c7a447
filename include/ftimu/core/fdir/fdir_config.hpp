// Tuning of the fault monitor and voter (paper section IV, eqs. 24-35) and of the
// time pairing of the IMUs' frames: sections `pairing:` and `fdir:` of
// config/ftimu.yaml. Every field is one row below (setting.hpp); every key
// reloads live (SIGHUP): the voter thread takes the new set between two votes.
//
// Every window k of the paper is given here in seconds, not samples, so a tuning
// holds at any sample rate: a condition "for all h in [k - k_Z, k]" is read as
// "has held without a break for at least window seconds". Thresholds carry the
// unit of the quantity they bound: accelerometer m/s^2, gyroscope rad/s,
// magnetometer fractions of |M_E| (the field each filter learned at start-up).
//
// The defaults were tuned on simulated flights of the `paper` profile with seeds
// 1-10 and verified on other seeds and on the `aggressive` and `hover` profiles
// and on the real recordings of tests/data (docs/FDIR.md).
#pragma once

#include <span>
#include <string>
#include <vector>

#include "ftimu/core/config/setting.hpp"
#include "ftimu/core/fdir/fdir_sensor_config.hpp"

namespace ftimu {

// clang-format off
// Frames closer in time than tolerance_periods form one set; a set waits at most
// max_wait_periods for a late IMU before it is emitted without it. In sample periods,
// not seconds, so that the defaults hold at any IMU rate (CONVENTIONS.md: rows pair
// "within half a sample period"): seconds tuned at 200 Hz dropped two frames in three at
// 1 kHz (found by the 1 kHz soak, docs/RELIABILITY.md). The period is the daemon's
// daemon.sample_rate; ftimu-replay measures it in the logs.
#define FTIMU_PAIRING_SETTINGS(X)                                                                  \
  /* Past half a period, two consecutive frames of one IMU would be one set's. */                  \
  X(double, tolerance_periods, "sample periods", in_left_open(0.0, 0.5), kLive,                    \
    "frames closer than this form one set; half a period pairs any phase of two clocks", 0.5)      \
  /* The pairer holds 32 frames per IMU: a longer wait would overflow it. */                       \
  X(double, max_wait_periods, "sample periods", in_closed(0.0, 16.0), kLive,                       \
    "then the set goes out without the late IMU (a missed sample of that IMU)", 2.0)

// Thresholds from the vehicle's own data (healthy_spread.hpp): every threshold of
// eqs. 24-35 is the floor of one that grows with the healthy spread of the difference
// it bounds, learned in flight while the IMUs agree.
#define FTIMU_SPREAD_SETTINGS(X)                                                                   \
  X(double, factor, "1", in_closed(0.0, 50.0), kLive,                                              \
    "every threshold above is at least this many healthy sigma of the difference it bounds, "      \
    "learned per axis in flight while the IMUs agree (0: the thresholds above, fixed)", 5.0)       \
  X(double, time_constant, "s", kPositive, kLive, "memory of that learned spread", 20.0)           \
  /* A bias that vibration hides sample by sample shows in its mean. */                            \
  X(double, slow_time_constant, "s", kPositive, kLive,                                             \
    "eqs. 24-35 also judge the differences and residuals low-passed with this time "               \
    "constant, each against the spread of that low-pass (a bias hidden in vibration shows "        \
    "in its mean)", 0.25)

// The lever arm between the IMUs (lever_arm.hpp): their positions relative to each
// other, learned in flight, move every accelerometer to one common point.
#define FTIMU_LEVER_ARM_SETTINGS(X)                                                                \
  X(double, time_constant, "s", kNonNegative, kLive,                                               \
    "memory of the learned positions of the IMUs relative to each other, whose rotation "         \
    "terms are removed from every accelerometer before it is compared (0: not compensated)",      \
    30.0)                                                                                          \
  /* At 0.02 s a 0.1 m lever arm's term falls from 0.9 to 0.4 m/s^2 (p99, 0.25 s low-pass)      \
     on the ANSFL flights; 0.1 s leaves 0.6 (the compensation lags the manoeuvre). */             \
  X(double, rate_time_constant, "s", kPositive, kLive,                                             \
    "low-pass of the body rate before it is differentiated into the angular acceleration",        \
    0.02)                                                                                          \
  X(double, max_offset, "m", kPositive, kLive,                                                     \
    "prior sigma and bound of a learned position (an IMU farther from the others than this "      \
    "is not on one rigid body)", 0.5)

// Each IMU's clock lag (clock_lag.hpp): learned in flight from the gyros; each IMU is
// compared at its own sample nearest one common instant (reading_history.hpp).
#define FTIMU_CLOCK_LAG_SETTINGS(X)                                                                \
  X(double, time_constant, "s", kNonNegative, kLive,                                               \
    "memory of each IMU's learned clock lag relative to the others'; each IMU is compared at "   \
    "its own sample nearest one common instant (0: at their latest samples)",                     \
    30.0)                                                                                          \
  /* At most 25 ms: two IMUs are read up to 2 max_lag apart from 64 frames of history       \
     (reading_history.hpp), 64 ms at 1 kHz less a 100 Hz magnetometer's interval. */            \
  X(double, max_lag, "s", in_closed(0.001, 0.025), kLive,                                          \
    "prior sigma and bound of a learned lag (stamps farther apart are not one vehicle's "         \
    "instant)", 0.02)

// Each magnetometer's scale relative to the others (mag_scale.hpp), learned in flight
// from how the readings change: the magnetometers are compared as m / (|M_E| g_i).
#define FTIMU_MAG_SCALE_SETTINGS(X)                                                                \
  X(double, time_constant, "s", kNonNegative, kLive,                                               \
    "memory of each magnetometer's learned scale relative to the others' (0: compared over "      \
    "each filter's |M_E|, which holds the unit's hard iron)",                                      \
    60.0)                                                                                          \
  X(double, max_ratio, "1", in_closed(1.0, 100.0), kLive,                                          \
    "bound of a learned scale against the set's mean, either way", 3.0)

// Intermittent gyro faults: samples the spike guard dropped (spike_guard.hpp), one at a
// time harmless, as a run direct evidence against that IMU's gyro.
#define FTIMU_INTERMITTENT_SETTINGS(X)                                                             \
  /* A healthy board drops none on the DOT flights and the PX4 log, at most 0.1 % of its          \
     samples in BROAD's tapping trial (0.2 per second at 200 Hz). */                               \
  X(double, spikes, "samples", in_closed(1.0, 1000.0), kLive,                                      \
    "gyro spikes dropped within about fdir.intermittent.window (a count that decays with "         \
    "that time constant) that make the gyro's own evidence of a fault: isolated at once",          \
    5.0)                                                                                           \
  X(double, window, "s", kPositive, kLive, "time constant of that count", 2.0)

// The preflight consistency check (preflight_check.hpp): what each IMU reads while the
// vehicle stands still, against what a healthy part of its type reads there and what two
// such parts can differ by. Beyond a bound, a static difference is a fault (or, when
// nothing tells which part is wrong, the automaton is Undecidable and the output
// degraded), never learned away as an offset. The bounds are for uncalibrated MEMS parts
// (datasheet tolerances, docs/FDIR.md "Preflight consistency"), so a healthy vehicle is
// never refused; with calibrated parts they can be narrowed (PX4 arms within 0.7 m/s^2).
#define FTIMU_PREFLIGHT_SETTINGS(X)                                                                \
  X(double, window, "s", in_left_open(0.0, 60.0), kLive,                                           \
    "the rest the check needs before it judges; its means are running means over the rest "        \
    "so far, then low-passes with this time constant",                                             \
    1.0)                                                                                           \
  /* Zero-g offset of an uncalibrated part up to 80 mg (MPU-9250 z axis) and 3 % of scale:         \
     1.1 m/s^2 of norm; two such parts +-60 mg apart on an axis and mounted 2 deg apart:           \
     1.5 m/s^2. A board rotation mis-set by 90 deg is 14 m/s^2 off. */                             \
  X(double, accel, "m/s^2", kNonNegative, kLive,                                                   \
    "at rest, the largest departure of an accelerometer's norm from gravity, and the largest "     \
    "difference of two accelerometers (0: not checked)",                                           \
    1.5)                                                                                           \
  /* Zero-rate offset up to +-20 deg/s (MPU-6050; +-5 MPU-9250, +-1 BMI088): 0.35 rad/s. */        \
  X(double, gyro, "rad/s", kNonNegative, kLive,                                                    \
    "at rest, the largest gyro reading (its turn-on bias; 0: not checked)", 0.4)                   \
  /* Two healthy DOTs of the ANSFL flights, one poorly calibrated: up to 37 deg apart. At 60       \
     deg of dip a board upside down is 120 deg off, a yaw mis-set by 180 deg 60, by 90 deg 41      \
     (90 at the equator). Not a norm: each IMU's magnetometer may read in its own unit. */         \
  X(double, mag_angle, "rad", in_closed(0.0, kSettingPi), kLive,                                   \
    "at rest, the largest angle between two magnetometers' fields (45 deg; 0: not checked)",       \
    0.785)

// Sensor-level reconfiguration (sensor_feed.hpp): an isolated accelerometer or
// magnetometer costs its IMU that sensor, not its filter.
#define FTIMU_RECONFIGURATION_SETTINGS(X)                                                          \
  X(bool, enabled, "", kAnyValue, kLive,                                                           \
    "the filter of an IMU whose accelerometer or magnetometer is isolated goes on with another "   \
    "IMU's healthy one, turned into its frame, and stays in the output while its gyro is "         \
    "healthy (off: any isolated sensor takes its IMU out of the output)",                          \
    true)                                                                                          \
  /* Two sample periods at 100 Hz, ten at 200 Hz: a late frame, not a lost link. */                \
  X(double, max_source_age, "s", in_left_open(0.0, 1.0), kLive,                                    \
    "a source IMU's reading older than this is not fed: that step goes on without the sensor",     \
    0.05)

// The link automaton of each IMU: missing and stalled samples.
#define FTIMU_LINK_FDIR_SETTINGS(X)                                                                \
  /* At most daemon.link_timeout (rule in config.cpp). */                                          \
  X(double, timeout, "s", kPositive, kLive,                                                        \
    "no sample this long: fault of that IMU (stalled stream)", 0.05)                               \
  X(double, missed_fraction, "1", in_left_open(0.0, 1.0), kLive,                                   \
    "average share of missed samples beyond it: fault", 0.2)                                       \
  X(double, window, "s", kPositive, kLive, "time constant of that average", 1.0)                   \
  X(double, probation, "s", kNonNegative, kLive,                                                   \
    "continuous samples before re-admission", 1.0)

// Hardware voting (VoteMode::kTriplex): per sensor, the far reading from the mean of
// the nearest two is flagged when beyond the threshold for `persistence`.
#define FTIMU_TRIPLEX_FDIR_SETTINGS(X)                                                             \
  X(double, accel_threshold, "m/s^2", kPositive, kLive,                                            \
    "far accelerometer reading vs the mean of the nearest two", 0.8)                               \
  X(double, gyro_threshold, "rad/s", kPositive, kLive,                                             \
    "far gyro reading vs the mean of the nearest two (after the initial-bias correction)",         \
    0.1)                                                                                           \
  X(double, mag_threshold, "|M_E|", kPositive, kLive,                                              \
    "far magnetometer reading vs the mean of the nearest two", 0.15)                               \
  X(double, persistence, "s", kNonNegative, kLive, "how long it must hold", 0.05)

// What is published and how source switches stay bumpless. Angles beyond pi are not
// rotations any more.
#define FTIMU_VOTER_OUTPUT_SETTINGS(X)                                                             \
  X(double, blend_time_constant, "s", kPositive, kLive,                                            \
    "a source switch's offset decays with this time constant", 0.3)                                \
  X(double, alignment_time_constant, "s", kPositive, kLive,                                        \
    "learns each filter's rotation to the blend", 10.0)                                            \
  /* A restart levels on one vibrating sample: a few hundredths off. */                            \
  X(double, readmit_attitude, "rad", in_left_open(0.0, kSettingPi), kLive,                         \
    "a recovered or restarted filter rejoins when its tilt is within this of a healthy one",       \
    0.15)                                                                                          \
  /* Two healthy filters of our simulator: 0.26 deg of aligned tilt apart at the median,  \
     so one that agrees is in at once; one 2 deg off (a cleared gyro bias) waits. */         \
  X(double, rejoin_attitude, "rad", in_left_open(0.0, kSettingPi), kLive,                          \
    "a filter that comes back (re-admitted, restarted, switched to another IMU's sensor) "        \
    "rejoins the output when its tilt, mapped by its learned alignment, is within this of "       \
    "every filter in the output",                                                                  \
    0.02)                                                                                          \
  X(double, max_step, "rad", in_left_open(0.0, kSettingPi), kLive,                                 \
    "a switch offset beyond this is not blended but stepped (reset_counter / "                     \
    "delta_q_reset published)", 0.5)

// The rows of FdirConfig after its three sensor automata (accel, gyro, mag:
// fdir_sensor_config.hpp).
#define FTIMU_FDIR_SETTINGS(X)                                                                     \
  /* The paper's "initial time" at which b_0i is taken; the vehicle is on the ground. */           \
  X(double, startup_time, "s", kNonNegative, kLive,                                                \
    "the automata start this long after every filter is initialised; meanwhile the static "        \
    "differences between the IMUs and the references are learned", 2.0)                            \
  X(double, undecidable_after, "s", kPositive, kLive,                                              \
    "an Alert that neither clears nor isolates for this long becomes Undecidable", 3.0)            \
  /* A test run open loop for long fails for healthy IMUs too (a body-fixed hard iron              \
     turns with the gyro prediction: ~0.06 |M_E| per rad turned; drag and thrust change            \
     the accelerometer), while a fault that goes on shows again in every fresh window. */          \
  X(double, undecidable_retry, "s", kPositive, kLive,                                              \
    "while Undecidable, the isolation test restarts from the current readings (baselines, "        \
    "the gyro's open-loop prediction) this often", 1.0)                                            \
  X(double, residual_time_constant, "s", kPositive, kLive,                                         \
    "low-pass of the isolation residuals (vibration aliasing)", 0.03)                              \
  X(double, offset_time_constant, "s", kPositive, kLive,                                           \
    "the static difference of two healthy IMUs (scale, bias, mounting) is learned with this "      \
    "time constant while Normal and removed before eqs. 24-29", 20.0)                              \
  /* So a fault the faulty filter starts absorbing never hides in it. */                           \
  X(double, bias_time_constant, "s", kPositive, kLive,                                             \
    "the bias the gyro isolation removes follows the filter's bias estimate with this time "       \
    "constant while the gyros agree (frozen otherwise)", 1.0)                                      \
  X(SpreadConfig, spread, "", kAnyValue, kLive,                                                    \
    "Thresholds from the vehicle's own data (docs/FDIR.md, \"Real flights\").")                    \
  X(LeverArmConfig, lever_arm, "", kAnyValue, kLive,                                              \
    "The IMUs' positions relative to each other, learned in flight (docs/FDIR.md).")             \
  X(ClockLagConfig, clock_lag, "", kAnyValue, kLive,                                              \
    "Each IMU's clock lag, learned in flight and removed (docs/FDIR.md).")                        \
  X(MagScaleConfig, mag_scale, "", kAnyValue, kLive,                                              \
    "Each magnetometer's scale relative to the others, learned in flight (docs/FDIR.md).")        \
  X(IntermittentConfig, intermittent, "", kAnyValue, kLive,                                        \
    "A run of gyro spikes is a fault of that gyro (docs/FDIR.md).")                                \
  X(PreflightConfig, preflight, "", kAnyValue, kLive,                                              \
    "What the IMUs read at rest against what healthy parts read (docs/FDIR.md).")                 \
  X(ReconfigurationConfig, reconfiguration, "", kAnyValue, kLive,                                  \
    "A fault costs one sensor, not the attitude (docs/FDIR.md, \"Reconfiguration\").")              \
  X(LinkFdirConfig, link, "", kAnyValue, kLive,                                                    \
    "The link automaton of each IMU: missing and stalled samples.")                                \
  X(TriplexFdirConfig, triplex, "", kAnyValue, kLive,                                              \
    "Hardware voting (--mode triplex): the far reading vs the mean of the nearest two.")           \
  X(VoterOutputConfig, output, "", kAnyValue, kLive,                                               \
    "What is published and how source switches stay bumpless.")
// clang-format on

struct PairingConfig {
  FTIMU_PAIRING_SETTINGS(FTIMU_SETTING_FIELD)
  bool operator==(const PairingConfig&) const = default;
};
FTIMU_SETTINGS(PairingConfig, FTIMU_PAIRING_SETTINGS)

struct SpreadConfig {
  FTIMU_SPREAD_SETTINGS(FTIMU_SETTING_FIELD)
  bool operator==(const SpreadConfig&) const = default;
};
FTIMU_SETTINGS(SpreadConfig, FTIMU_SPREAD_SETTINGS)

struct LeverArmConfig {
  FTIMU_LEVER_ARM_SETTINGS(FTIMU_SETTING_FIELD)
  bool operator==(const LeverArmConfig&) const = default;
};
FTIMU_SETTINGS(LeverArmConfig, FTIMU_LEVER_ARM_SETTINGS)

struct ClockLagConfig {
  FTIMU_CLOCK_LAG_SETTINGS(FTIMU_SETTING_FIELD)
  bool operator==(const ClockLagConfig&) const = default;
};
FTIMU_SETTINGS(ClockLagConfig, FTIMU_CLOCK_LAG_SETTINGS)

struct MagScaleConfig {
  FTIMU_MAG_SCALE_SETTINGS(FTIMU_SETTING_FIELD)
  bool operator==(const MagScaleConfig&) const = default;
};
FTIMU_SETTINGS(MagScaleConfig, FTIMU_MAG_SCALE_SETTINGS)

struct IntermittentConfig {
  FTIMU_INTERMITTENT_SETTINGS(FTIMU_SETTING_FIELD)
  bool operator==(const IntermittentConfig&) const = default;
};
FTIMU_SETTINGS(IntermittentConfig, FTIMU_INTERMITTENT_SETTINGS)

struct PreflightConfig {
  FTIMU_PREFLIGHT_SETTINGS(FTIMU_SETTING_FIELD)
  bool operator==(const PreflightConfig&) const = default;
};
FTIMU_SETTINGS(PreflightConfig, FTIMU_PREFLIGHT_SETTINGS)

struct ReconfigurationConfig {
  FTIMU_RECONFIGURATION_SETTINGS(FTIMU_SETTING_FIELD)
  bool operator==(const ReconfigurationConfig&) const = default;
};
FTIMU_SETTINGS(ReconfigurationConfig, FTIMU_RECONFIGURATION_SETTINGS)

struct LinkFdirConfig {
  FTIMU_LINK_FDIR_SETTINGS(FTIMU_SETTING_FIELD)
  bool operator==(const LinkFdirConfig&) const = default;
};
FTIMU_SETTINGS(LinkFdirConfig, FTIMU_LINK_FDIR_SETTINGS)

struct TriplexFdirConfig {
  FTIMU_TRIPLEX_FDIR_SETTINGS(FTIMU_SETTING_FIELD)
  bool operator==(const TriplexFdirConfig&) const = default;
};
FTIMU_SETTINGS(TriplexFdirConfig, FTIMU_TRIPLEX_FDIR_SETTINGS)

struct VoterOutputConfig {
  FTIMU_VOTER_OUTPUT_SETTINGS(FTIMU_SETTING_FIELD)
  bool operator==(const VoterOutputConfig&) const = default;
};
FTIMU_SETTINGS(VoterOutputConfig, FTIMU_VOTER_OUTPUT_SETTINGS)

struct FdirConfig {
  // One automaton per sensor (paper Fig. 1); their defaults are the rows of
  // fdir_sensor_config.hpp.
  SensorFdirConfig accel = accel_fdir_defaults();
  SensorFdirConfig gyro = gyro_fdir_defaults();
  MagFdirConfig mag = mag_fdir_defaults();
  FTIMU_FDIR_SETTINGS(FTIMU_SETTING_FIELD)
  bool operator==(const FdirConfig&) const = default;
};

template <class V, class... S>
requires(std::is_same_v<std::remove_const_t<S>, FdirConfig>&&...) constexpr void visit_settings(
    V&& v, S&... s) {
  visit_sensor_fdir_parts(v, s...);
  FTIMU_FDIR_SETTINGS(FTIMU_SETTING_VISIT)
}

// The rules between keys of `pairing:` (none) and `fdir:` (hysteresis pairs).
std::span<const SettingRule> fdir_rules();

std::vector<ConfigIssue> validate(const PairingConfig& config,
                                  const std::string& prefix = "pairing");
std::vector<ConfigIssue> validate(const FdirConfig& config, const std::string& prefix = "fdir");

}  // namespace ftimu
