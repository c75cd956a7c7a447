// Tuning of the fault monitor and voter (paper section IV, eqs. 24-35) and of the
// time pairing of the IMUs' frames. YAML: sections `pairing:` and `fdir:` of
// config/ftimu.yaml, one key per field, same names.
//
// Every window k of the paper is given here in seconds, not samples, so a tuning
// holds at any sample rate: a condition "for all h in [k − k_Z, k]" is read as
// "has held without a break for at least window_s seconds". Thresholds carry the
// unit of the quantity they bound: accelerometer m/s², gyroscope rad/s,
// magnetometer fractions of |M_E| (the field each filter learned at start-up).
//
// The defaults were tuned on simulated flights of the `paper` profile with seeds
// 1-10 and verified on other seeds and on the `aggressive` and `hover` profiles
// and on the real recordings of tests/data (docs/FDIR.md).
#pragma once

#include <string>
#include <vector>

#include "ftimu/core/filter_config.hpp"  // ConfigIssue

namespace ftimu {

// Frames closer in time than `tolerance_periods` form one set; a set waits at most
// `max_wait_periods` for a late IMU before it is emitted without it. In sample
// periods, not seconds, so that the defaults hold at any IMU rate (CONVENTIONS.md:
// rows pair "within half a sample period"): seconds tuned at 200 Hz dropped two
// frames in three at 1 kHz (found by the 1 kHz soak, docs/RELIABILITY.md). The
// period is the daemon's daemon.sample_rate; ftimu-replay measures it in the logs.
struct PairingConfig {
  double tolerance_periods = 0.5;  // sample periods, (0, 0.5]: more pairs one IMU's frames
  double max_wait_periods = 2.0;   // sample periods, [0, 16] (the pairer holds 32 frames)
  bool operator==(const PairingConfig&) const = default;
};

// One automaton Z ∈ {A, G, M} (paper Fig. 1, eqs. 24-35).
struct SensorFdirConfig {
  // Normal → Alert (eqs. 24, 26, 28): the IMUs' readings differ by more than
  // alert_threshold (δ_Z1) for alert_window (k_Z1).
  double alert_threshold = 0.0;
  double alert_window = 0.0;
  // Alert → Normal (eqs. 25, 27, 29): they differ by at most clear_threshold
  // (δ_Z2 ≤ δ_Z1) for clear_window (k_Z2).
  double clear_threshold = 0.0;
  double clear_window = 0.0;
  // Alert → Fault on IMU i (eqs. 32, 34): IMU i's isolation residual exceeds
  // fault_threshold (δ_Z3) for fault_window (k_Z3) while the other's stays below
  // recover_threshold. Units: accel m/s², gyro and mag fractions of |M_E| (the
  // gyro is isolated through the magnetometer, see voter.hpp).
  double fault_threshold = 0.0;
  double fault_window = 0.0;
  // Fault on IMU i → Normal (eqs. 31, 33, 35): the IMUs agree again within
  // clear_threshold and their attitudes within readmit_attitude for probation (k_Z4).
  double recover_threshold = 0.0;  // δ_Z4 ≤ δ_Z3: "the other IMU looks healthy" bound
  double probation = 0.0;          // s
  // A reading that repeats exactly (bit for bit, every axis checked alone) for
  // stuck_window is frozen or zero: a live MEMS output carries noise. An axis whose
  // live runs are longer by chance (noise below one LSB) needs the longer run it
  // learned (stuck_detector.hpp).
  double stuck_window = 0.0;  // s; 0 disables
  // Part tolerance of eqs. 24-29 (dimensionless): δ_Z1 and δ_Z2 of a pair of IMUs
  // each grow by relative_threshold · ‖z − z̄‖, z̄ the reading at which their static
  // difference was learned (the smaller of the two IMUs' departures from it). Two
  // healthy parts differ by scale factor, cross-axis sensitivity and mounting, a
  // difference proportional to the reading that the learned offset removes only at
  // z̄ (gyro: rate ≈ 0; accel: specific force ≈ hover). 0: fixed thresholds.
  double relative_threshold = 0.0;
  bool operator==(const SensorFdirConfig&) const = default;
};

struct MagFdirConfig : SensorFdirConfig {
  // Eq. 30: | ‖M_i‖ − |M_E| | > norm_fault_threshold for norm_fault_window → fault on i.
  double norm_fault_threshold = 0.0;  // fraction of |M_E|
  double norm_fault_window = 0.0;     // s
  // Eq. 31: | ‖M_i‖ − |M_E| | ≤ norm_recover_threshold (part of the re-admission).
  double norm_recover_threshold = 0.0;  // fraction of |M_E|
  bool operator==(const MagFdirConfig&) const = default;
};

// The link automaton of each IMU: missing and stalled samples.
struct LinkFdirConfig {
  double timeout = 0.05;         // s without a sample: fault of that IMU (stalled stream)
  double missed_fraction = 0.2;  // fraction of missed samples (averaged over window) → fault
  double window = 1.0;           // s: time constant of that average
  double probation = 1.0;        // s of continuous samples before re-admission
  bool operator==(const LinkFdirConfig&) const = default;
};

// Hardware voting (VoteMode::kTriplex): per sensor, the far reading from the mean
// of the nearest two is flagged when beyond the threshold for `persistence`.
struct TriplexFdirConfig {
  double accel_threshold = 0.8;  // m/s²
  double gyro_threshold = 0.1;   // rad/s (after the initial-bias correction)
  double mag_threshold = 0.15;   // fraction of |M_E|
  double persistence = 0.05;     // s
  bool operator==(const TriplexFdirConfig&) const = default;
};

// What is published and how source switches stay bumpless.
struct VoterOutputConfig {
  double blend_time_constant = 0.3;       // s: a switch offset decays with this time constant
  double alignment_time_constant = 10.0;  // s: learns each filter's rotation to the blend
  // rad: a recovered or restarted filter rejoins when its tilt is within this of a
  // healthy one (a restart levels on one vibrating sample: a few hundredths off).
  double readmit_attitude = 0.15;
  double max_step = 0.5;  // rad: a switch offset beyond this is not blended but stepped
                          // (reset_counter / delta_q_reset published)
  bool operator==(const VoterOutputConfig&) const = default;
};

// Thresholds from the vehicle's own data (healthy_spread.hpp): every threshold of
// eqs. 24-35 above is the floor of one that grows with the healthy spread of the
// difference it bounds, learned in flight while the IMUs agree.
struct SpreadConfig {
  // 1, [0, 50]: a difference counts against its threshold only beyond this many of
  // its own healthy σ (per axis). 0: fixed thresholds, as configured above.
  double factor = 5.0;
  double time_constant = 20.0;  // s, > 0: memory of the learned spread
  // s, > 0: eqs. 24-35 also judge the pairwise difference and the isolation residuals
  // low-passed with this time constant, each against the spread of that low-pass: a
  // bias that vibration hides sample by sample shows in its mean.
  double slow_time_constant = 0.25;
  bool operator==(const SpreadConfig&) const = default;
};

struct FdirConfig {
  SensorFdirConfig accel{0.6, 0.02, 0.3, 0.5, 0.45, 0.03, 0.25, 2.0, 0.1, 0.05};
  SensorFdirConfig gyro{0.08, 0.02, 0.04, 0.5, 0.03, 0.03, 0.015, 2.0, 0.1, 0.05};
  MagFdirConfig mag{{0.1, 0.02, 0.05, 0.5, 0.08, 0.03, 0.04, 2.0, 0.15, 0.08}, 0.12, 0.05, 0.06};
  // s: the automata start this long after every filter is initialised; meanwhile
  // the static differences between the IMUs and the references are learned (the
  // paper's "initial time" at which b̂_0i is taken; the vehicle is on the ground).
  double startup_time = 2.0;
  // s: an Alert that neither clears nor isolates for this long becomes Undecidable.
  double undecidable_after = 3.0;
  // s: while Undecidable, the isolation test restarts from the current readings this
  // often (baselines, the gyro's open-loop prediction). A test run open loop for long
  // fails for healthy IMUs too (a body-fixed hard iron turns with the gyro prediction:
  // ~0.06 |M_E| per rad turned; drag and thrust change the accelerometer), while a
  // fault that goes on shows again in every fresh window.
  double undecidable_retry = 1.0;
  // s: low-pass time constant of the isolation residuals (vibration aliasing).
  double residual_time_constant = 0.03;
  // s: the static difference of two healthy IMUs (scale, bias, mounting) is learned
  // with this time constant while Normal and removed before eqs. 24-29.
  double offset_time_constant = 20.0;
  // s: the bias that the gyro isolation removes follows the filter's bias estimate
  // with this time constant while the gyros agree (frozen otherwise), so a fault
  // the faulty filter starts absorbing never hides in it.
  double bias_time_constant = 1.0;
  SpreadConfig spread;
  LinkFdirConfig link;
  TriplexFdirConfig triplex;
  VoterOutputConfig output;
  bool operator==(const FdirConfig&) const = default;
};

std::vector<ConfigIssue> validate(const PairingConfig& config,
                                  const std::string& prefix = "pairing");
std::vector<ConfigIssue> validate(const FdirConfig& config, const std::string& prefix = "fdir");

}  // namespace ftimu
