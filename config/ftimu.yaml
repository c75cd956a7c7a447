# ftimu configuration: the shipped defaults.
#
# Every key is listed with its built-in default; an absent key keeps that default,
# an unknown or misspelt key is an error. The values here are the defaults of the
# config structs (include/ftimu/core/*_config.hpp); a test checks that loading this
# file yields exactly those defaults, so edit both together.
# Tools check a file with `--check-config FILE`: exit status 78 (EX_CONFIG) on error.

# Per-IMU attitude UKF (struct FilterConfig).
filter:
  # Scaled unscented transform: lambda = alpha^2 (n + kappa) - n.
  unscented:
    alpha: 1.0  # 1, range (0, 1]: spread of the sigma points (1 with kappa = 0: +-sqrt(n) sigma).
    beta: 2.0   # 1, range >= 0: prior knowledge of the distribution; 2 is optimal for Gaussians.
    kappa: 0.0  # 1, range >= 0: secondary scaling.

  # Process model; the gyro is the process input.
  gyro_noise_density: 2.0e-3       # rad/s/sqrt(Hz), > 0: gyro white noise plus integration and
                                   # timing error; drives the attitude process noise.
  gyro_bias_random_walk: 5.0e-5    # rad/s/sqrt(s), > 0: how fast the gyro bias may wander.
  gyro_bias_time_constant: 3600.0  # s, > 0: tau_b of the first-order Markov bias model.

  # Accelerometer (gravity direction), valid only without acceleration.
  accel_filter_time_constant: 3.0  # s, >= 0: linear acceleration is low-passed (2nd order) in a
                                   # gyro-strapdown frame before fusion; gravity passes with no
                                   # lag. 0 = raw samples.
  accel_noise_density: 0.05   # m/s^2/sqrt(Hz), > 0: per-sample variance = density^2 * rate.
  accel_norm_tolerance: 0.05  # fraction of g, > 0: | |a| - g | / g at which the variance doubles.
  accel_gate: 16.27           # NIS, > 0: chi^2 with 3 dof (16.27 = 99.9 %); beyond it the noise
                              # is inflated until NIS equals the gate (robust update).

  # Magnetometer, trusted for heading only. Units of |M_E|, the field learned at start-up.
  mag_noise_density: 0.02   # |M_E|/sqrt(Hz), > 0: per-sample variance = density^2 * rate.
  mag_norm_tolerance: 0.05  # fraction of |M_E|, > 0: field-strength departure at which the
                            # variance doubles.
  mag_dip_tolerance: 0.05   # rad, > 0: dip-angle departure at which the variance doubles.
  mag_reject_norm: 0.25     # fraction of |M_E|, > mag_norm_tolerance: beyond it the sample is
                            # not fused.
  mag_reject_dip: 0.25      # rad, (mag_dip_tolerance, pi]: beyond it the sample is not fused.
  mag_gate: 10.83           # NIS, > 0: chi^2 with 1 dof (10.83 = 99.9 %), robust as accel_gate.
  mag_relearn_after: 30.0   # s, >= 0: a field rejected this long, and steady, becomes the new
                            # reference (a new site or a changed airframe); 0 = never.
  declination: 0.0          # rad, [-pi, pi]: magnetic declination, added to the heading.

  # Initialisation and time.
  initial_tilt_sigma: 0.05    # rad, (0, pi]: roll/pitch sigma after accelerometer levelling.
  initial_heading_sigma: 0.2  # rad, (0, pi]: heading sigma after magnetometer alignment.
  initial_bias_sigma: 0.05    # rad/s, > 0: gyro bias sigma at start (uncalibrated MEMS: up to 0.09).
  max_sample_gap: 0.25        # s, > 0: a longer gap between samples re-initialises the filter.
  gravity: 9.80665            # m/s^2, [9.7, 9.9]: local gravity magnitude.
