// What the attitude filter derives from its configuration, once per configuration
// rather than once per sample (the coefficients of VQF's params / coefficients / state
// split). Squares are taken here exactly as the step took them, so the step's
// arithmetic, and its results, are the same bit for bit.
#pragma once

#include "ftimu/core/estimation/filter_config.hpp"
#include "ftimu/core/estimation/rest_detector.hpp"
#include "ftimu/core/estimation/rotation.hpp"
#include "ftimu/core/estimation/tilt_check.hpp"

namespace ftimu {

struct AttitudeFilterCoefficients {
  explicit AttitudeFilterCoefficients(const FilterConfig& c)
      : gravity_force(0.0, 0.0, -c.gravity),
        min_accel(kMinAccelFraction * c.gravity),
        gyro_noise_var(c.gyro_noise_density * c.gyro_noise_density),
        bias_walk_var(c.gyro_bias_random_walk * c.gyro_bias_random_walk),
        accel_noise_var(c.accel_noise_density * c.accel_noise_density),
        mag_noise_var(c.mag_noise_density * c.mag_noise_density),
        initial_tilt_var(c.initial_tilt_sigma * c.initial_tilt_sigma),
        initial_heading_var(c.initial_heading_sigma * c.initial_heading_sigma),
        initial_bias_var(c.initial_bias_sigma * c.initial_bias_sigma),
        rest_rate_var(c.rest_max_rate * c.rest_max_rate),
        accel_spread_prior(c.accel_norm_tolerance * c.gravity * c.accel_norm_tolerance * c.gravity),
        rest(c),
        tilt(tilt_check_limits(c.alignment_window, c.alignment_tilt, c.gravity)) {}

  // Below this fraction of g the accelerometer carries no usable direction (free fall,
  // or a sensor reading zero): the step is gyro-only.
  static constexpr double kMinAccelFraction = 0.2;

  Vec3 gravity_force;          // C_BE·g's earth vector: the specific force at rest, m/s² NED
  double min_accel;            // kMinAccelFraction·g, m/s²
  double gyro_noise_var;       // (rad/s)²/Hz: Q's attitude block per second
  double bias_walk_var;        // (rad/s)²/s: Q's bias block per second
  double accel_noise_var;      // (m/s²)²/Hz: R's accelerometer block per unit rate
  double mag_noise_var;        // |M_E|²/Hz
  double initial_tilt_var;     // rad²
  double initial_heading_var;  // rad²
  double initial_bias_var;     // (rad/s)²
  double rest_rate_var;        // (rad/s)²: the rotation a still window may hide
  double accel_spread_prior;   // (m/s²)²: the prefilter's spread before one is learned
  RestThresholds rest;
  TiltCheckLimits tilt;  // the aligning test (tilt_check.hpp)
};

}  // namespace ftimu
