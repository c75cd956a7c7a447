// Private building blocks of FramePairer and FaultTolerantVoter (voter.hpp).
// Fixed-size types only: the voter's step runs on the daemon's real-time thread.
#pragma once

#include <array>
#include <cstdint>

#include "ftimu/core/fdir/fdir_automaton.hpp"
#include "ftimu/core/fdir/fdir_config.hpp"
#include "ftimu/core/fdir/fdir_types.hpp"
#include "ftimu/core/fdir/healthy_spread.hpp"
#include "ftimu/core/fdir/reading_history.hpp"
#include "ftimu/core/fdir/stuck_detector.hpp"
#include "ftimu/core/fdir/velocity_witness.hpp"

namespace ftimu::detail {

// An IMU or a sensor as the index of the voter's per-IMU and per-sensor arrays.
constexpr std::size_t at(int imu) {
  return static_cast<std::size_t>(imu);
}
constexpr std::size_t at(Sensor s) {
  return static_cast<std::size_t>(s);
}

// The thresholds of automaton `s` (accelerometer, gyro or magnetometer).
inline const SensorFdirConfig& sensor_config(const FdirConfig& c, Sensor s) {
  return s == Sensor::kAccel  ? c.accel
         : s == Sensor::kGyro ? c.gyro
                              : static_cast<const SensorFdirConfig&>(c.mag);
}

// The isolation residuals of one IMU (eqs. 32-35) low-passed at one time scale, and
// their baselines from the last moment the IMUs agreed. Two scales: the fast one
// (residual_time_constant) sees a step at once on a quiet airframe; the slow one
// (spread.slow_time_constant) sees a bias that a vibrating airframe hides sample by
// sample. Each has its own learned healthy spread.
struct ResidualPath {
  Vec3 accel = Vec3::Zero();  // m/s²: measured − C_BE(q⁻)g
  Vec3 accel_base = Vec3::Zero();
  // The raw specific force, same low-pass and baseline: the rigid-body model of a
  // multirotor, whose specific force stays along its thrust axis whatever its tilt.
  Vec3 raw = Vec3::Zero();
  Vec3 raw_base = Vec3::Zero();
  Vec3 mag = Vec3::Zero();  // |M_E|: measured − C_BE(q⁻)M_E
  Vec3 mag_base = Vec3::Zero();
  Vec3 gyro = Vec3::Zero();  // |M_E|: measured field − the gyro-only prediction
  // Healthy spread of each residual (accel, gyro, mag) against the other IMUs': the
  // departure of this IMU's residual from their mean, less its low-pass of length
  // undecidable_retry, learned while the automaton agrees (healthy_spread.hpp). The
  // vehicle's motion is common to every IMU and leaves it out; each unit's own
  // vibration, lever arm and clock stay in it.
  std::array<HealthySpread, 3> spread{};
  // Explicitly zero: Eigen leaves a default-constructed Vec3 uninitialised, and `{}` only
  // default-constructs the elements.
  std::array<Vec3, 3> apart_lag{Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
};
inline constexpr int kPaths = 2;  // fast, slow
// The velocity witness's healthy spread is learned in this many bins of its age over
// the witness window (a healthy velocity grows with the time it integrates).
inline constexpr int kWitnessAges = 16;

// What the voter keeps per sensor of one IMU (accelerometer, gyro, magnetometer), in
// the units it compares them in: m/s², rad/s, and the field as a fraction of |M_E|.
struct SensorTrack {
  // Learned static difference of this sensor from the mean of the healthy IMUs',
  // removed before eqs. 24-29 (the gyro's: b̂_0i − mean b̂_0 of eq. 26, see
  // sensor_reading()).
  Vec3 offset = Vec3::Zero();
  // The reading at which that offset was learned (same low-pass): the part-tolerance
  // term of eqs. 24-29 grows with the departure from it.
  Vec3 op = Vec3::Zero();
  // This IMU's stamp of the sample the offset last learned from, while learning goes on
  // without a break (-1 after one): a sensor compared only in some sets (the 100 Hz
  // magnetometers, IMUs at different rates) learns by the time between its updates.
  std::int64_t learned_t_ns = -1;
  StuckDetector stuck_detector;
  bool stuck = false;  // frozen or zero (direct evidence)
};

// What the voter derives from one IMU's frames over time.
struct ImuChannel {
  bool present = false;  // this IMU has a frame in the current set
  // Present, or absent without a missed sample since its last frame (a slower stream
  // between two of its samples, AlignedFrames::missed): its latest frame is current and
  // is compared, held. At one rate for all, current is present.
  bool current = false;
  bool usable = false;  // filter initialised, frame current
  ImuFrame frame;       // the latest frame (copy: the pairer's buffer moves on)
  // Its accelerometer moved to the IMUs' common point (lever_arm.hpp).
  Vec3 accel = Vec3::Zero();
  std::int64_t last_t_ns = -1;
  double dt = 0.0;  // s since this IMU's previous frame
  std::uint32_t filter_resets = 0;
  bool filter_reset_now = false;  // the filter re-initialised since the previous frame

  // b̂_0i of eq. 26: follows the filter's bias slowly while the gyro automaton is Normal.
  Vec3 bias_ref = Vec3::Zero();
  bool bias_ref_valid = false;
  double field_norm = 0.0;  // |M_E| of this IMU's filter (magnetometer units)
  // Its latest magnetometer reading over field_norm and its learned relative scale
  // (mag_scale.hpp).
  Vec3 mag = Vec3::Zero();
  // accel, the gyro and mag of its recent frames, and what the automata compare: those
  // of the frame `lag_frames` back from its latest, its sample nearest the set's common
  // instant (clock_lag.hpp; 0: the latest readings themselves), indexed by Sensor.
  ReadingHistory history;
  std::array<Vec3, 3> compared{Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
  int lag_frames = 0;

  std::array<SensorTrack, 3> sensors{};  // indexed by Sensor (kAccel, kGyro, kMag)
  SensorTrack& track(Sensor s) { return sensors[static_cast<std::size_t>(s)]; }
  const SensorTrack& track(Sensor s) const { return sensors[static_cast<std::size_t>(s)]; }
  double offset_age = 0.0;  // s of learning the offsets (running mean until offset_time_constant)
  // The gyro stepped faster than a vehicle turns (ImuFrame::gyro_step) since the gyros
  // last agreed: this IMU is left out of the output until they agree again or the gyro
  // automaton has decided (update_suspects).
  bool gyro_stepped = false;
  // The gyro spikes its spike guard dropped lately: +1 per spike, decaying with
  // fdir.intermittent.window (a run of them is direct evidence, eq. 30's kind).
  double spike_load = 0.0;

  // Isolation residuals (eqs. 32-35) at two time scales (ResidualPath), valid once
  // the filter has produced one.
  std::array<ResidualPath, kPaths> res{};
  bool res_valid = false;
  bool mag_res_valid = false;
  // Gyro isolation: the magnetometer predicted by this IMU's own gyro alone (the
  // UKF's process model, eq. 3), closed on the measurement while the gyros agree.
  Vec3 gyro_mag_pred = Vec3::Zero();  // fraction of |M_E|, body frame
  bool gyro_pred_valid = false;
  // Without a magnetometer: the velocity this IMU integrates since the gyros agreed
  // (velocity_witness.hpp), and the probe run restarted every witness window whose
  // healthy spread, by the probe's age, says how large that velocity grows on this
  // vehicle in that time.
  VelocityWitness witness;
  VelocityWitness probe;
  std::array<HealthySpread, kWitnessAges> probe_spread{};

  Persistence mag_norm_bad;  // eq. 30
  bool mag_norm_ok = true;   // eq. 31
  double mag_norm_dev = 0.0;

  // Rotation from this filter's attitude to the blend (learned while all agree); and
  // whether `align` still holds the one learned before the filter re-initialised.
  Quat align = Quat::Identity();
  bool align_valid = false;
  bool align_before_reset = false;

  // What feeds this IMU's filter (sensor_feed.hpp, voter_feeds.cpp).
  FilterFeeds feeds;
  // Whether its filter may make the output (filter_healthy_imus) at the last step, and
  // whether, having come back, it waits to agree with the output (voter_rejoin.cpp).
  bool candidate = false;
  bool rejoining = false;
  // The voter restarts this filter from the others' attitude at the next plan_feeds
  // (a part the preflight check convicted: voter_preflight.cpp).
  bool reseed = false;
  // How its filter used the last magnetometer sample it had (fused, rejected as
  // disturbed, learned); kAbsent until one, and after a restart.
  MagUse last_mag_use = MagUse::kAbsent;
};

// Sensor `s` of the channel in the units the voter compares it in, at the set's common
// instant (ImuChannel::compared); false for a magnetometer whose filter does not know
// |M_E| yet.
inline bool comparable_reading(const ImuChannel& c, Sensor s, Vec3& z) {
  if (s == Sensor::kLink || (s == Sensor::kMag && !(c.field_norm > 0.0))) return false;
  z = c.compared[static_cast<std::size_t>(s)];
  return true;
}

// IMU c, with frame `f` (null: absent) and `missed` samples in this set, is held: absent
// without a missed sample since its last frame (a slower stream between its samples).
// Read before update_channel, `c.current` is the previous set's.
inline bool held(const ImuChannel& c, const ImuFrame* f, int missed) {
  return f == nullptr && missed == 0 && c.last_t_ns >= 0 && c.current;
}

// One pair of IMUs as one automaton compares them (eqs. 24-29): the difference of
// their offset-free readings low-passed, and the healthy spread of the raw and of the
// low-passed difference (healthy_spread.hpp).
struct PairState {
  Vec3 difference = Vec3::Zero();  // z_i − z_j of the last update
  Vec3 low_passed = Vec3::Zero();  // its low-pass (spread.slow_time_constant)
  std::int64_t last_ns = -1;       // time of the last update (-1: none yet)
  double dt = 0.0;                 // s covered by the last update
  HealthySpread raw, slow;         // learned spread of `difference` and `low_passed`
};
inline constexpr int kPairs = 3;  // (1,2), (1,3), (2,3)
inline int pair_index(int i, int j) {
  return i + j - 1;  // i < j
}

// One of the automata A, G, M (paper Fig. 1) for up to three IMUs: its memory of
// Fig. 1 (fdir_automaton.hpp) and what its evidence providers keep between steps.
struct SensorAutomaton : AutomatonMemory {
  double disagreement = 0.0;
  bool agreeing = true;                      // disagreement ≤ δ_Z2: baselines may follow
  std::array<double, kMaxImus> statistic{};  // isolation statistic per IMU
  // Each IMU's isolation statistic without the healthy spread's weights (accelerometer,
  // three candidates or more): how far its residual changed in m/s², vibration and
  // the models' failure in a manoeuvre included (vouched).
  std::array<double, kMaxImus> unweighted_statistic{};
  // IMUs the output leaves out until this automaton decides (update_suspects).
  ImuSet suspects;
  ImuSet stepped;  // the gyro's only: IMUs left out after a gyro step (stepped_gyros)
  // The gyro's only: IMUs without a magnetometer that the two others outvote, left out
  // while the velocity witness has not yet decided (update_outvoted_gyros).
  ImuSet outvoted;
  // Undecidable on the preflight check's pair it could not tell apart (voter_preflight.cpp):
  // the isolation test does not choose between them, and the vehicle's first move ends it.
  bool undecided_at_rest = false;
  std::array<PairState, kPairs> pairs{};
};

// The link automaton of one IMU.
struct LinkAutomaton {
  MonitorState state = MonitorState::kNormal;
  std::int64_t last_seen_ns = -1;
  double missed_avg = 0.0;     // share of this IMU's own samples missed (AlignedFrames::missed)
  std::int64_t avg_t_ns = -1;  // set time of the average's last update
  Persistence recover;
};

// Bumpless output: published = target ⊗ offset, the offset decays to identity.
struct OutputState {
  bool valid = false;
  Quat published = Quat::Identity();
  Quat offset = Quat::Identity();
  std::array<double, kMaxImus> weight{};
  std::array<std::uint32_t, kMaxImus> resets{};
  std::int64_t last_t_ns = -1;
  std::int64_t last_valid_ns = -1;  // the last set published from a healthy IMU
};

// The mean of the attitudes q[i] weighted by w[i] > 0 (i < n), on one side of ±q: the
// output's target before the bumpless offset (voter_output.cpp).
Quat weighted_mean(const std::array<Quat, kMaxImus>& q, const std::array<double, kMaxImus>& w,
                   int n);

// Per-step event buffer: at most a few transitions per automaton per step.
inline constexpr int kMaxEventsPerStep = 32;

}  // namespace ftimu::detail
