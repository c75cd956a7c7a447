// Tuning of the per-IMU attitude UKF: section `filter:` of config/ftimu.yaml.
// Every field is one row below (setting.hpp): key, type, unit, range, reload,
// meaning, default. Defaults are physical figures for low-cost MEMS IMUs
// (MPU-9250 / ICM-20948 / BMI088 class), not fitted to one recording. Every key
// reloads live (SIGHUP): each reader thread takes the new set between samples.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "ftimu/core/config/setting.hpp"
#include "ftimu/core/estimation/sample_gate.hpp"

namespace ftimu {

// clang-format off
// Scaled unscented transform (paper eqs. 7-12; docs/PAPER-NOTES.md: use a weight set
// that sums to one, not eq. 16). lambda = alpha^2 (n + kappa) - n.
#define FTIMU_UNSCENTED_SETTINGS(X)                                                                \
  /* alpha = 0 collapses every sigma point onto the mean; alpha > 1 spreads them beyond the        \
     region where the linearisation error is bounded (Julier's scaled transform). */               \
  X(double, alpha, "1", in_left_open(0.0, 1.0), kLive,                                             \
    "spread of the sigma points (1 with kappa = 0: +-sqrt(n) sigma)", 1.0)                         \
  X(double, beta, "1", kNonNegative, kLive,                                                        \
    "prior knowledge of the distribution; 2 is optimal for Gaussians", 2.0)                        \
  /* kappa >= 0 keeps n + kappa > 0 for every state size n, so lambda + n stays positive. */       \
  X(double, kappa, "1", kNonNegative, kLive, "secondary scaling", 0.0)

#define FTIMU_FILTER_SETTINGS(X)                                                                   \
  X(UnscentedConfig, unscented, "", kAnyValue, kLive,                                              \
    "Scaled unscented transform: lambda = alpha^2 (n + kappa) - n.")                               \
  /* Process model (paper eq. 3). The gyro is the process input. */                                \
  X(double, gyro_noise_density, "rad/s/sqrt(Hz)", kPositive, kLive,                                \
    "gyro white noise plus integration and timing error; drives the attitude process noise",       \
    2.0e-3)                                                                                        \
  /* Zero would freeze the bias estimate after start-up: its covariance could only shrink. */      \
  X(double, gyro_bias_random_walk, "rad/s/sqrt(s)", kPositive, kLive,                              \
    "how fast the gyro bias may wander", 5.0e-5)                                                   \
  X(double, gyro_bias_time_constant, "s", kPositive, kLive,                                        \
    "tau_b of the first-order Markov bias model (eq. 3)", 3600.0)                                  \
  /* Accelerometer output C_BE(q) g (eq. 4), valid without acceleration: its noise is set          \
     for a manoeuvring vehicle, and grows further with the departure from 1 g. */                  \
  X(double, accel_filter_time_constant, "s", kNonNegative, kLive,                                  \
    "linear acceleration is low-passed (2nd order) in a gyro-strapdown frame before fusion; "      \
    "gravity passes with no lag. 0 = raw samples", 3.0)                                            \
  /* The prefilter adds the variance it learns (accel_prefilter.hpp): the force's spread        \
     about its low-passed mean, as one sample's worth, larger while it holds few samples. */       \
  X(double, accel_noise_density, "m/s^2/sqrt(Hz)", kPositive, kLive,                               \
    "sensor noise: per-sample variance = density^2 * rate (plus the prefilter's learned spread)",  \
    0.05)                                                                                          \
  X(double, accel_norm_tolerance, "fraction of g", kPositive, kLive,                               \
    "| |a| - g | / g of the prefiltered force at which the sensor variance doubles (it scales "     \
    "with 1 + (dev/tol)^2); times g, the spread assumed before the prefilter learns one", 0.05)   \
  X(double, accel_gate, "NIS", kPositive, kLive,                                                   \
    "chi^2 with 3 dof (16.27 = 99.9 %); beyond it the noise is inflated until NIS equals "         \
    "the gate (robust update)", 16.27)                                                             \
  /* Magnetometer output C_BE(q) M_E (eq. 4), trusted for heading only: the filter fuses           \
     the heading of the tilt-compensated field so that a magnetic disturbance cannot tilt          \
     roll and pitch. Units of |M_E|, the field learned at start-up. */                             \
  X(double, mag_noise_density, "|M_E|/sqrt(Hz)", kPositive, kLive,                                 \
    "per-sample variance = density^2 * rate", 0.02)                                                \
  X(double, mag_norm_tolerance, "fraction of |M_E|", kPositive, kLive,                             \
    "field-strength departure at which the variance doubles", 0.05)                                \
  X(double, mag_dip_tolerance, "rad", kPositive, kLive,                                            \
    "dip-angle departure at which the variance doubles", 0.05)                                     \
  X(double, mag_reject_norm, "fraction of |M_E|", kPositive, kLive,                                \
    "beyond it the sample is not fused", 0.25)                                                     \
  /* A dip departure cannot exceed pi: a larger threshold would silently mean "never". */          \
  X(double, mag_reject_dip, "rad", in_left_open(0.0, kSettingPi), kLive,                           \
    "beyond it the sample is not fused", 0.25)                                                     \
  X(double, mag_gate, "NIS", kPositive, kLive,                                                     \
    "chi^2 with 1 dof (10.83 = 99.9 %), robust as accel_gate", 10.83)                              \
  X(double, mag_relearn_after, "s", kNonNegative, kLive,                                           \
    "a field rejected this long, and steady, becomes the new reference (a new site or a "          \
    "changed airframe); 0 = never", 30.0)                                                          \
  X(double, declination, "rad", in_closed(-kSettingPi, kSettingPi), kLive,                         \
    "magnetic declination, added to the heading", 0.0)                                             \
  /* Initialisation and time. A sigma beyond pi is no longer an angle uncertainty: the             \
     sigma points would wrap around. */                                                            \
  /* Levelled on one raw sample, which in the air or on running rotors is off by tens of         \
     degrees (the ANSFL Phantom's first samples: 20-60 deg): told 0.05 rad, the filter took        \
     the accelerometer's correction of that error for gyro bias. */                                \
  X(double, initial_tilt_sigma, "rad", in_left_open(0.0, kSettingPi), kLive,                       \
    "roll/pitch sigma after the accelerometer levelling (one raw sample)", 0.5)                    \
  X(double, initial_heading_sigma, "rad", in_left_open(0.0, kSettingPi), kLive,                    \
    "heading sigma after the magnetometer alignment", 0.2)                                         \
  X(double, initial_bias_sigma, "rad/s", kPositive, kLive,                                         \
    "gyro bias sigma at start (uncalibrated MEMS: zero-rate tolerance up to +-5 deg/s = "          \
    "0.09 rad/s)", 0.05)                                                                           \
  X(double, max_sample_gap, "s", kPositive, kLive,                                                 \
    "a longer gap between samples re-initialises the filter", 0.25)                                \
  /* The aligning test (tilt_check.hpp) of a filter levelled on one sample with nothing        \
     better to start from (no healthy IMU to seed it, no saved state): its output is flagged     \
     `aligning` until the tilt is shown within alignment_tilt. */                                \
  X(double, alignment_tilt, "rad", in_left_open(0.0, 0.5), kLive,                                  \
    "the tilt error a levelled filter must be shown within before its attitude is aligned "        \
    "(at rest: half of it against the still accelerometer; in motion: the tilt leak of the "       \
    "velocity over two windows in a row)", 0.05)                                                   \
  X(double, alignment_window, "s", in_closed(0.0, 120.0), kLive,                                   \
    "in motion, the window over which the horizontal velocity the filter's attitude (turned "      \
    "on by the gyro) integrates may show no trend beyond gravity * alignment_tilt; 0 = no "        \
    "test (aligned at once)", 10.0)                                                                \
  /* Zero-rate update (rest_detector.hpp): while the vehicle stands still the mean gyro            \
     reading is the bias, fused as a measurement of it (a flight stack's gyro calibration          \
     before arming, done continuously). Thresholds sit several times above a still board's         \
     noise (MPU-9250: 0.02 m/s^2, 0.0012 rad/s; the BROAD recordings' IMU 0.07 m/s^2,              \
     0.0018 rad/s) and below what running rotors shake into it (a few tenths of m/s^2).            \
     A window needs two samples at any rate the daemon takes; beyond a minute the update           \
     would come too late to matter and a slow drift of the board would blur its mean. */           \
  X(double, rest_window, "s", in_closed(0.0, 60.0), kLive,                                         \
    "length of one stillness test of the zero-rate update (while the vehicle stands still "        \
    "the mean gyro reading is the bias, fused as a measurement of it); 0 = no zero-rate "          \
    "update", 0.5)                                                                                 \
  X(double, rest_gyro_std, "rad/s", kPositive, kLive,                                              \
    "largest per-axis gyro sigma within a still window", 0.01)                                     \
  X(double, rest_accel_std, "m/s^2", kPositive, kLive,                                             \
    "largest per-axis accelerometer sigma within a still window (running rotors shake the "        \
    "board far beyond it)", 0.2)                                                                   \
  X(double, rest_max_rate, "rad/s", kPositive, kLive,                                              \
    "the slowest rotation the test need not see: sigma of \"true rate = 0\", and (times "          \
    "rest_window) the turn of gravity or field allowed between two still windows", 0.005)          \
  /* Surface gravity spans 9.78 (equator) to 9.83 (poles); outside [9.7, 9.9] the value is         \
     a unit mistake (g instead of m/s^2) or a typo, not a location. */                             \
  X(double, gravity, "m/s^2", in_closed(9.7, 9.9), kLive, "local gravity magnitude", 9.80665)  \
  X(IngressConfig, ingress, "", kAnyValue, kLive,                                                  \
    "Ingress checks (sample_gate.hpp): each sample judged before the filter sees it; a "          \
    "refused one is counted by reason and the filter predicts through it.")
// clang-format on

struct UnscentedConfig {
  FTIMU_UNSCENTED_SETTINGS(FTIMU_SETTING_FIELD)
  bool operator==(const UnscentedConfig&) const = default;
};
FTIMU_SETTINGS(UnscentedConfig, FTIMU_UNSCENTED_SETTINGS)

struct FilterConfig {
  FTIMU_FILTER_SETTINGS(FTIMU_SETTING_FIELD)
  bool operator==(const FilterConfig&) const = default;
};
FTIMU_SETTINGS(FilterConfig, FTIMU_FILTER_SETTINGS)

// The rules between keys of `filter:` (setting_checks.hpp), for validate and the reference.
std::span<const SettingRule> filter_rules();

// The ranges of every row and the rules between keys (pure; the YAML layer adds
// file:line:col). Key paths start with `prefix`.
std::vector<ConfigIssue> validate(const FilterConfig& config, const std::string& prefix = "filter");

}  // namespace ftimu
