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

  # Zero-rate update: while the vehicle stands still (motors off) the mean gyro reading
  # is the gyro bias, fused as a measurement of it, as a flight stack calibrates its gyro
  # before arming. Running rotors shake the board far beyond these thresholds.
  rest_window: 0.5      # s, [0, 60]: length of one stillness test; 0 = no zero-rate update.
  rest_gyro_std: 0.01   # rad/s, > 0: largest per-axis gyro sigma within a still window.
  rest_accel_std: 0.2   # m/s^2, > 0: largest per-axis accelerometer sigma within a still window.
  rest_max_rate: 0.005  # rad/s, > 0: the slowest rotation the test need not see: sigma of
                        # "true rate = 0", and (times rest_window) the turn of gravity or
                        # field allowed between two still windows.
  gravity: 9.80665            # m/s^2, [9.7, 9.9]: local gravity magnitude.

# Time pairing of the IMUs' frames (struct PairingConfig): frames closer than the
# tolerance form one set; a set waits at most max_wait for a late IMU. Both in sample
# periods, so they hold at any IMU rate: the period is daemon.sample_rate in ftimud,
# and the median time step of the first log in ftimu-replay.
pairing:
  tolerance_periods: 0.5  # sample periods, (0, 0.5]: half a period pairs any phase of two clocks.
  max_wait_periods: 2.0   # sample periods, [0, 16]: then the set goes out without the late IMU
                          # (a missed sample of that IMU).

# Fault detection, isolation and voting (struct FdirConfig; paper section IV,
# eqs. 24-35; docs/FDIR.md). Windows k of the paper are in seconds: "for all h in
# [k - k_Z, k]" reads "has held without a break for that long". Units per
# automaton: accel m/s^2; gyro rad/s (detection) and fractions of |M_E|
# (isolation, through the gyro-propagated magnetometer); mag fractions of |M_E|.
# Per automaton: alert_* = delta_Z1/k_Z1 (Normal -> Alert, eqs. 24/26/28),
# clear_* = delta_Z2/k_Z2 (Alert -> Normal, eqs. 25/27/29, clear <= alert),
# fault_* = delta_Z3/k_Z3 (Alert -> Fault on IMU i, eqs. 32/34), recover_threshold =
# delta_Z4 (<= fault_threshold; the other IMU must stay below it to vouch),
# probation = k_Z4 (Fault -> Normal once the IMU agrees again, eqs. 31/33/35),
# stuck_window = an axis repeating bit for bit this long is frozen or zero (0: off;
# a part with noise below one LSB needs the longer run it learned by chance).
fdir:
  accel:
    alert_threshold: 0.6     # m/s^2, > 0: IMUs differ by more (after their learned offset).
    alert_window: 0.02       # s, >= 0
    clear_threshold: 0.3     # m/s^2, (0, alert_threshold]
    clear_window: 0.5        # s, >= 0
    fault_threshold: 0.45    # m/s^2, > 0: change of measured - C_BE(q-)g since they agreed.
    fault_window: 0.03       # s, >= 0
    recover_threshold: 0.25  # m/s^2, (0, fault_threshold]
    probation: 2.0           # s, >= 0
    stuck_window: 0.1        # s, >= 0
    relative_threshold: 0.05  # 1, [0, 0.25]: alert/clear thresholds grow by this times
                             # |f - f0| (f0: specific force where the offset was learned):
                             # scale factor, cross-axis and mounting of two parts.
  gyro:
    alert_threshold: 0.08    # rad/s, > 0: bias-corrected rates (G - b_0) differ by more.
    alert_window: 0.02       # s, >= 0
    clear_threshold: 0.04    # rad/s, (0, alert_threshold]
    clear_window: 0.5        # s, >= 0
    fault_threshold: 0.03    # |M_E|, > 0: own magnetometer vs the one predicted by the own
                             # gyro alone since the gyros agreed (~ attitude error in rad).
    fault_window: 0.03       # s, >= 0
    recover_threshold: 0.015  # |M_E|, (0, fault_threshold]
    probation: 2.0           # s, >= 0
    stuck_window: 0.1        # s, >= 0
    relative_threshold: 0.05  # 1, [0, 0.25]: alert/clear thresholds grow by this times
                             # |w - w0| (w0 ~ 0: the rate where the offset was learned).
  mag:
    alert_threshold: 0.1     # |M_E|, > 0: fields differ by more (after their learned offset).
    alert_window: 0.02       # s, >= 0
    clear_threshold: 0.05    # |M_E|, (0, alert_threshold]
    clear_window: 0.5        # s, >= 0
    fault_threshold: 0.08    # |M_E|, > 0: change of measured - C_BE(q-)M_E since they agreed.
    fault_window: 0.03       # s, >= 0
    recover_threshold: 0.04  # |M_E|, (0, fault_threshold]
    probation: 2.0           # s, >= 0
    stuck_window: 0.15       # s, >= 0 (the magnetometer runs slower: fewer samples per s)
    relative_threshold: 0.08  # 1, [0, 0.25]: as for accel/gyro, times |m - m0| in |M_E|
                             # (m0: the field where the offset was learned): soft iron and
                             # the motor-current field, which follows thrust.
    norm_fault_threshold: 0.12    # |M_E|, > 0: eq. 30, | |M_i| - |M_E| | beyond it ...
    norm_fault_window: 0.05       # s, >= 0: ... for this long: fault on IMU i.
    norm_recover_threshold: 0.06  # |M_E|, (0, norm_fault_threshold]: eq. 31, re-admission.
  startup_time: 2.0            # s, >= 0: automata start this long after every filter is up;
                               # meanwhile the IMUs' static differences are learned.
  undecidable_after: 3.0       # s, > 0: an Alert neither cleared nor isolated -> Undecidable.
  undecidable_retry: 1.0       # s, > 0: while Undecidable the isolation test restarts this often.
  residual_time_constant: 0.03  # s, > 0: low-pass of the isolation residuals (vibration).
  offset_time_constant: 20.0   # s, > 0: learning of the healthy IMUs' static difference.
  bias_time_constant: 1.0      # s, > 0: the gyro isolation's bias follows the filter's while
                               # the gyros agree (frozen while they disagree).
  spread:                  # thresholds from the vehicle's own data (docs/FDIR.md, "Real flights")
    factor: 5.0            # 1, [0, 50]: every threshold above is at least this many healthy
                           # sigma of the difference it bounds, learned per axis in flight
                           # while the IMUs agree (0: the thresholds above, fixed).
    time_constant: 20.0    # s, > 0: memory of that learned spread.
    slow_time_constant: 0.25 # s, > 0: eqs. 24-35 also judge the differences and residuals
                           # low-passed with this time constant (a bias hidden in vibration
                           # shows in its mean).
  link:
    timeout: 0.05          # s, > 0: no sample this long: fault of that IMU (stalled stream).
    missed_fraction: 0.2   # 1, (0, 1]: average share of missed samples beyond it: fault.
    window: 1.0            # s, > 0: time constant of that average.
    probation: 1.0         # s, >= 0: continuous samples before re-admission.
  triplex:                 # hardware voting (--mode triplex): far reading vs mean of nearest two
    accel_threshold: 0.8   # m/s^2, > 0
    gyro_threshold: 0.1    # rad/s, > 0 (after the initial-bias correction)
    mag_threshold: 0.15    # |M_E|, > 0
    persistence: 0.05      # s, >= 0
  output:
    blend_time_constant: 0.3       # s, > 0: a source switch's offset decays this fast.
    alignment_time_constant: 10.0  # s, > 0: learning of each filter's rotation to the blend.
    readmit_attitude: 0.15         # rad, (0, pi]: a recovered filter rejoins when its tilt is
                                   # within this of a healthy one.
    max_step: 0.5                  # rad, (0, pi]: larger switch offsets step (reset_counter).

# The daemon ftimud (struct DaemonConfig): here at its defaults, with no devices;
# config/ftimud.yaml is the documented example for a real installation (every key
# with unit, range and meaning). Only ftimud reads this section.
daemon:
  mode: duplex               # single | duplex | triplex | triplex-ukf; devices must match
  devices: []                # one {path, protocol, baud, sysid, compid, messages} per IMU
  outputs:                   # UDP destinations of the output datagram
    - address: 127.0.0.1     # IPv4 unicast address or multicast group
      port: 14660            # 1..65535
      multicast_interface: 0.0.0.0  # IPv4 address of the interface multicast leaves by
      multicast_ttl: 1       # hops, 0..255 (multicast only)
      multicast_loopback: true  # also deliver multicast to this host
  sample_rate: 200.0         # Hz, [1, 10000]: nominal IMU rate; the voter wakes twice per period
  link_timeout: 0.1          # s, [0.001, 10]: no good frame for this long = not healthy
  idle_output_period: 0.1    # s, [0.001, 10]: "no valid output" datagram period when all are silent
  reopen_backoff_min: 0.1    # s, [0.001, 60]: first retry after a device is lost
  reopen_backoff_max: 2.0    # s, [0.001, 600], >= reopen_backoff_min: retries double up to this
  threads:                   # scheduling; config/ftimud.yaml explains each key
    readers: {priority: 0, cpus: []}       # SCHED_FIFO [0, 99] (0 = normal), CPU list ([] = any)
    voter: {priority: 0, cpus: []}
    housekeeping: {priority: 0, cpus: []}
  lock_memory: false         # mlockall() at start-up
  stats_period: 10.0         # s, [0, 86400]: counters logged this often; 0 = never
  log_level: info            # trace | debug | info | warn | error | off
  simulate_scenario: ""      # --simulate: simulator scenario YAML; "" = the paper profile
  mavlink:                   # optional MAVLink output of the voted attitude (PROTOCOL.md section 4)
    enabled: false           # bool: send ATTITUDE_QUATERNION and HEARTBEAT
    address: 127.0.0.1       # IPv4 destination
    port: 14550              # 1..65535 (QGroundControl's port); not a native output's endpoint
    rate: 50.0               # Hz, (0, 1000]: ATTITUDE_QUATERNION, at most one per voted sample
    heartbeat_rate: 1.0      # Hz, (0, 10]: HEARTBEAT
    sysid: 1                 # 1..255: MAVLink system id we send as
    compid: 1                # 1..255: component id (1 = MAV_COMP_ID_AUTOPILOT1)
    version: 2               # 1 | 2: MAVLink framing
