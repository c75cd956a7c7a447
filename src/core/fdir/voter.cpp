// FaultTolerantVoter: one step per time-aligned set of frames. The order inside a
// step: per-IMU quantities, link automata, the automata A, G, M (duplex,
// triplex-ukf or hardware triplex), learned offsets and bias references, output.
#include "ftimu/core/fdir/voter.hpp"

#include <algorithm>
#include <bit>
#include <cmath>

namespace ftimu {

FaultTolerantVoter::FaultTolerantVoter(int imu_count, VoteMode mode, const FdirConfig& config)
    : imu_count_(std::clamp(imu_count, 1, kMaxImus)), mode_(mode), config_(config) {
  if (imu_count_ == 1) mode_ = VoteMode::kSingle;
}

void FaultTolerantVoter::set_config(const FdirConfig& config) {
  config_ = config;
}

std::span<const MonitorEvent> FaultTolerantVoter::events() const {
  return {events_.data(), static_cast<std::size_t>(event_count_)};
}

void FaultTolerantVoter::emit(Sensor s, MonitorState from, MonitorState to, int imu, ImuSet faulty,
                              int unit) {
  if (event_count_ >= detail::kMaxEventsPerStep) {
    ++events_dropped_;
    return;
  }
  MonitorEvent& e = events_[static_cast<std::size_t>(event_count_++)];
  e = MonitorEvent{};
  e.t_ns = t_ns_;
  e.sensor = s;
  e.from = from;
  e.to = to;
  e.imu = static_cast<std::uint8_t>(imu);
  e.unit = static_cast<std::uint8_t>(unit);
  e.faulty = faulty;
}

void FaultTolerantVoter::emit(Sensor s, const detail::Decision& d, EventCause cause) {
  for (int k = 0; k < d.count; ++k) {
    const detail::Decision::Transition& x = d.transitions[static_cast<std::size_t>(k)];
    const int before = event_count_;
    emit(s, x.from, x.to, x.imu, x.faulty);
    if (event_count_ > before) events_[static_cast<std::size_t>(before)].cause = cause;
  }
}

ImuSet FaultTolerantVoter::usable_imus() const {
  ImuSet m;
  for (int i = 0; i < imu_count_; ++i) {
    const detail::ImuChannel& c = ch_[static_cast<std::size_t>(i)];
    if (c.current && c.usable) m.insert(i);
  }
  return m;
}

// Link Normal or Alert (not stalled, not lossy).
ImuSet FaultTolerantVoter::link_healthy_imus() const {
  ImuSet m;
  for (int i = 0; i < imu_count_; ++i) {
    const MonitorState st = links_[static_cast<std::size_t>(i)].state;
    if (st == MonitorState::kNormal || st == MonitorState::kAlert) m.insert(i);
  }
  return m;
}

// Not isolated by any automaton, link included.
ImuSet FaultTolerantVoter::healthy_imus() const {
  ImuSet faulty;
  for (const auto& a : automata_) faulty |= a.faulty;
  return link_healthy_imus() - faulty;
}

// A recovered IMU rejoins only when its filter's tilt (the direction of gravity in
// the body frame) is back within readmit_attitude of the healthy ones: a filter that
// ran on faulty data, or restarted after a lost link, needs time to reconverge and
// must not pull the output. Heading is not compared: two healthy filters may differ
// by tenths of a radian in heading (hard iron, motor field), and a restarted filter
// has lost its learned alignment; the bumpless offset absorbs that difference.
bool FaultTolerantVoter::readmittable(int i) const {
  const detail::ImuChannel& ci = ch_[static_cast<std::size_t>(i)];
  if (!ci.present || !ci.usable) return false;
  return agrees_with(i, healthy_imus() & usable_imus(), config_.output.readmit_attitude, false);
}

// Each link is judged against its own rate: the pairer counts the samples an IMU
// missed by its own period (AlignedFrames::missed), so a 200 Hz IMU beside a 250 Hz
// one, absent from one set in five, misses nothing. The share of missed samples is a
// time average over link.window, updated where the IMU has a frame or a miss.
void FaultTolerantVoter::update_links(const AlignedFrames& frames) {
  const LinkFdirConfig& L = config_.link;
  for (int i = 0; i < imu_count_; ++i) {
    detail::LinkAutomaton& k = links_[static_cast<std::size_t>(i)];
    const bool present = frames.frame[static_cast<std::size_t>(i)] != nullptr;
    const int missed = frames.missed[static_cast<std::size_t>(i)];
    if (k.last_seen_ns < 0) k.last_seen_ns = t_ns_;  // the timeout runs from the first set
    if (present) k.last_seen_ns = t_ns_;
    if (present || missed > 0) {
      const double span = k.avg_t_ns >= 0 ? std::max(0.0, ns_to_seconds(t_ns_ - k.avg_t_ns)) : 0.0;
      const double share = missed / (missed + (present ? 1.0 : 0.0));
      k.missed_avg += span / (L.window + span) * (share - k.missed_avg);
      k.avg_t_ns = t_ns_;
    }
    const bool timed_out = t_ns_ - k.last_seen_ns >= seconds_to_ns(L.timeout);
    const bool lossy = k.missed_avg > L.missed_fraction;
    const MonitorState from = k.state;
    MonitorState to = from;
    switch (from) {
      case MonitorState::kNormal:
        if (missed > 0) to = MonitorState::kAlert;
        break;
      case MonitorState::kAlert:
        if (timed_out || lossy)
          to = MonitorState::kFault;
        else if (present && k.missed_avg < 0.5 * L.missed_fraction)
          to = MonitorState::kNormal;
        break;
      default: {
        // A stalled or lossy link (and the filter it restarted) is re-admitted after
        // a probation of continuous samples (a lossy link breaks it at every miss, so
        // the average need not decay first) and once its tilt agrees again.
        const bool ok = present && readmittable(i);
        // Alone: no other healthy IMU has a sample in this set (their links are
        // down or late, or an automaton isolates them). Then a streaming IMU with
        // an initialised filter is better than no output at all, and is taken at
        // once (the status stays degraded while the others are out): a probation
        // is there to prefer proven IMUs, not to leave the controller without
        // attitude. Found by the unplug tests: IMU 2 unplugged while IMU 1 was
        // still on probation gave "no valid output" until IMU 1's probation ended.
        const ImuSet others = (healthy_imus() & usable_imus()) - ImuSet::of(i);
        const bool alone = others.empty() && present && ch_[static_cast<std::size_t>(i)].usable;
        if (alone || k.recover.update(ok, t_ns_, L.probation)) {
          to = MonitorState::kNormal;
          k.recover.reset();
          k.missed_avg = 0.0;
        }
        break;
      }
    }
    if (to != from) {
      k.state = to;
      const bool fault = to == MonitorState::kFault;
      emit(Sensor::kLink, from, to, fault ? i + 1 : 0, fault ? ImuSet::of(i) : ImuSet{}, i + 1);
    }
  }
}

// The body rate the lever-arm terms use: the mean of the gyros the gyro automaton has
// not isolated, of filters that run. A faulty gyro not yet isolated moves every IMU's
// terms alike, so it parts no pair of accelerometers by more than the lever arm between
// them times its error.
// Only from sets that are one instant of every IMU: with IMUs at different rates a set
// holds the fast IMU's frame alone or every IMU's, and a mean over the present ones
// stepped between them by half their difference (scale factors at a high rate) every
// few sets; the ω̇ of that step moved the lever-arm terms (200 Hz beside 1 kHz: 0.6 m/s²
// accelerometer alerts in the simulator's aggressive flights). A slower IMU between its
// samples is absent without a missed sample: then the terms hold. At one rate for all
// an absent IMU has missed one, and the mean of the others serves.
void FaultTolerantVoter::update_body_rate(const AlignedFrames& frames) {
  const ImuSet isolated = automata_[static_cast<std::size_t>(Sensor::kGyro)].faulty;
  Vec3 sum = Vec3::Zero();
  int n = 0;
  for (int i = 0; i < imu_count_; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const detail::ImuChannel& c = ch_[k];
    const ImuFrame* f = frames.frame[k];
    const bool between = detail::held(c, f, frames.missed[k]) && c.frame.estimate.initialized;
    if (between && !isolated.contains(i)) return lever_.hold();
    if (f == nullptr || !f->estimate.initialized || isolated.contains(i)) continue;
    sum += f->sample.gyro;
    ++n;
  }
  lever_.update_rate(n > 0 ? Vec3(sum / n) : sum, n > 0, t_ns_, config_.lever_arm);
}

// Every pair of `imus` within the clear threshold δ_Z2 of automaton `s`: the sets the
// learned models (lever arm, magnetometer scales) may learn from.
bool FaultTolerantVoter::pairs_agree(Sensor s, ImuSet imus) const {
  const double bound = detail::sensor_config(config_, s).clear_threshold;
  for (int i = 0; i < imu_count_; ++i)
    for (int j = i + 1; j < imu_count_; ++j)
      if (imus.contains(i) && imus.contains(j) && pair_disagreement(s, i, j) > bound) return false;
  return true;
}

// The positions are learned from the accelerometers the automaton compares, while it
// is Normal and every pair of them agrees within the clear threshold δ_A2: a fault
// that grows towards the alert threshold (a slow drift) is never learned as a lever
// arm. Before the second rule a drift of 0.2 g/s on two IMUs of three, learned for
// the 0.36 s before its alert, moved the healthy one's terms enough that the test in
// Undecidable isolated it (1 double fault of 450).
void FaultTolerantVoter::learn_lever_arms() {
  const detail::SensorAutomaton& a = automata_[static_cast<std::size_t>(Sensor::kAccel)];
  const ImuSet m = (usable_imus() & link_healthy_imus()) - a.faulty;
  for (int i = 0; i < imu_count_; ++i)
    if (!m.contains(i) || ch_[static_cast<std::size_t>(i)].filter_reset_now) lever_.forget(i);
  if (a.state != MonitorState::kNormal || !pairs_agree(Sensor::kAccel, m)) return;
  std::array<Vec3, kMaxImus> accel{};
  for (int i = 0; i < imu_count_; ++i)
    accel[static_cast<std::size_t>(i)] = ch_[static_cast<std::size_t>(i)].frame.sample.accel;
  lever_.learn(accel, m, config_.lever_arm);
}

// The lags are learned from the gyros the gyro automaton compares, while it is Normal and
// its disagreement is within δ_G2 (as the lever arms are from the accelerometers): a
// gyro fault growing towards the alert threshold is not learned as a clock. The
// automaton's own disagreement of this step, not pairs_agree again: that cost 0.1 µs a
// set. From the sets that are one instant of every IMU only, those the lever arm's
// motion terms follow (its dt is 0 between them).
void FaultTolerantVoter::learn_clock_lags() {
  if (!(config_.clock_lag.time_constant > 0.0)) return lag_.reset();
  const detail::SensorAutomaton& a = automata_[static_cast<std::size_t>(Sensor::kGyro)];
  const ImuSet m = (usable_imus() & link_healthy_imus()) - a.faulty;
  for (int i = 0; i < imu_count_; ++i)
    if (!m.contains(i) || ch_[static_cast<std::size_t>(i)].filter_reset_now) lag_.forget(i);
  if (a.state != MonitorState::kNormal || a.disagreement > config_.gyro.clear_threshold) return;
  std::array<Vec3, kMaxImus> gyro{};
  for (int i = 0; i < imu_count_; ++i)
    gyro[static_cast<std::size_t>(i)] = ch_[static_cast<std::size_t>(i)].frame.sample.gyro;
  lag_.learn(gyro, m, lever_.dt(), config_.clock_lag);
}

// The magnetometers' relative scales are learned while the magnetometer automaton is
// Normal and every pair agrees within δ_M2, from the IMUs with a new sample. The offset
// and operating point of each magnetometer move by the change of its compared reading,
// so the compared differences are continuous across every update.
void FaultTolerantVoter::learn_mag_scales() {
  const detail::SensorAutomaton& a = automata_[static_cast<std::size_t>(Sensor::kMag)];
  const ImuSet compared = (usable_imus() & link_healthy_imus()) - a.faulty;
  ImuSet m;  // compared, with a new sample
  for (int i = 0; i < imu_count_; ++i) {
    if (!compared.contains(i))
      mag_scale_.forget(i);
    else if (has_new_sample(Sensor::kMag, i) && ch_[static_cast<std::size_t>(i)].field_norm > 0.0)
      m.insert(i);
  }
  // Off (time_constant 0): compared over each filter's |M_E| (update_channel).
  if (m.size() < 2 || !(config_.mag_scale.time_constant > 0.0)) return;
  const double dt =
      mag_learned_ns_ < 0 ? 0.0 : std::clamp(ns_to_seconds(t_ns_ - mag_learned_ns_), 0.0, 1.0);
  mag_learned_ns_ = t_ns_;
  if (a.state != MonitorState::kNormal || !pairs_agree(Sensor::kMag, m)) return;
  std::array<Vec3, kMaxImus> raw{};
  std::array<double, kMaxImus> norm{};
  for (int i = 0; i < imu_count_; ++i) {
    const detail::ImuChannel& c = ch_[static_cast<std::size_t>(i)];
    if (!m.contains(i)) continue;
    raw[static_cast<std::size_t>(i)] = c.frame.sample.mag / c.field_norm;
    norm[static_cast<std::size_t>(i)] = c.field_norm;
  }
  std::array<double, kMaxImus> before{};
  for (int i = 0; i < imu_count_; ++i) before[static_cast<std::size_t>(i)] = mag_scale_.gain(i);
  mag_scale_.learn(raw, norm, m, dt, config_.mag_scale);
  for (int i = 0; i < imu_count_; ++i) {
    if (!m.contains(i)) continue;
    detail::ImuChannel& c = ch_[static_cast<std::size_t>(i)];
    c.mag = raw[static_cast<std::size_t>(i)] / mag_scale_.gain(i);
    Vec3& z = c.compared[static_cast<std::size_t>(Sensor::kMag)];
    const Vec3 was = z;
    if (c.lag_frames > 0) {
      c.history.scale_mag(before[static_cast<std::size_t>(i)] / mag_scale_.gain(i));
      c.history.at(Sensor::kMag, c.lag_frames, z);
    } else {
      z = c.mag;
    }
    detail::SensorTrack& k = c.track(Sensor::kMag);
    k.offset += z - was;
    k.op += z - was;
  }
}

// The velocity witness speaks only for a candidate without a magnetometer
// (add_velocity_witness): while every filter has one, its witnesses and probes are not
// run (about 4 % of a duplex step), and they start afresh when it is needed again.
void FaultTolerantVoter::update_witness_use() {
  bool needed = false;
  for (int i = 0; i < imu_count_; ++i)
    needed = needed || !ch_[static_cast<std::size_t>(i)].gyro_pred_valid;
  if (needed && !witness_running_)
    for (detail::ImuChannel& c : ch_) c.witness.stop(), c.probe.stop();
  witness_running_ = needed;
}

bool FaultTolerantVoter::in_startup() const {
  return started_ns_ < 0 || t_ns_ - started_ns_ < seconds_to_ns(config_.startup_time);
}

const VotedAttitude& FaultTolerantVoter::step(const AlignedFrames& frames) {
  event_count_ = 0;
  t_ns_ = frames.t_ns;
  update_body_rate(frames);
  update_witness_use();
  for (int i = 0; i < imu_count_; ++i)
    update_channel(i, frames.frame[static_cast<std::size_t>(i)],
                   frames.missed[static_cast<std::size_t>(i)], t_ns_);
  align_readings();
  if (started_ns_ < 0 && usable_imus().size() == imu_count_) started_ns_ = t_ns_;
  update_links(frames);
  if (mode_ != VoteMode::kSingle && mode_ != VoteMode::kTriplex) update_preflight();
  if (mode_ != VoteMode::kSingle) {
    for (Sensor s : {Sensor::kAccel, Sensor::kGyro, Sensor::kMag}) {
      if (mode_ == VoteMode::kTriplex) {
        step_triplex(s);
      } else {
        step_duplex_like(s);
        update_suspects(s);
      }
    }
    restart_offsets_on_motion();
    update_offsets();
    learn_lever_arms();
    learn_clock_lags();
    learn_mag_scales();
    update_biases();
    learn_alignment();
    plan_feeds();
  }
  publish();
  return out_;
}

}  // namespace ftimu
