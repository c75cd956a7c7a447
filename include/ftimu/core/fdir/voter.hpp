// The fault monitor and voter (paper section IV) and the time pairing of the IMUs'
// frames. Pure core: the replay and the daemon's voter thread call exactly these.
// Contract shared by ftimu-replay and ftimud; implementation: src/core/voter*.cpp.
//
// Decisions the paper leaves open (docs/PAPER-NOTES.md), in short (docs/FDIR.md in full):
// - Detection (eqs. 24-29) compares the IMUs' raw readings after removing their
//   learned static difference (scale, bias, mounting of two healthy parts); gyros
//   after their initial bias estimate b̂_0i (followed slowly while Normal).
// - Isolation (eqs. 32-35): accelerometer and magnetometer — raw measurement minus
//   the filter's a-priori prediction (C_BE(q⁻)g, C_BE(q⁻)M_E), relative to the same
//   residual when the IMUs last agreed (this removes the linear acceleration that
//   eq. 4 ignores); in duplex projected on the direction in which the two IMUs'
//   residuals part, so a common change counts against neither. Gyroscope — the
//   magnetometer predicted by the IMU's own gyro alone (eq. 3 open loop) since the
//   gyros last agreed, against its own magnetometer: a faulty gyro turns its
//   prediction away from the field it measures, a healthy one does not, and the
//   magnetometer (a 3-D vector, unlike a quadrotor's accelerometer, which reads
//   "level" in a coordinated bank) sees every axis of attitude error. Plus two
//   per-IMU checks: eq. 30 (field norm) and an exact-repeat test (frozen / zero).
// - Output: Normal — the mean of the healthy filters' attitudes, each mapped by
//   its learned rotation to the blend; Alert and Undecidable — the blend less the
//   IMUs whose isolation statistic is clearly the larger once they separate (with
//   two IMUs, the smaller one alone); Fault on i — IMU j ≠ i only, unless the isolated
//   sensor is an accelerometer or magnetometer: then filter i is fed another IMU's
//   healthy one and rejoins (voter_feeds.cpp, sensor_feed.hpp).
//   Every change of source is bumpless (a decaying offset); a step beyond
//   output.max_step is published with reset_counter / delta_q_reset.
// - Both IMUs suspect, or isolation undecided → kUndecidable, status kDegraded;
//   no healthy IMU left → kNoValidOutput.
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "ftimu/core/fdir/clock_lag.hpp"
#include "ftimu/core/fdir/fdir_config.hpp"
#include "ftimu/core/fdir/fdir_types.hpp"
#include "ftimu/core/fdir/lever_arm.hpp"
#include "ftimu/core/fdir/mag_scale.hpp"
#include "ftimu/core/fdir/preflight_check.hpp"
#include "ftimu/core/fdir/stream_period.hpp"
#include "ftimu/core/fdir/vote_mode.hpp"
#include "ftimu/core/fdir/voter_detail.hpp"

namespace ftimu {

// A time-aligned set: frame[i] is null when IMU i has no sample in this period
// (missed sample, dropout, stalled or lost link). Pointers stay valid until the
// next FramePairer::pop().
struct AlignedFrames {
  std::int64_t t_ns = 0;
  std::array<const ImuFrame*, kMaxImus> frame{};
  // Samples IMU i missed since its previous set, by its own period: the link
  // automaton's input. At one rate for all, 1 where frame[i] is null and 0 where it is
  // not; a slower IMU is absent from the sets of a faster one without missing any.
  std::array<std::uint8_t, kMaxImus> missed{};
};

// Pairs the IMUs' frames by time: frames closer than half a sample period belong
// to one set (the IMUs' clocks jitter and drift against each other over USB). IMUs
// at different rates (200 and 250 Hz, 200 Hz and 1 kHz) are paired each by its own
// period, learned from its stamps (stream_period.hpp): two frames join when they are
// within half the shorter of their periods, so a frame joins the one nearest it of a
// faster stream, and a set waits only for the IMUs whose next frame is due within its
// window (a 1 kHz frame does not wait 4 ms for the 200 Hz one). A set is emitted as
// soon as every IMU due has contributed, or at the latest when `now_ns` is past its
// time by the configured wait, so a silent IMU never stalls the output. Fixed
// capacity, no allocation after construction.
class FramePairer {
 public:
  // `sample_period_s`: the IMUs' nominal sample period, the unit of `config` until each
  // IMU's own period is learned; `periods_s`: one per IMU.
  FramePairer(int imu_count, const PairingConfig& config, double sample_period_s);
  FramePairer(int imu_count, const PairingConfig& config, std::span<const double> periods_s);
  void set_config(const PairingConfig& config);
  // False (and counted) when the frame is too old to pair or the buffer is full.
  bool push(const ImuFrame& frame);
  bool pop(std::int64_t now_ns, AlignedFrames& out);
  std::uint64_t dropped() const;
  // IMU i's sample period as learned from its stamps (the nominal one until then), ns.
  std::int64_t period_ns(int imu) const;

  static constexpr int kCapacity = 32;  // frames per IMU (160 ms at 200 Hz)
  // A frame's stamp comes at most this share of its period before its expected time
  // (stamps are the boards' sample times, read_stamps.hpp: they jitter little). Within
  // it a set waits for a slower IMU's frame that may join it; a larger share makes the
  // sets of a faster IMU wait for frames that then do not join (0.25: 3 ms at 200 Hz
  // beside 250 Hz).
  static constexpr double kEarlyShare = 0.1;

 private:
  struct Ring {
    std::array<ImuFrame, kCapacity> buf{};
    int head = 0;
    int size = 0;
  };
  // The window within which frames of IMUs i and j join one set.
  std::int64_t tolerance_ns(int i, int j) const;
  // Whether IMU i, with no frame waiting, may still send one within the window of the
  // set that IMU `anchor` opens at t0.
  bool due(int i, int anchor, std::int64_t t0) const;
  // IMU i's expected stamps that passed without a frame, up to this set (`head`: its
  // next waiting frame, INT64_MIN for none); advances its expected stamp.
  std::uint8_t count_missed(int i, int anchor, std::int64_t t0, std::int64_t head);

  int imu_count_;
  PairingConfig config_;
  std::array<std::int64_t, kMaxImus> nominal_ns_{};
  std::array<detail::StreamPeriod, kMaxImus> clock_{};
  std::array<Ring, kMaxImus> rings_{};
  std::array<ImuFrame, kMaxImus> current_{};  // the frames of the last popped set
  std::int64_t last_emitted_ns_ = INT64_MIN;
  int last_anchor_ = 0;             // the IMU that opened the last set
  std::uint32_t last_members_ = 0;  // bit i: IMU i had a frame in the last set
  std::array<std::int64_t, kMaxImus> newest_ns_{INT64_MIN, INT64_MIN, INT64_MIN};
  // The stamp each IMU's next frame is expected at (its last paired frame plus its
  // period, advanced by a period per missed sample); INT64_MIN before its first set.
  std::array<std::int64_t, kMaxImus> expected_ns_{INT64_MIN, INT64_MIN, INT64_MIN};
  std::uint64_t dropped_ = 0;
};

// Automata A, G, M and link, and the voter, for 1 to 3 IMUs.
class FaultTolerantVoter {
 public:
  FaultTolerantVoter(int imu_count, VoteMode mode, const FdirConfig& config);
  // New thresholds from the next step (live reload); automaton states are kept.
  void set_config(const FdirConfig& config);
  const VotedAttitude& step(const AlignedFrames& frames);
  // The last step's output (before the first: no valid output, every filter on its own
  // sensors); its feeds are what the filters apply to their next samples.
  const VotedAttitude& output() const { return out_; }
  // Transitions produced by the last step() (fixed capacity, no allocation).
  std::span<const MonitorEvent> events() const;

  // Beyond the contract (diagnostics, tests, benchmark): the automata's inner view.
  int imu_count() const { return imu_count_; }
  VoteMode mode() const { return mode_; }
  const FdirConfig& config() const { return config_; }
  // Disagreement of the last step (eqs. 24-29) and isolation statistic per IMU.
  double disagreement(Sensor s) const { return automata_[static_cast<int>(s)].disagreement; }
  double isolation_statistic(Sensor s, int imu) const {
    return automata_[static_cast<int>(s)].statistic[static_cast<std::size_t>(imu)];
  }
  // The healthy spread (rms per axis) the monitor learned of the difference of IMUs i < j
  // of `s` (healthy_spread.hpp; 0 where nothing is learned).
  Vec3 pair_spread(Sensor s, int i, int j) const {
    return automata_[static_cast<int>(s)]
        .pairs[static_cast<std::size_t>(detail::pair_index(i, j))]
        .raw.sigma();
  }
  // IMU i's learned position from the centroid of the others (m, lever_arm.hpp).
  const Vec3& lever_arm(int imu) const { return lever_.position(imu); }
  // IMU i's learned clock lag from the centroid of the others (s, clock_lag.hpp; > 0: its
  // stamps are late).
  double clock_lag(int imu) const { return lag_.lag(imu); }
  // When the automata start (the start-up window after the first set with every filter
  // initialised), ns; -1 before that set.
  std::int64_t automata_start_ns() const {
    return started_ns_ < 0 ? -1 : started_ns_ + seconds_to_ns(config_.startup_time);
  }
  // The preflight check's verdict on `s` at this step (preflight_check.hpp; none while
  // the vehicle moves).
  const detail::PreflightVerdict& preflight(Sensor s) const {
    return preflight_verdict_[static_cast<std::size_t>(s)];
  }
  // IMU i's magnetometer scale against the others' (mag_scale.hpp).
  double mag_scale(int imu) const { return mag_scale_.gain(imu); }
  // The learned rotation from IMU i's filter attitude to the blend; false while none is
  // learned. restore_alignment() takes one saved by a voter that stopped (the daemon's
  // warm restart, warm_state.hpp), before the first step.
  bool alignment(int imu, Quat& align) const;
  void restore_alignment(int imu, const Quat& align);
  // What the monitor has learned of this vehicle's IMUs (offsets, b̂_0i, healthy
  // spreads: voter_learning.cpp), for the daemon's warm restart. save_learning() is false
  // if it did not fit (it always fits: a test says so); restore_learning() takes what
  // save_learning() of a voter of the same IMU count wrote, before the first step, and is
  // false (nothing changed) for bytes that do not read back as such.
  static constexpr std::size_t kLearningBytes = 6144;
  bool save_learning(std::span<std::uint8_t, kLearningBytes> out) const;
  bool restore_learning(std::span<const std::uint8_t, kLearningBytes> in);
  // Transitions not kept since construction (more than kMaxEventsPerStep in one step).
  std::uint64_t events_dropped() const { return events_dropped_; }

 private:
  // Every learned field of save_learning(), in one order, to `ar` (voter_learning.cpp).
  template <class Self, class Archive>
  static void visit_learning(Self& v, Archive& ar);
  void update_channel(int i, const ImuFrame* f, int missed, std::int64_t t_ns);
  void update_accel_residuals(detail::ImuChannel& c,
                              const std::array<double, detail::kPaths>& gain);
  void update_mag_residuals(detail::ImuChannel& c, const std::array<double, detail::kPaths>& gain);
  void update_links(const AlignedFrames& frames);
  void update_body_rate(const AlignedFrames& frames);  // the lever arm's motion terms
  void learn_lever_arms();
  void learn_clock_lags();
  void align_readings();  // ImuChannel::compared at the set's common instant
  void learn_mag_scales();
  // The preflight check (voter_preflight.cpp).
  void update_preflight();
  ImuSet preflight_evidence(Sensor s, ImuSet usable, ImuSet active);
  void unlearn_static_difference(Sensor s, ImuSet parts, ImuSet reference);
  void apply_preflight(Sensor s, ImuSet active, ImuSet evidence, const detail::Decision& d);
  void realign_without(int faulty);  // the healthy filters aligned to their own mean
  // True when this step of `s` ends here (SensorAutomaton::undecided_at_rest).
  bool undecided_at_rest(Sensor s, detail::Evidence& e);
  bool pairs_agree(Sensor s, ImuSet imus) const;  // every pair within δ_Z2
  void update_offsets();
  void learn_offsets(Sensor s, ImuSet base);
  void restart_offsets_on_motion();
  void update_residuals();
  void step_duplex_like(Sensor s);  // duplex and triplex-ukf (isolation on the UKFs)
  // The evidence providers of step_duplex_like (voter_duplex.cpp).
  // `preflight`: the part of it the preflight check gave (voter_preflight.cpp).
  ImuSet direct_evidence(Sensor s, ImuSet usable, ImuSet active, bool& fresh, ImuSet& preflight);
  void learn_while_agreeing(Sensor s, const detail::Evidence& e);
  void readmission_guards(Sensor s, ImuSet usable, detail::Evidence& e) const;
  void update_pairs(Sensor s, ImuSet usable);        // pairwise differences, low-passed
  void learn_pair_spreads(Sensor s, ImuSet active);  // their healthy spread
  void learn_residual_spreads(Sensor s, ImuSet imus);
  // Per-axis weights (≤ 1) that bring IMU i's isolation residual of `s` to the footing
  // of the thresholds, from its healthy spread.
  Vec3 isolation_weights(Sensor s, int i, int path) const;
  void learn_witness_spreads(ImuSet imus);
  void update_witness_use();
  double witness_window() const;
  int witness_age_bin(double age) const;
  using ModelStatistics = std::array<std::array<double, kMaxImus>, 3>;
  // Each IMU's isolation statistic of `s` under each model at one time scale, in units
  // of its healthy spread (`weighted`) or as it is; returns the number of models.
  int path_statistics(Sensor s, ImuSet active, int path, ModelStatistics& by_model,
                      bool weighted = true) const;
  int model_statistics(Sensor s, ImuSet active, bool vibrating, bool weighted,
                       ModelStatistics& by_model, std::array<double, kMaxImus>& statistic) const;
  int update_statistics(Sensor s, ImuSet active, ModelStatistics& by_model);
  // The gyro's accelerometer witness, where a candidate has no magnetometer.
  void add_velocity_witness(ImuSet active, std::array<double, kMaxImus>& gyro) const;
  ImuSet vouched(Sensor s, ImuSet active, const ModelStatistics& by_model, int models,
                 bool& all_high) const;
  void follow_baselines(Sensor s, ImuSet imus);   // residual baselines := residuals
  void restart_isolation(Sensor s, ImuSet imus);  // a fresh test window (Undecidable)
  std::array<double, kMaxImus> isolation_statistics(const std::array<Vec3, kMaxImus>& delta,
                                                    ImuSet active) const;
  void step_triplex(Sensor s);  // hardware voting (voter_triplex.cpp)
  void vote_of_three(Sensor s, const std::array<int, kMaxImus>& idx, detail::Evidence& e);
  void vote_of_two(Sensor s, const std::array<int, kMaxImus>& idx, detail::Evidence& e);
  void triplex_readmission(Sensor s, ImuSet usable, const std::array<int, kMaxImus>& idx, int n,
                           detail::Evidence& e);
  void update_biases();
  void update_suspects(Sensor s);  // the IMUs the output leaves out until isolated
  void update_statistic_suspects(Sensor s, ImuSet active);
  ImuSet stepped_gyros(ImuSet active);
  void update_outvoted_gyros(ImuSet active);
  void learn_alignment();
  // Sensor-level reconfiguration (voter_feeds.cpp).
  void plan_feeds();
  SensorFeed feed_for(Sensor s, int i, const SensorFeed& current) const;
  FilterSeed seed_for(int i, const FilterSeed& current) const;
  ImuSet filter_healthy_imus() const;  // filters whose gyro and fed sensors are healthy
  // `candidates` less those come back and not yet agreeing (`healthy`: filter_healthy_imus).
  ImuSet rejoined(ImuSet healthy, ImuSet candidates);
  bool agrees_with(int i, ImuSet others, double max_angle, bool aligned) const;
  void update_aligning(ImuSet out);  // VotedAttitude::aligning of the output `out`
  void update_heading_aided(const std::array<double, kMaxImus>& w);
  void publish();
  // The IMUs of `healthy` (filter_healthy_imus) the output is made of (voter_output.cpp).
  ImuSet output_set(ImuSet healthy) const;
  std::array<double, kMaxImus> output_weights(ImuSet h) const;
  void report_states();
  Quat bumpless(const Quat& target, const std::array<double, kMaxImus>& w, bool restarted);
  ImuSet healthy_imus() const;
  ImuSet usable_imus() const;
  // `unit`: the link automaton's IMU (1-based), 0 for A, G, M. Beyond
  // kMaxEventsPerStep in one step an event is counted in events_dropped(), not kept.
  void emit(Sensor s, MonitorState from, MonitorState to, int imu, ImuSet faulty, int unit = 0);
  // Every transition of `d`, each marked with `cause`.
  void emit(Sensor s, const detail::Decision& d, EventCause cause = EventCause::kMonitor);
  bool readmittable(int i) const;
  Vec3 sensor_reading(Sensor s, int i) const;  // offset-free reading, sensor units
  // False for a magnetometer without a sample of its own this step (it runs slower).
  bool has_new_sample(Sensor s, int i) const;
  // ‖z_i − z_j‖ less the part tolerance relative_threshold · min departure of the
  // two readings from their learned operating point (eqs. 24-29, sensor units).
  double pair_disagreement(Sensor s, int i, int j) const;
  bool outvoted(Sensor s, ImuSet active, int i) const;  // voter_duplex.cpp
  double departure(Sensor s, int i) const;              // ‖z_i − z̄_i‖, sensor units
  double relative_threshold(Sensor s) const;
  ImuSet link_healthy_imus() const;

  int imu_count_;
  VoteMode mode_;
  FdirConfig config_;
  std::int64_t t_ns_ = 0;
  bool witness_running_ = false;  // some IMU lacks a magnetometer witness (update_witness_use)
  std::int64_t started_ns_ = -1;  // first set with every IMU's filter initialised
  bool at_rest_ = false;          // every usable IMU's filter said still, and not most since
  bool in_startup() const;
  std::array<detail::ImuChannel, kMaxImus> ch_{};
  std::array<detail::SensorAutomaton, 3> automata_{};  // accel, gyro, mag
  std::array<detail::LinkAutomaton, kMaxImus> links_{};
  detail::LeverArmEstimator lever_;
  detail::ClockLagEstimator lag_;
  detail::MagScaleEstimator mag_scale_;
  detail::PreflightCheck preflight_;
  bool preflight_started_ = false;  // preflight_ holds samples of this rest
  double preflight_gravity_ = 0.0;  // the filters' |g| at rest this set; 0: not at rest
  std::array<detail::PreflightVerdict, 3> preflight_verdict_{};  // accel, gyro, mag
  std::int64_t mag_learned_ns_ = -1;  // the set the scales last learned from
  detail::OutputState out_state_;
  std::int64_t heading_unaided_ns_ = -1;  // heading on the gyros alone since (-1: aided)
  std::int64_t aligning_ns_ = -1;         // the output aligning since (-1: aligned)
  VotedAttitude out_;
  std::array<MonitorEvent, detail::kMaxEventsPerStep> events_{};
  int event_count_ = 0;
  std::uint64_t events_dropped_ = 0;
};

}  // namespace ftimu
