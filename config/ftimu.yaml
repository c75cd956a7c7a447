# ftimu configuration: the shipped defaults.
#
# Every key is listed with its built-in default, unit, range and meaning; an absent
# key keeps that default, an unknown or misspelt key is an error.
# Tools check a file with `--check-config FILE`: exit status 78 (EX_CONFIG) on error.
#
# Generated from the rows of include/ftimu/core/*/*_config.hpp by `ftimu-config --write .`:
# edit the rows, not this file (a test fails when the two disagree). docs/CONFIG.md
# lists every key with unit, range, reload behaviour and meaning.

# Per-IMU attitude UKF (struct FilterConfig, filter_config.hpp).
filter:
  # Scaled unscented transform: lambda = alpha^2 (n + kappa) - n.
  unscented:
    alpha: 1.0                # 1, (0, 1]: spread of the sigma points (1 with kappa = 0: +-sqrt(n)
                              # sigma).
    beta: 2.0                 # 1, >= 0: prior knowledge of the distribution; 2 is optimal for
                              # Gaussians.
    kappa: 0.0                # 1, >= 0: secondary scaling.
  gyro_noise_density: 0.002   # rad/s/sqrt(Hz), > 0: gyro white noise plus integration and timing
                              # error; drives the attitude process noise.
  gyro_bias_random_walk: 5e-05  # rad/s/sqrt(s), > 0: how fast the gyro bias may wander.
  gyro_bias_time_constant: 3600.0  # s, > 0: tau_b of the first-order Markov bias model (eq. 3).
  accel_filter_time_constant: 3.0  # s, >= 0: linear acceleration is low-passed (2nd order) in a
                                   # gyro-strapdown frame before fusion; gravity passes with no lag.
                                   # 0 = raw samples.
  accel_noise_density: 0.05   # m/s^2/sqrt(Hz), > 0: sensor noise: per-sample variance = density^2 *
                              # rate (plus the prefilter's learned spread).
  accel_norm_tolerance: 0.05  # fraction of g, > 0: | |a| - g | / g of the prefiltered force at
                              # which the sensor variance doubles (it scales with 1 + (dev/tol)^2);
                              # times g, the spread assumed before the prefilter learns one.
  accel_gate: 16.27           # NIS, > 0: chi^2 with 3 dof (16.27 = 99.9 %); beyond it the noise is
                              # inflated until NIS equals the gate (robust update).
  mag_noise_density: 0.02     # |M_E|/sqrt(Hz), > 0: per-sample variance = density^2 * rate.
  mag_norm_tolerance: 0.05    # fraction of |M_E|, > 0: field-strength departure at which the
                              # variance doubles.
  mag_dip_tolerance: 0.05     # rad, > 0: dip-angle departure at which the variance doubles.
  mag_reject_norm: 0.25       # fraction of |M_E|, > 0, > filter.mag_norm_tolerance: beyond it the
                              # sample is not fused.
  mag_reject_dip: 0.25        # rad, (0, pi], > filter.mag_dip_tolerance: beyond it the sample is
                              # not fused.
  mag_gate: 10.83             # NIS, > 0: chi^2 with 1 dof (10.83 = 99.9 %), robust as accel_gate.
  mag_relearn_after: 30.0     # s, >= 0: a field rejected this long, and steady, becomes the new
                              # reference (a new site or a changed airframe); 0 = never.
  declination: 0.0            # rad, [-pi, pi]: magnetic declination, added to the heading.
  initial_tilt_sigma: 0.5     # rad, (0, pi]: roll/pitch sigma after the accelerometer levelling
                              # (one raw sample).
  initial_heading_sigma: 0.2  # rad, (0, pi]: heading sigma after the magnetometer alignment.
  initial_bias_sigma: 0.05    # rad/s, > 0: gyro bias sigma at start (uncalibrated MEMS: zero-rate
                              # tolerance up to +-5 deg/s = 0.09 rad/s).
  max_sample_gap: 0.25        # s, > 0: a longer gap between samples re-initialises the filter.
  alignment_tilt: 0.05        # rad, (0, 0.5]: the tilt error a levelled filter must be shown within
                              # before its attitude is aligned (at rest: half of it against the
                              # still accelerometer; in motion: the tilt leak of the velocity over
                              # two windows in a row).
  alignment_window: 10.0      # s, [0, 120]: in motion, the window over which the horizontal
                              # velocity the filter's attitude (turned on by the gyro) integrates
                              # may show no trend beyond gravity * alignment_tilt; 0 = no test
                              # (aligned at once).
  rest_window: 0.5            # s, [0, 60]: length of one stillness test of the zero-rate update
                              # (while the vehicle stands still the mean gyro reading is the bias,
                              # fused as a measurement of it); 0 = no zero-rate update.
  rest_gyro_std: 0.01         # rad/s, > 0: largest per-axis gyro sigma within a still window.
  rest_accel_std: 0.2         # m/s^2, > 0: largest per-axis accelerometer sigma within a still
                              # window (running rotors shake the board far beyond it).
  rest_max_rate: 0.005        # rad/s, > 0: the slowest rotation the test need not see: sigma of
                              # "true rate = 0", and (times rest_window) the turn of gravity or
                              # field allowed between two still windows.
  gravity: 9.80665            # m/s^2, [9.7, 9.9]: local gravity magnitude.
  # Ingress checks (sample_gate.hpp): each sample judged before the filter sees it; a refused one is
  # counted by reason and the filter predicts through it.
  ingress:
    accel_range: 313.8        # m/s^2, > 0: largest accelerometer reading per axis; beyond it the
                              # sample is refused (32 g: no part of the class reads more).
    gyro_range: 69.8          # rad/s, > 0: largest gyro reading per axis; beyond it the sample is
                              # refused (4000 deg/s).
    mag_range: 100000.0       # log unit, > 0: largest magnetometer reading per axis; beyond it only
                              # the magnetometer is dropped (above any part in uT, gauss or mG).
    max_angular_accel: 2000.0  # rad/s^2, > 0: the gyro's change since the last accepted sample may
                               # be this times the time between them (twice the largest of the real
                               # recordings).
    min_gyro_step: 10.0       # rad/s, > 0: the gyro's change per sample is refused only beyond
                              # this, at any rate.
    max_step_rejects: 2       # samples, [0, 100]: gyro steps refused in a row before the new level
                              # is taken (a step that stays is the fault monitor's to judge).
    spike_angle: 0.0035       # rad, > 0: a gyro change that would turn the attitude by more than
                              # this in its sample period is held back one sample, and dropped if
                              # the next sample takes it back (0.2 deg).
    spike_sigmas: 6.0         # 1, > 0: and is more than this many times the IMU's own learned
                              # sample-to-sample change (vibration).
    spike_learn_time: 2.0     # s, > 0: time constant over which the sample-to-sample change is
                              # learned.
    spike_max_samples: 2      # samples, [1, 4]: longest run of such samples held; not back after
                              # it, they are taken as they read (the fault monitor judges a change
                              # that stays).

# Time pairing of the IMUs' frames (struct PairingConfig): frames closer than the tolerance form one
# set; a set waits at most max_wait for a late IMU. Both in sample periods, so they hold at any IMU
# rate: the period is daemon.sample_rate in ftimud, and the median time step of the first log in
# ftimu-replay.
pairing:
  tolerance_periods: 0.5      # sample periods, (0, 0.5]: frames closer than this form one set; half
                              # a period pairs any phase of two clocks.
  max_wait_periods: 2.0       # sample periods, [0, 16]: then the set goes out without the late IMU
                              # (a missed sample of that IMU).

# Fault detection, isolation and voting (struct FdirConfig; paper section IV, eqs. 24-35;
# docs/FDIR.md). Windows k of the paper are in seconds: "for all h in [k - k_Z, k]" reads "has held
# without a break for that long". Units per automaton: accel m/s^2; gyro rad/s (detection) and
# fractions of |M_E| (isolation, through the gyro-propagated magnetometer); mag fractions of |M_E|.
# Per automaton: alert_* = delta_Z1/k_Z1 (Normal -> Alert, eqs. 24/26/28), clear_* = delta_Z2/k_Z2
# (Alert -> Normal, eqs. 25/27/29, clear <= alert), fault_* = delta_Z3/k_Z3 (Alert -> Fault on IMU
# i, eqs. 32/34), recover_threshold = delta_Z4 (<= fault_threshold; the other IMU must stay below it
# to vouch), probation = k_Z4 (Fault -> Normal once the IMU agrees again, eqs. 31/33/35).
fdir:
  # Accelerometer automaton A: units m/s^2.
  accel:
    alert_threshold: 0.6      # m/s^2, > 0: Normal -> Alert (eq. 24, delta_A1): the IMUs differ by
                              # more (after their learned offset) ...
    alert_window: 0.02        # s, >= 0: ... for this long (k_A1).
    clear_threshold: 0.3      # m/s^2, > 0, <= fdir.accel.alert_threshold: Alert -> Normal (eq. 25,
                              # delta_A2 <= delta_A1): they differ by at most this ...
    clear_window: 0.5         # s, >= 0: ... for this long (k_A2).
    fault_threshold: 0.45     # m/s^2, > 0: Alert -> Fault on IMU i (eq. 32, delta_A3): change of
                              # measured - C_BE(q-) g since they agreed beyond this, while the
                              # other's stays below recover_threshold ...
    fault_window: 0.03        # s, >= 0: ... for this long (k_A3).
    recover_threshold: 0.25   # m/s^2, > 0, <= fdir.accel.fault_threshold: delta_A4 <= delta_A3: the
                              # bound under which the other IMU looks healthy.
    probation: 2.0            # s, >= 0: Fault -> Normal (eq. 33, k_A4): the IMUs agree again within
                              # clear_threshold and their attitudes within output.readmit_attitude
                              # this long.
    stuck_window: 0.1         # s, >= 0: an axis repeating bit for bit this long is frozen or zero
                              # (a part with noise below one LSB needs the longer run it learned by
                              # chance); 0 = off.
    relative_threshold: 0.05  # 1, [0, 0.25]: alert/clear thresholds of two IMUs grow by this times
                              # |f - f0| (f0: the specific force where their offset was learned):
                              # scale factor, cross-axis and mounting of two parts; 0 = fixed
                              # thresholds.
  # Gyro automaton G: detection in rad/s, isolation in fractions of |M_E| (through the
  # gyro-propagated magnetometer).
  gyro:
    alert_threshold: 0.08     # rad/s, > 0: Normal -> Alert (eq. 26, delta_G1): the bias-corrected
                              # rates (G - b_0) differ by more ...
    alert_window: 0.02        # s, >= 0: ... for this long (k_G1).
    clear_threshold: 0.04     # rad/s, > 0, <= fdir.gyro.alert_threshold: Alert -> Normal (eq. 27,
                              # delta_G2 <= delta_G1): they differ by at most this ...
    clear_window: 0.5         # s, >= 0: ... for this long (k_G2).
    fault_threshold: 0.03     # |M_E|, > 0: Alert -> Fault on IMU i (eq. 34, delta_G3): own
                              # magnetometer vs the one predicted by the own gyro alone since the
                              # gyros agreed (~ attitude error in rad) ...
    fault_window: 0.03        # s, >= 0: ... for this long (k_G3).
    recover_threshold: 0.015  # |M_E|, > 0, <= fdir.gyro.fault_threshold: delta_G4 <= delta_G3: the
                              # bound under which the other IMU looks healthy.
    probation: 2.0            # s, >= 0: Fault -> Normal (eq. 35, k_G4): agreement again this long.
    stuck_window: 0.1         # s, >= 0: an axis repeating bit for bit this long is frozen or zero
                              # (a part with noise below one LSB needs the longer run it learned by
                              # chance); 0 = off.
    relative_threshold: 0.05  # 1, [0, 0.25]: alert/clear thresholds grow by this times |w - w0| (w0
                              # ~ 0: the rate where the offset was learned).
  # Magnetometer automaton M: units |M_E|.
  mag:
    alert_threshold: 0.1      # |M_E|, > 0: Normal -> Alert (eq. 28, delta_M1): the fields differ by
                              # more (after their learned offset) ...
    alert_window: 0.02        # s, >= 0: ... for this long (k_M1).
    clear_threshold: 0.05     # |M_E|, > 0, <= fdir.mag.alert_threshold: Alert -> Normal (eq. 29,
                              # delta_M2 <= delta_M1): they differ by at most this ...
    clear_window: 0.5         # s, >= 0: ... for this long (k_M2).
    fault_threshold: 0.08     # |M_E|, > 0: Alert -> Fault on IMU i (eq. 32 for M, delta_M3): change
                              # of measured - C_BE(q-) M_E since they agreed ...
    fault_window: 0.03        # s, >= 0: ... for this long (k_M3).
    recover_threshold: 0.04   # |M_E|, > 0, <= fdir.mag.fault_threshold: delta_M4 <= delta_M3: the
                              # bound under which the other IMU looks healthy.
    probation: 2.0            # s, >= 0: Fault -> Normal (eq. 31, k_M4): agreement again this long.
    stuck_window: 0.15        # s, >= 0: an axis repeating bit for bit this long is frozen or zero
                              # (a part with noise below one LSB needs the longer run it learned by
                              # chance); 0 = off.
    relative_threshold: 0.08  # 1, [0, 0.25]: as for accel/gyro, times |m - m0| in |M_E| (m0: the
                              # field where the offset was learned): soft iron and the motor-current
                              # field, which follows thrust.
    norm_fault_threshold: 0.12  # |M_E|, > 0: eq. 30: | |M_i| - |M_E| | beyond it ...
    norm_fault_window: 0.05   # s, >= 0: ... for this long: fault on IMU i.
    norm_recover_threshold: 0.06  # |M_E|, > 0, <= fdir.mag.norm_fault_threshold: eq. 31: | |M_i| -
                                  # |M_E| | at most this (part of the re-admission).
  startup_time: 2.0           # s, >= 0: the automata start this long after every filter is
                              # initialised; meanwhile the static differences between the IMUs and
                              # the references are learned.
  undecidable_after: 3.0      # s, > 0: an Alert that neither clears nor isolates for this long
                              # becomes Undecidable.
  undecidable_retry: 1.0      # s, > 0: while Undecidable, the isolation test restarts from the
                              # current readings (baselines, the gyro's open-loop prediction) this
                              # often.
  residual_time_constant: 0.03  # s, > 0: low-pass of the isolation residuals (vibration aliasing).
  offset_time_constant: 20.0  # s, > 0: the static difference of two healthy IMUs (scale, bias,
                              # mounting) is learned with this time constant while Normal and
                              # removed before eqs. 24-29.
  bias_time_constant: 1.0     # s, > 0: the bias the gyro isolation removes follows the filter's
                              # bias estimate with this time constant while the gyros agree (frozen
                              # otherwise).
  # Thresholds from the vehicle's own data (docs/FDIR.md, "Real flights").
  spread:
    factor: 5.0               # 1, [0, 50]: every threshold above is at least this many healthy
                              # sigma of the difference it bounds, learned per axis in flight while
                              # the IMUs agree (0: the thresholds above, fixed).
    time_constant: 20.0       # s, > 0: memory of that learned spread.
    slow_time_constant: 0.25  # s, > 0: eqs. 24-35 also judge the differences and residuals
                              # low-passed with this time constant, each against the spread of that
                              # low-pass (a bias hidden in vibration shows in its mean).
  # The IMUs' positions relative to each other, learned in flight (docs/FDIR.md).
  lever_arm:
    time_constant: 30.0       # s, >= 0: memory of the learned positions of the IMUs relative to
                              # each other, whose rotation terms are removed from every
                              # accelerometer before it is compared (0: not compensated).
    rate_time_constant: 0.02  # s, > 0: low-pass of the body rate before it is differentiated into
                              # the angular acceleration.
    max_offset: 0.5           # m, > 0: prior sigma and bound of a learned position (an IMU farther
                              # from the others than this is not on one rigid body).
  # Each IMU's clock lag, learned in flight and removed (docs/FDIR.md).
  clock_lag:
    time_constant: 30.0       # s, >= 0: memory of each IMU's learned clock lag relative to the
                              # others'; each IMU is compared at its own sample nearest one common
                              # instant (0: at their latest samples).
    max_lag: 0.02             # s, [0.001, 0.025]: prior sigma and bound of a learned lag (stamps
                              # farther apart are not one vehicle's instant).
  # Each magnetometer's scale relative to the others, learned in flight (docs/FDIR.md).
  mag_scale:
    time_constant: 60.0       # s, >= 0: memory of each magnetometer's learned scale relative to the
                              # others' (0: compared over each filter's |M_E|, which holds the
                              # unit's hard iron).
    max_ratio: 3.0            # 1, [1, 100]: bound of a learned scale against the set's mean, either
                              # way.
  # A run of gyro spikes is a fault of that gyro (docs/FDIR.md).
  intermittent:
    spikes: 5.0               # samples, [1, 1000]: gyro spikes dropped within about
                              # fdir.intermittent.window (a count that decays with that time
                              # constant) that make the gyro's own evidence of a fault: isolated at
                              # once.
    window: 2.0               # s, > 0: time constant of that count.
  # What the IMUs read at rest against what healthy parts read (docs/FDIR.md).
  preflight:
    window: 1.0               # s, (0, 60]: the rest the check needs before it judges; its means are
                              # running means over the rest so far, then low-passes with this time
                              # constant.
    accel: 1.5                # m/s^2, >= 0: at rest, the largest departure of an accelerometer's
                              # norm from gravity, and the largest difference of two accelerometers
                              # (0: not checked).
    gyro: 0.4                 # rad/s, >= 0: at rest, the largest gyro reading (its turn-on bias; 0:
                              # not checked).
    mag_angle: 0.785          # rad, [0, pi]: at rest, the largest angle between two magnetometers'
                              # fields (45 deg; 0: not checked).
  # A fault costs one sensor, not the attitude (docs/FDIR.md, "Reconfiguration").
  reconfiguration:
    enabled: true             # true | false: the filter of an IMU whose accelerometer or
                              # magnetometer is isolated goes on with another IMU's healthy one,
                              # turned into its frame, and stays in the output while its gyro is
                              # healthy (off: any isolated sensor takes its IMU out of the output).
    max_source_age: 0.05      # s, (0, 1]: a source IMU's reading older than this is not fed: that
                              # step goes on without the sensor.
  # The link automaton of each IMU: missing and stalled samples.
  link:
    timeout: 0.05             # s, > 0, <= daemon.link_timeout: no sample this long: fault of that
                              # IMU (stalled stream).
    missed_fraction: 0.2      # 1, (0, 1]: average share of missed samples beyond it: fault.
    window: 1.0               # s, > 0: time constant of that average.
    probation: 1.0            # s, >= 0: continuous samples before re-admission.
  # Hardware voting (--mode triplex): the far reading vs the mean of the nearest two.
  triplex:
    accel_threshold: 0.8      # m/s^2, > 0: far accelerometer reading vs the mean of the nearest
                              # two.
    gyro_threshold: 0.1       # rad/s, > 0: far gyro reading vs the mean of the nearest two (after
                              # the initial-bias correction).
    mag_threshold: 0.15       # |M_E|, > 0: far magnetometer reading vs the mean of the nearest two.
    persistence: 0.05         # s, >= 0: how long it must hold.
  # What is published and how source switches stay bumpless.
  output:
    blend_time_constant: 0.3  # s, > 0: a source switch's offset decays with this time constant.
    alignment_time_constant: 10.0  # s, > 0: learns each filter's rotation to the blend.
    readmit_attitude: 0.15    # rad, (0, pi]: a recovered or restarted filter rejoins when its tilt
                              # is within this of a healthy one.
    rejoin_attitude: 0.02     # rad, (0, pi]: a filter that comes back (re-admitted, restarted,
                              # switched to another IMU's sensor) rejoins the output when its tilt,
                              # mapped by its learned alignment, is within this of every filter in
                              # the output.
    max_step: 0.5             # rad, (0, pi]: a switch offset beyond this is not blended but stepped
                              # (reset_counter / delta_q_reset published).

# The daemon ftimud (struct DaemonConfig); only ftimud reads this section. config/ftimud.yaml is the
# example for a real installation.
daemon:
  mode: duplex                # single | duplex | triplex | triplex-ukf: single: one IMU, no fault
                              # tolerance; duplex: two IMUs, the paper's UKF-based detection and
                              # isolation; triplex: three IMUs, hardware (majority) voting of the
                              # raw readings; triplex-ukf: three IMUs, voting plus filter-backed
                              # isolation (survives two faults). The number of devices must match
                              # (1, 2, 3, 3).
  # One entry per IMU, in IMU order (the first is IMU 1). Required unless `ftimud --simulate` is
  # used, which supplies virtual devices.
  devices: []
  # UDP destinations of the output datagram (docs/PROTOCOL.md, one per voted sample).
  outputs:
    - address: 127.0.0.1      # IPv4 unicast address or multicast group (224.0.0.0/4).
      port: 14660             # [1, 65535]: UDP port.
      multicast_interface: 0.0.0.0  # IPv4 address of the interface multicast leaves by; 0.0.0.0 =
                                    # the kernel's choice.
      multicast_ttl: 1        # hops, [0, 255]: multicast only: 1 stays on the LAN.
      multicast_loopback: true  # true | false: multicast only: also deliver to subscribers on this
                                # host.
      version: 1              # [1, 2]: datagram version sent there: 1 (264 bytes) or 2 (296:
                              # version 1 and the output's condition, heading on the gyros and since
                              # when, since when no valid output, each filter's sensor sources;
                              # docs/PROTOCOL.md section 1.8).
  sample_rate: 200.0          # Hz, [1, 10000]: the fastest IMU's rate: each IMU's period starts
                              # from it and is then learned from its stamps (boards at different
                              # rates pair, each by its own). The voter wakes at least twice per
                              # period, so a set waiting for a silent IMU is released by
                              # pairing.max_wait_periods and output stays at full rate.
  link_timeout: 0.1           # s, [0.001, 10]: an IMU with no good frame for this long is reported
                              # not healthy (datagram, status, readiness); at least
                              # fdir.link.timeout, the voter's own stall fault.
  idle_output_period: 0.1     # s, [0.001, 10]: with no voted sample at all (every IMU silent) for
                              # this long, a "no valid output" datagram is sent at this period, so
                              # the controller sees the loss.
  reopen_backoff_min: 0.1     # s, [0.001, 60], <= daemon.reopen_backoff_max: first retry after a
                              # device is lost or cannot be opened.
  reopen_backoff_max: 2.0     # s, [0.001, 600]: retries double their wait up to this.
  # Scheduling of the daemon's threads. Where the system refuses a priority or an affinity, one
  # warning says why and what to change, and the daemon runs on. A sensible flight setting on a
  # 4-core computer: readers 80 on [2, 3], voter 79 on [2, 3], housekeeping 0 on [0, 1].
  threads:
    # The reader thread of every IMU: serial bytes -> UKF.
    readers:
      priority: 0             # [0, 99]: SCHED_FIFO priority; 0 = normal scheduling (SCHED_OTHER).
                              # Needs RLIMIT_RTPRIO >= priority (ftimud.service sets LimitRTPRIO=90)
                              # or CAP_SYS_NICE; under RT group scheduling the cgroup also needs an
                              # RT budget (cpu.rt_runtime_us).
      cpus: []                # [0, 1023]: CPUs the thread may run on (affinity), e.g. [3] for a
                              # core kept free with isolcpus=3; [] = any.
    # Automata, voter and the UDP output.
    voter:
      priority: 0             # [0, 99]: SCHED_FIFO priority; 0 = normal scheduling (SCHED_OTHER).
                              # Needs RLIMIT_RTPRIO >= priority (ftimud.service sets LimitRTPRIO=90)
                              # or CAP_SYS_NICE; under RT group scheduling the cgroup also needs an
                              # RT budget (cpu.rt_runtime_us).
      cpus: []                # [0, 1023]: CPUs the thread may run on (affinity), e.g. [3] for a
                              # core kept free with isolcpus=3; [] = any.
    # Log text, counters, systemd notifications and watchdog.
    housekeeping:
      priority: 0             # [0, 99]: SCHED_FIFO priority; 0 = normal scheduling (SCHED_OTHER).
                              # Needs RLIMIT_RTPRIO >= priority (ftimud.service sets LimitRTPRIO=90)
                              # or CAP_SYS_NICE; under RT group scheduling the cgroup also needs an
                              # RT budget (cpu.rt_runtime_us).
      cpus: []                # [0, 1023]: CPUs the thread may run on (affinity), e.g. [3] for a
                              # core kept free with isolcpus=3; [] = any.
  lock_memory: false          # true | false: mlockall() at start-up so that no page faults later
                              # (needs CAP_IPC_LOCK or a high RLIMIT_MEMLOCK; ftimud.service sets
                              # LimitMEMLOCK=infinity).
  stats_period: 10.0          # s, [0, 86400]: log the frame/error/datagram counters this often; 0 =
                              # never.
  log_level: info             # trace | debug | info | warn | error | off.
  simulate_scenario: ""       # simulator scenario YAML (docs/SIMULATOR.md) that `ftimud --simulate`
                              # plays; "" = the paper profile.
  # Optional MAVLink view of the voted attitude (docs/PROTOCOL.md, section 4), for QGroundControl,
  # MAVSDK or mavlink-router, beside the native datagram.
  mavlink:
    enabled: false            # true | false: send ATTITUDE_QUATERNION and HEARTBEAT.
    address: 127.0.0.1        # IPv4 destination (a multicast group works too, with TTL 1).
    port: 14550               # [1, 65535]: UDP port (14550: where QGroundControl listens); must
                              # differ from the native outputs' endpoints.
    rate: 50.0                # Hz, (0, 1000]: ATTITUDE_QUATERNION rate, by sample time; never more
                              # than one per voted sample (so at most sample_rate), none while there
                              # is no valid output.
    heartbeat_rate: 1.0       # Hz, (0, 10]: HEARTBEAT rate (MAVLink expects 1); system_status tells
                              # ACTIVE / CRITICAL / EMERGENCY.
    sysid: 1                  # [1, 255]: MAVLink system id we send as.
    compid: 1                 # [1, 255]: component id (1 = MAV_COMP_ID_AUTOPILOT1: ground stations
                              # show attitude only from an autopilot component).
    version: 2                # [1, 2]: MAVLink framing, 1 or 2 (1: no repr_offset_q field).
  # Warm restart: the filters' states and learned alignments kept across a restart (docs/FDIR.md,
  # "Warm restart").
  state:
    path: ""                  # the state file; "" = $RUNTIME_DIRECTORY/state when systemd gives the
                              # unit a runtime directory (ftimud.service: RuntimeDirectory=ftimud,
                              # kept across restarts, gone at reboot), else none.
    period: 0.1               # s, [0.05, 10]: how often the state is written (by the housekeeping
                              # thread, never a real-time one).
    max_age: 3.0              # s, [0, 60]: a state older than this at an IMU's first sample is not
                              # restored; 0 = never restore.
