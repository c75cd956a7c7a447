// Per-IMU quantities the automata use: residuals for isolation (eqs. 30-35),
// exact-repeat and field-norm checks, the learned static differences between
// healthy IMUs and the initial-bias reference b̂_0i of eq. 26.
#include <algorithm>
#include <bit>
#include <cmath>

#include "ftimu/core/fdir/voter.hpp"

namespace ftimu {
namespace {

// First-order low-pass gain for one step of dt with time constant tau.
double lp_gain(double dt, double tau) {
  return dt <= 0.0 ? 1.0 : dt / (tau + dt);
}

// After start-up a sample counts at most this many of the learned σ (HealthySpread::
// learn): a unit's vibration level may change over a flight, but a fault that is still
// judged as agreement must not teach the monitor to ignore it at once.
constexpr double kSpreadClamp = 5.0;

// An IMU's residual of `s` at one time scale (the gyro's: its magnetometer witness).
Vec3 residual_of(const detail::ResidualPath& r, Sensor s) {
  return s == Sensor::kAccel ? r.accel : s == Sensor::kMag ? r.mag : r.gyro;
}

}  // namespace

void FaultTolerantVoter::update_channel(int i, const ImuFrame* f, int missed, std::int64_t t_ns) {
  detail::ImuChannel& c = ch_[static_cast<std::size_t>(i)];
  c.present = f != nullptr;
  c.current = c.present || detail::held(c, f, missed);
  c.filter_reset_now = false;
  if (!f) {
    c.usable = c.usable && (t_ns - c.last_t_ns) < seconds_to_ns(config_.link.timeout);
    return;
  }
  const bool first = c.last_t_ns < 0;
  c.dt = first ? 0.0 : std::clamp(ns_to_seconds(f->sample.t_ns - c.last_t_ns), 0.0, 1.0);
  c.last_t_ns = f->sample.t_ns;
  c.filter_reset_now = !first && f->filter_resets != c.filter_resets;
  c.filter_resets = f->filter_resets;
  c.frame = *f;
  c.gyro_stepped = c.gyro_stepped || f->gyro_step;
  if (c.spike_load > 0.0) {  // no exp per sample for the healthy majority
    c.spike_load *= std::exp(-c.dt / config_.intermittent.window);
    if (c.spike_load < 1e-3) c.spike_load = 0.0;
  }
  if (f->estimate.gyro_spike) c.spike_load += 1.0;
  const AttitudeEstimate& e = f->estimate;
  c.usable = e.initialized;
  if (e.mag_use != MagUse::kAbsent) c.last_mag_use = e.mag_use;
  if (!c.usable || c.filter_reset_now) {
    c.last_mag_use = e.mag_use;
    // A re-initialised filter starts from scratch: so do its residuals. Its alignment is
    // kept aside: a seed restores the filter into it (voter_feeds.cpp).
    c.res_valid = c.mag_res_valid = c.gyro_pred_valid = false;
    c.witness.stop();
    c.probe.stop();
    c.align_before_reset = c.align_valid || c.align_before_reset;
    c.align_valid = false;
    c.history.clear();
  }
  const ImuSample& s = f->sample;
  c.accel = config_.lever_arm.time_constant > 0.0 ? lever_.compensate(i, s.accel) : s.accel;
  const MagFdirConfig& M = config_.mag;
  const auto stuck = [&](Sensor z, const Vec3& reading) {
    detail::SensorTrack& k = c.track(z);
    k.stuck =
        k.stuck_detector.update(reading, s.t_ns, detail::sensor_config(config_, z).stuck_window);
  };
  stuck(Sensor::kAccel, s.accel);
  stuck(Sensor::kGyro, s.gyro);
  if (s.mag_valid) stuck(Sensor::kMag, s.mag);
  if (!c.usable) return;

  // A filter that learned a new field (or a new filter) starts a new high-pass.
  if (e.mag_reference.norm() != c.field_norm) mag_scale_.forget(i);
  c.field_norm = e.mag_reference.norm();
  const double mag_gain = config_.mag_scale.time_constant > 0.0 ? mag_scale_.gain(i) : 1.0;
  const bool new_mag = s.mag_valid && c.field_norm > 0.0;
  if (new_mag) c.mag = s.mag / (c.field_norm * mag_gain);
  c.history.push(s.t_ns, c.accel, s.gyro, new_mag ? &c.mag : nullptr);
  if (!c.bias_ref_valid) {
    c.bias_ref = e.bias;
    c.bias_ref_valid = true;
  }
  const std::array<double, detail::kPaths> gain = {
      lp_gain(c.dt, config_.residual_time_constant),
      lp_gain(c.dt, config_.spread.slow_time_constant)};
  update_accel_residuals(c, gain);
  // Gyro: turn the gyro-only magnetometer prediction and the velocity witnesses by this
  // IMU's own rate (minus b̂_0i): a body-frame vector of a fixed earth vector turns by −ω dt.
  const Quat turn = quat_exp((s.gyro - c.bias_ref) * c.dt).conjugate();
  if (c.gyro_pred_valid) c.gyro_mag_pred = turn * c.gyro_mag_pred;
  if (witness_running_) {
    c.witness.advance(turn, c.accel, c.dt);
    c.probe.advance(turn, c.accel, c.dt);
    if (!c.probe.started() || c.probe.age >= witness_window()) c.probe.start(e.accel_predicted);
  }
  if (s.mag_valid && c.field_norm > 0.0 && s.mag.allFinite()) update_mag_residuals(c, gain);
  c.mag_norm_bad.update(c.mag_norm_dev > M.norm_fault_threshold, s.t_ns, M.norm_fault_window);
}

// Each IMU compared at one instant (clock_lag.hpp): every one read back from its latest
// frame by the lag it is ahead of the most-lagged one, at its own sample nearest that
// instant (reading_history.hpp). Unless that is surely a period or more (none learned,
// the compensation off, sub-period lags as the ANSFL DOTs have) these are the latest
// readings themselves.
void FaultTolerantVoter::align_readings() {
  int most = -1;  // the most-lagged usable IMU
  for (int i = 0; i < imu_count_; ++i)
    if (ch_[static_cast<std::size_t>(i)].usable && (most < 0 || lag_.lag(i) > lag_.lag(most)))
      most = i;
  for (int i = 0; i < imu_count_; ++i) {
    detail::ImuChannel& c = ch_[static_cast<std::size_t>(i)];
    c.lag_frames = 0;
    if (c.usable && most >= 0) {
      // How far it is ahead of the most-lagged one, and that less twice its σ: a frame
      // other than the latest is read only once the lag is known to be a period or more.
      const double ahead = lag_.lag(most) - lag_.lag(i);
      const double sigma = std::hypot(lag_.lag_sigma(most), lag_.lag_sigma(i));
      c.lag_frames = c.history.frame_for(c.last_t_ns - seconds_to_ns(ahead),
                                         seconds_to_ns(std::max(0.0, ahead - 2.0 * sigma)));
    }
    c.compared = {c.accel, c.frame.sample.gyro, c.mag};
    if (c.lag_frames == 0) continue;
    for (Sensor z : {Sensor::kAccel, Sensor::kGyro, Sensor::kMag})
      c.history.at(z, c.lag_frames, c.compared[static_cast<std::size_t>(z)]);
  }
}

// Accelerometer: raw measurement against the a-priori prediction C_BE(q⁻)g — not
// the filter's prefiltered, de-weighted input (eq. 34) — at both time scales.
void FaultTolerantVoter::update_accel_residuals(detail::ImuChannel& c,
                                                const std::array<double, detail::kPaths>& gain) {
  const Vec3 ra = c.accel - c.frame.estimate.accel_predicted;
  for (int p = 0; p < detail::kPaths; ++p) {
    detail::ResidualPath& r = c.res[static_cast<std::size_t>(p)];
    const double g = gain[static_cast<std::size_t>(p)];
    r.accel = c.res_valid ? Vec3(r.accel + g * (ra - r.accel)) : ra;
    r.raw = c.res_valid ? Vec3(r.raw + g * (c.accel - r.raw)) : c.accel;
    if (!c.res_valid) {
      r.accel_base = r.accel;
      r.raw_base = r.raw;
    }
  }
  c.res_valid = true;
}

// Magnetometer (eqs. 30, 35) and the gyro's witness (eq. 33): the field norm, the
// residual against C_BE(q⁻)M_E, and the field that this IMU's own gyro predicts.
void FaultTolerantVoter::update_mag_residuals(detail::ImuChannel& c,
                                              const std::array<double, detail::kPaths>& gain) {
  const ImuSample& s = c.frame.sample;
  const Vec3 m = s.mag / c.field_norm;
  c.mag_norm_dev = std::abs(m.norm() - 1.0);
  c.mag_norm_ok = c.mag_norm_dev <= config_.mag.norm_recover_threshold;
  const Vec3 rm = m - c.frame.estimate.mag_predicted / c.field_norm;
  for (int p = 0; p < detail::kPaths; ++p) {
    detail::ResidualPath& r = c.res[static_cast<std::size_t>(p)];
    r.mag = c.mag_res_valid ? Vec3(r.mag + gain[static_cast<std::size_t>(p)] * (rm - r.mag)) : rm;
    if (!c.mag_res_valid) r.mag_base = r.mag;
  }
  c.mag_res_valid = true;
  if (!c.gyro_pred_valid) {
    c.gyro_mag_pred = m;
    for (auto& r : c.res) r.gyro.setZero();
    c.gyro_pred_valid = true;
  }
  // While the gyros agree the prediction is closed on the measurement (a
  // complementary filter with the residual time constant); while they disagree it
  // runs open loop, so a faulty gyro turns it away from the measured field.
  if (automata_[static_cast<int>(Sensor::kGyro)].agreeing)
    c.gyro_mag_pred += gain[0] * (m - c.gyro_mag_pred);
  for (int p = 0; p < detail::kPaths; ++p) {
    detail::ResidualPath& r = c.res[static_cast<std::size_t>(p)];
    r.gyro += gain[static_cast<std::size_t>(p)] * ((m - c.gyro_mag_pred) - r.gyro);
  }
}

// b̂_0i of eq. 26 follows each filter's bias estimate only while the gyro automaton
// is Normal and the gyros agree: a fault that the faulty filter starts absorbing
// into its bias can then never hide in the reference.
void FaultTolerantVoter::update_biases() {
  const bool follow = automata_[static_cast<int>(Sensor::kGyro)].agreeing;
  for (int i = 0; i < imu_count_; ++i) {
    detail::ImuChannel& c = ch_[static_cast<std::size_t>(i)];
    if (!c.present || !c.usable || !follow) continue;
    c.bias_ref += lp_gain(c.dt, config_.bias_time_constant) * (c.frame.estimate.bias - c.bias_ref);
  }
}

// The static difference of healthy IMUs of the same type (scale factor, bias,
// mounting: a few tenths of m/s² and a few % of |M_E| for MEMS parts) is learned
// as each IMU's departure from their mean, while the automaton is Normal (also
// between δ_Z2 and δ_Z1: a legitimate step of the difference, the motors starting, must
// not freeze them there; a fault crosses δ_Z1 in well under offset_time_constant); a
// running mean at first, then a low-pass of offset_time_constant.
// Per sensor, over the IMUs that sensor's automaton compares (not isolated by it,
// link up): a fault of another sensor of IMU i says nothing about this sensor of
// IMU i, which that automaton keeps comparing, so its offset must stay on the same
// footing as the others' (otherwise an accelerometer fault on one IMU would shift
// the gyro offsets of the others against its own).
//
// Each learning step weighs the time since the IMU's previous one (learned_t_ns): the
// magnetometers (100 Hz beside 200 Hz frames) and IMUs at different rates are compared
// only in some sets, and a gain of one frame period per update learned their offsets 2×
// (the magnetometers) to 5× (a 250 Hz IMU's magnetometer beside 200 Hz ones) slower than
// offset_time_constant: the motors' fields at take-off then raised the magnetometer
// automaton (the simulator's aggressive flights at 200 + 250 Hz). After a break in the
// learning (an Alert, the IMU out of the comparison) the step is one frame period.
void FaultTolerantVoter::update_offsets() {
  const ImuSet base = usable_imus() & link_healthy_imus();
  for (int z = 0; z < 3; ++z) {
    learn_offsets(static_cast<Sensor>(z), base);
  }
  for (int i = 0; i < imu_count_; ++i) {
    detail::ImuChannel& c = ch_[static_cast<std::size_t>(i)];
    if (base.contains(i) && c.present) c.offset_age += c.dt;
  }
}

void FaultTolerantVoter::learn_offsets(Sensor s, ImuSet base) {
  const detail::SensorAutomaton& a = automata_[static_cast<std::size_t>(s)];
  const ImuSet m = a.state == MonitorState::kNormal ? base - a.faulty : ImuSet{};
  // A break: the automaton left Normal, or the IMU left the compared set. A set whose
  // readings are not all new (a slower sensor between its samples) is none.
  for (int i = 0; i < imu_count_; ++i)
    if (!m.contains(i)) ch_[static_cast<std::size_t>(i)].track(s).learned_t_ns = -1;
  int n = 0;
  Vec3 mean = Vec3::Zero();
  bool complete = true;
  for (int i = 0; i < imu_count_; ++i) {
    if (!m.contains(i)) continue;
    const detail::ImuChannel& c = ch_[static_cast<std::size_t>(i)];
    Vec3 reading;
    // The magnetometer's offsets learn only from sets where every one is new.
    if (has_new_sample(s, i) && detail::comparable_reading(c, s, reading))
      mean += reading;
    else
      complete = false;
    ++n;
  }
  if (n < 2 || !complete) return;
  mean /= n;
  for (int i = 0; i < imu_count_; ++i) {
    if (!m.contains(i)) continue;
    detail::ImuChannel& c = ch_[static_cast<std::size_t>(i)];
    detail::SensorTrack& k = c.track(s);
    const double dt =
        k.learned_t_ns >= 0
            ? std::clamp(ns_to_seconds(c.frame.sample.t_ns - k.learned_t_ns), 0.0, 1.0)
            : c.dt;
    k.learned_t_ns = c.frame.sample.t_ns;
    const double g =
        std::min(1.0, dt / std::min(config_.offset_time_constant, std::max(c.offset_age + dt, dt)));
    Vec3 reading = Vec3::Zero();
    detail::comparable_reading(c, s, reading);  // every one has it: `complete` above
    // The magnetometer may start later than the offsets' learning: its operating
    // point starts at its first reading, not at zero.
    if (s == Sensor::kMag && k.op.isZero()) k.op = reading;
    k.offset += g * ((reading - mean) - k.offset);
    k.op += g * (reading - k.op);
  }
}

// When a vehicle that stood still starts to move, its motors have started: their
// currents add each unit's own field (a few µT at hover, ∝ thrust^1.5) and the rotors'
// vibration, so the static differences learned at rest no longer hold. They are learned
// afresh (a running mean again) rather than waited out with offset_time_constant, in
// which the step would cross the magnetometer's alert threshold.
// The vehicle moves when its IMUs say so together: more than half of the streaming ones
// (both of two). One IMU that leaves rest on its own is a fault, not a take-off, and a
// set without some streaming IMU's sample keeps the last verdict. Before this rule a set
// without IMU 3's sample (the others' said "still") followed by one with it (its 0.4 g
// accelerometer bias said "moving") restarted the offsets: the bias went into IMU 3's
// offset in one step and was never isolated (the daemon e2e test, once in ~10 TSan runs).
void FaultTolerantVoter::restart_offsets_on_motion() {
  const ImuSet usable = usable_imus();
  ImuSet streaming;  // filters running on links that are up, sample or not
  for (int i = 0; i < imu_count_; ++i)
    if (ch_[static_cast<std::size_t>(i)].usable) streaming.insert(i);
  streaming &= link_healthy_imus();
  if (usable.empty() || usable != streaming) return;
  int moving = 0;
  for (int i = 0; i < imu_count_; ++i)
    if (usable.contains(i) && !ch_[static_cast<std::size_t>(i)].frame.estimate.at_rest) ++moving;
  if (moving == 0) {
    at_rest_ = true;
  } else if (at_rest_ && 2 * moving > usable.size()) {
    for (int i = 0; i < imu_count_; ++i) ch_[static_cast<std::size_t>(i)].offset_age = 0.0;
    at_rest_ = false;
  }
}

double FaultTolerantVoter::departure(Sensor s, int i) const {
  const detail::ImuChannel& c = ch_[static_cast<std::size_t>(i)];
  Vec3 z;
  if (detail::comparable_reading(c, s, z)) return (z - c.track(s).op).norm();
  return 0.0;
}

// In this set: a held frame of a slower stream (ImuChannel::current) is compared, but
// brings nothing new to learn from or to recompute a disagreement with.
bool FaultTolerantVoter::has_new_sample(Sensor s, int i) const {
  const detail::ImuChannel& c = ch_[static_cast<std::size_t>(i)];
  return c.present && (s != Sensor::kMag || c.frame.sample.mag_valid);
}

double FaultTolerantVoter::relative_threshold(Sensor s) const {
  return s == Sensor::kLink ? 0.0 : detail::sensor_config(config_, s).relative_threshold;
}

// The pairwise differences of `s` (eqs. 24-29) and their low-pass, for every pair of
// usable IMUs (a recovering one included: its re-admission is judged on them too).
// The magnetometer's only when both IMUs have a new sample.
void FaultTolerantVoter::update_pairs(Sensor s, ImuSet usable) {
  detail::SensorAutomaton& a = automata_[static_cast<std::size_t>(s)];
  const double tau = config_.spread.slow_time_constant;
  for (int i = 0; i < imu_count_; ++i) {
    for (int j = i + 1; j < imu_count_; ++j) {
      if (!usable.contains(i) || !usable.contains(j)) continue;
      if (!has_new_sample(s, i) || !has_new_sample(s, j)) continue;
      detail::PairState& p = a.pairs[static_cast<std::size_t>(detail::pair_index(i, j))];
      p.difference = sensor_reading(s, i) - sensor_reading(s, j);
      p.dt = p.last_ns < 0 ? 0.0 : std::clamp(ns_to_seconds(t_ns_ - p.last_ns), 0.0, 1.0);
      p.low_passed = p.last_ns < 0
                         ? p.difference
                         : Vec3(p.low_passed + lp_gain(p.dt, tau) * (p.difference - p.low_passed));
      p.last_ns = t_ns_;
    }
  }
}

// The healthy spread of each compared pair is learned at start-up and while the
// automaton is Normal and that pair within its alert threshold: never from a
// difference that is being judged as a fault.
void FaultTolerantVoter::learn_pair_spreads(Sensor s, ImuSet active) {
  detail::SensorAutomaton& a = automata_[static_cast<std::size_t>(s)];
  const SensorFdirConfig& cfg = detail::sensor_config(config_, s);
  const bool startup = in_startup();
  if (!startup && a.state != MonitorState::kNormal) return;
  for (int i = 0; i < imu_count_; ++i) {
    for (int j = i + 1; j < imu_count_; ++j) {
      if (!active.contains(i) || !active.contains(j)) continue;
      detail::PairState& p = a.pairs[static_cast<std::size_t>(detail::pair_index(i, j))];
      if (p.last_ns != t_ns_) continue;  // no new difference in this step
      if (!startup && pair_disagreement(s, i, j) > cfg.alert_threshold) continue;
      const double clamp = startup ? 0.0 : kSpreadClamp;
      p.raw.learn(p.difference, p.dt, config_.spread.time_constant, clamp);
      p.slow.learn(p.low_passed, p.dt, config_.spread.time_constant, clamp);
    }
  }
}

// The isolation residuals' healthy spread, at both time scales, while automaton `s`
// agrees (the same moments its baselines follow): each IMU's residual against the mean
// of the others', so that the motion all of them share stays out. Its variance holds the
// others' noise too: scaled by 1/√(1 + 1/(n−1)) to one unit's share (equal noise).
void FaultTolerantVoter::learn_residual_spreads(Sensor s, ImuSet imus) {
  const int n = imus.size();
  if (n < 2) return;
  bool fresh = true;
  for (int i = 0; i < imu_count_; ++i) {
    if (!imus.contains(i)) continue;
    const detail::ImuChannel& c = ch_[static_cast<std::size_t>(i)];
    fresh = fresh && c.present && c.res_valid;
    if (s != Sensor::kAccel)
      fresh = fresh && c.frame.sample.mag_valid && c.mag_res_valid && c.gyro_pred_valid;
  }
  if (!fresh) return;
  const double share = 1.0 / std::sqrt(1.0 + 1.0 / (n - 1));
  const auto z = static_cast<std::size_t>(s);
  for (int p = 0; p < detail::kPaths; ++p) {
    Vec3 sum = Vec3::Zero();
    for (int i = 0; i < imu_count_; ++i)
      if (imus.contains(i))
        sum += residual_of(ch_[static_cast<std::size_t>(i)].res[static_cast<std::size_t>(p)], s);
    for (int i = 0; i < imu_count_; ++i) {
      if (!imus.contains(i)) continue;
      detail::ImuChannel& c = ch_[static_cast<std::size_t>(i)];
      detail::ResidualPath& r = c.res[static_cast<std::size_t>(p)];
      const Vec3 own = residual_of(r, s);
      const Vec3 apart = own - (sum - own) / (n - 1);
      r.apart_lag[z] += lp_gain(c.dt, config_.undecidable_retry) * (apart - r.apart_lag[z]);
      r.spread[z].learn(share * (apart - r.apart_lag[z]), c.dt, config_.spread.time_constant,
                        in_startup() ? 0.0 : kSpreadClamp);
    }
  }
}

// Per-axis weights of IMU i's isolation residual of `s` (healthy_spread.hpp): an axis
// counts against the isolation thresholds only beyond spread.factor of its own healthy σ.
Vec3 FaultTolerantVoter::isolation_weights(Sensor s, int i, int path) const {
  if (config_.spread.factor <= 0.0) return Vec3::Ones();
  const detail::ResidualPath& r =
      ch_[static_cast<std::size_t>(i)].res[static_cast<std::size_t>(path)];
  return detail::spread_weights(r.spread[static_cast<std::size_t>(s)],
                                detail::sensor_config(config_, s).fault_threshold,
                                config_.spread.factor);
}

// The healthy level of the velocity witness (velocity_witness.hpp): each probe's
// velocity, learned while the gyros agree, as the other spreads are.
void FaultTolerantVoter::learn_witness_spreads(ImuSet imus) {
  for (int i = 0; i < imu_count_; ++i) {
    detail::ImuChannel& c = ch_[static_cast<std::size_t>(i)];
    if (!imus.contains(i) || !c.present || !c.probe.started()) continue;
    c.probe_spread[static_cast<std::size_t>(witness_age_bin(c.probe.age))].learn(
        c.probe.velocity, c.dt, config_.spread.time_constant, in_startup() ? 0.0 : kSpreadClamp);
  }
}

int FaultTolerantVoter::witness_age_bin(double age) const {
  const int bin = static_cast<int>(age / witness_window() * detail::kWitnessAges);
  return std::clamp(bin, 0, detail::kWitnessAges - 1);
}

// The longest a velocity witness runs: an Alert of undecidable_after, then one retry.
double FaultTolerantVoter::witness_window() const {
  return config_.undecidable_after + config_.undecidable_retry;
}

double FaultTolerantVoter::pair_disagreement(Sensor s, int i, int j) const {
  const Vec3 diff = sensor_reading(s, i) - sensor_reading(s, j);
  double d = diff.norm();
  const double factor = config_.spread.factor;
  if (factor > 0.0) {
    // Each axis weighed by its learned healthy spread (healthy_spread.hpp). Where the
    // spread weighs the raw difference down (a vibrating pair), its low-pass is judged
    // too, weighed by its own spread, and the larger counts; a quiet pair is judged on
    // the raw difference alone, as configured, without the low-pass's lag.
    const detail::PairState& p = automata_[static_cast<std::size_t>(s)]
                                     .pairs[static_cast<std::size_t>(detail::pair_index(i, j))];
    const double floor = detail::sensor_config(config_, s).alert_threshold;
    const Vec3 w = detail::spread_weights(p.raw, floor, factor);
    d = diff.cwiseProduct(w).norm();
    if (p.last_ns >= 0 && w.minCoeff() < 1.0)
      d = std::max(d,
                   p.low_passed.cwiseProduct(detail::spread_weights(p.slow, floor, factor)).norm());
  }
  const double rel = relative_threshold(s);
  if (rel <= 0.0) return d;
  // The smaller departure: a faulty reading (a bias, a drift) cannot widen the
  // tolerance it is judged by, and a zeroed one narrows it.
  return std::max(0.0, d - rel * std::min(departure(s, i), departure(s, j)));
}

// Eq. 26 for the gyro: Ĝ_i = G̃_i + b̂_0i (the paper's sign; here measured = true + b).
// Only the difference b̂_01 − b̂_02 matters to the comparison, and it is estimated here
// from the gyros themselves (their learned mean difference, the gyro's offset) rather
// than from the filters, whose bias takes ~10 s to converge after start-up.
Vec3 FaultTolerantVoter::sensor_reading(Sensor s, int i) const {
  const detail::ImuChannel& c = ch_[static_cast<std::size_t>(i)];
  Vec3 z;
  if (!detail::comparable_reading(c, s, z)) return Vec3::Zero();
  return z - c.track(s).offset;
}

}  // namespace ftimu
