// Tuning of the per-IMU attitude UKF. Every field: unit, meaning, default.
// Defaults are physical figures for low-cost MEMS IMUs (MPU-9250 / ICM-20948 /
// BMI088 class), not fitted to one recording. YAML: section `filter:` of
// config/ftimu.yaml, one key per field, same names.
#pragma once

#include <string>
#include <vector>

namespace ftimu {

// Scaled unscented transform (paper eqs. 7-12; docs/PAPER-NOTES.md: use a weight set that
// sums to one, not eq. 16). λ = α²(n+κ) − n.
struct UnscentedConfig {
  double alpha = 1.0;  // spread of the sigma points, (0, 1]. 1 with κ=0 puts them at ±√n σ.
  double beta = 2.0;   // prior knowledge of the distribution, ≥ 0; 2 is optimal for Gaussians.
  double kappa = 0.0;  // secondary scaling, ≥ 0 (n + κ > 0).
  bool operator==(const UnscentedConfig&) const = default;
};

struct FilterConfig {
  UnscentedConfig unscented;

  // Process model (paper eq. 3). The gyro is the process input.
  double gyro_noise_density = 2.0e-3;       // rad/s/√Hz: gyro white noise plus integration and
                                            // timing error; drives attitude process noise.
  double gyro_bias_random_walk = 5.0e-5;    // rad/s/√s: how fast the bias may wander.
  double gyro_bias_time_constant = 3600.0;  // s: τ_b, first-order Markov bias (eq. 3).

  // Accelerometer output C_BE(q)·g (eq. 4), valid without acceleration: its noise is
  // set for a manoeuvring vehicle, and grows further with the departure from 1 g.
  double accel_filter_time_constant = 3.0;  // s: linear acceleration is low-passed (2nd order)
                                            // in a gyro-strapdown frame before fusion; gravity
                                            // passes with no lag. 0: raw samples.
  double accel_noise_density = 0.05;        // m/s²/√Hz: per-sample σ² = density² · rate.
  double accel_norm_tolerance = 0.05;       // fraction of g: |‖a‖−g|/g at which σ² doubles
                                            // (σ² scales with 1 + (dev/tol)²).
  double accel_gate = 16.27;  // NIS (χ², 3 dof; 16.27 = 99.9 %) beyond which the accelerometer
                              // noise is inflated until NIS equals the gate (robust update).

  // Magnetometer output C_BE(q)·M_E (eq. 4), trusted for heading only: the filter
  // fuses the heading of the tilt-compensated field so that a magnetic disturbance
  // cannot tilt roll and pitch. Units of |M_E| (the field learned at start-up).
  double mag_noise_density = 0.02;   // |M_E|/√Hz: per-sample σ² = density² · rate.
  double mag_norm_tolerance = 0.05;  // fraction of |M_E| at which σ² doubles.
  double mag_dip_tolerance = 0.05;   // rad of dip-angle departure at which σ² doubles.
  double mag_reject_norm = 0.25;     // fraction of |M_E|: beyond it the sample is not fused.
  double mag_reject_dip = 0.25;      // rad: beyond it the sample is not fused.
  double mag_gate = 10.83;           // NIS (χ², 1 dof; 10.83 = 99.9 %), robust as accel_gate.
  double mag_relearn_after = 30.0;   // s: a field rejected this long, and steady, becomes the
                                     // new reference (a new site or a changed airframe). 0: never.
  double declination = 0.0;          // rad: magnetic declination, added to the heading.

  // Initialisation and time.
  double initial_tilt_sigma = 0.05;    // rad: roll/pitch σ after the accelerometer levelling.
  double initial_heading_sigma = 0.2;  // rad: heading σ after the magnetometer alignment.
  double initial_bias_sigma = 0.05;    // rad/s: gyro bias σ at start (uncalibrated MEMS:
                                       // zero-rate tolerance up to ±5 °/s = 0.09 rad/s).
  double max_sample_gap = 0.25;        // s: a longer gap re-initialises the filter.

  // Zero-rate update (rest_detector.hpp): while the vehicle stands still the mean gyro
  // reading is the bias, fused as a measurement of it (a flight stack's gyro calibration
  // before arming, done continuously). Thresholds sit several times above a still
  // board's noise (MPU-9250: 0.02 m/s², 0.0012 rad/s; the BROAD recordings' IMU 0.07 m/s²,
  // 0.0018 rad/s) and below what running rotors shake into it (a few tenths of m/s²).
  double rest_window = 0.5;      // s: length of one stillness test; 0: no zero-rate update.
  double rest_gyro_std = 0.01;   // rad/s: largest per-axis gyro σ within a still window.
  double rest_accel_std = 0.2;   // m/s²: largest per-axis accelerometer σ within a still window.
  double rest_max_rate = 0.005;  // rad/s: the slowest rotation the test need not see; the σ
                                 // of "true rate = 0" and, times rest_window, the turn of
                                 // gravity or field allowed between two windows.
  double gravity = 9.80665;      // m/s²: local gravity magnitude.
  bool operator==(const FilterConfig&) const = default;
};

// One validation problem: dotted key path below `filter` and what is wrong.
struct ConfigIssue {
  std::string key;
  std::string message;
  bool operator==(const ConfigIssue&) const = default;
};

// Range checks of every field (pure; the YAML layer adds file:line:col).
std::vector<ConfigIssue> validate(const FilterConfig& config, const std::string& prefix = "filter");

}  // namespace ftimu
