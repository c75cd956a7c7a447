// What the voter publishes, and how a change of source stays bumpless.
//
// Normal: the mean of the healthy filters' attitudes, each first mapped by its
// learned rotation to the blend (align_i = q_i⁻¹ ⊗ q_mean, averaged over time while
// every IMU is healthy). The mapping is what makes a later switch to one IMU land
// where the blend would have been: two healthy filters differ by a slowly varying
// rotation (mounting, hard iron in the heading), and the output keeps that frame.
// Alert and Undecidable: the blend less every IMU whose isolation statistic is
// clearly the larger once the statistics separate (the likely healthy ones stay),
// else the blend: nothing is known yet, and the mean halves the error of either choice.
// Fault on i: IMU j ≠ i only (paper section IV).
// Any change of weights, or a restart of a weighted filter, makes the output carry
// the offset target⁻¹ ⊗ published, which then decays with blend_time_constant, so
// the published attitude has no step; an offset beyond max_step is not carried
// (a wrong attitude for long) but stepped, and the step is published as PX4 does
// (reset_counter, delta_q_reset with q_new = delta ⊗ q_old). So is the first output
// after nothing was healthy for link.timeout (the held attitude is stale).
#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>

#include "ftimu/core/fdir/voter.hpp"

namespace ftimu {

Quat detail::weighted_mean(const std::array<Quat, kMaxImus>& q,
                           const std::array<double, kMaxImus>& w, int n) {
  Eigen::Vector4d acc = Eigen::Vector4d::Zero();
  Eigen::Vector4d ref = Eigen::Vector4d::Zero();
  bool have_ref = false;
  for (int i = 0; i < n; ++i) {
    const double wi = w[static_cast<std::size_t>(i)];
    if (wi <= 0.0) continue;
    Eigen::Vector4d v = q[static_cast<std::size_t>(i)].coeffs();
    if (!have_ref) ref = v, have_ref = true;
    if (v.dot(ref) < 0.0) v = -v;  // q and −q are one rotation: average on one side
    acc += wi * v;
  }
  Quat m;
  m.coeffs() = acc.normalized();
  return m;
}

namespace {}  // namespace

void FaultTolerantVoter::learn_alignment() {
  const ImuSet u = usable_imus();
  const ImuSet h = healthy_imus() & u;
  if (h.size() < 2 || h != u) return;
  // Only from sets where every one has a new frame: attitudes of one instant.
  for (int i = 0; i < imu_count_; ++i)
    if (h.contains(i) && !ch_[static_cast<std::size_t>(i)].present) return;
  for (const auto& a : automata_)
    if (a.state != MonitorState::kNormal) return;
  // Nor while a filter waits to rejoin (voter_rejoin.cpp): its error would be learned as
  // its mounting and move every alignment, the output's too. A filter re-admitted 0.1 rad
  // off moved the output, IMU 1's filter alone, 0.06 rad from the truth while that filter
  // was 0.01 rad from it, and then passed the aligned rejoin test 0.15 rad off.
  for (int i = 0; i < imu_count_; ++i)
    if (h.contains(i) && ch_[static_cast<std::size_t>(i)].rejoining) return;
  std::array<Quat, kMaxImus> q;
  q.fill(Quat::Identity());
  std::array<double, kMaxImus> w{};
  for (int i = 0; i < imu_count_; ++i) {
    q[static_cast<std::size_t>(i)] = ch_[static_cast<std::size_t>(i)].frame.estimate.q;
    w[static_cast<std::size_t>(i)] = h.contains(i) ? 1.0 : 0.0;
  }
  const Quat mean = detail::weighted_mean(q, w, imu_count_);
  for (int i = 0; i < imu_count_; ++i) {
    if (!h.contains(i)) continue;
    detail::ImuChannel& c = ch_[static_cast<std::size_t>(i)];
    const Quat target = (c.frame.estimate.q.conjugate() * mean).normalized();
    if (!c.align_valid) {
      c.align = target;
      c.align_valid = true;
    } else {
      const double g = c.dt / (config_.output.alignment_time_constant + c.dt);
      c.align = slerp(c.align, target, g).normalized();
    }
  }
}

// Suspects of an automaton in Alert or Undecidable, or with an IMU isolated and the
// others still apart: the IMUs whose isolation statistic is clearly the larger (beyond
// δ_Z4, more than twice the smallest); the ones left are the likely healthy ones. With
// two IMUs that leaves the one with the smaller statistic; with three it drops one
// faulty IMU from the blend, or two at once (a double fault the test cannot yet decide
// leaves the one consistent IMU in charge instead of a blend that carries two thirds of
// the drift). The suspects hold while the statistics do not separate again: the
// Undecidable restart starts every statistic from zero, and a blend that took the
// drifting filters back in stepped the output by 1 rad (a double gyro drift, benchmark
// seed 5008, the faster drift past δ_Z4 first).
void FaultTolerantVoter::update_suspects(Sensor s) {
  detail::SensorAutomaton& a = automata_[static_cast<std::size_t>(s)];
  const ImuSet active = usable_imus() - a.faulty;
  update_statistic_suspects(s, active);
  if (s == Sensor::kGyro) {
    a.stepped = stepped_gyros(active);
    update_outvoted_gyros(active);
  }
}

// A gyro without a magnetometer that the two others outvote (outvoted: beyond δ_G1 from
// each, they within δ_G2) is left out of the output at once and stays out while the
// automaton is undecided (a vibrating pair's vote comes and goes sample by sample), until
// the velocity witness finds both others worse by the δ_G3 − δ_G4 band. The verdict
// waits for that witness (vouched): at the onset a single fault and two gyros failing
// alike look the same, and a vote that convicted at once isolated the healthy third of a
// simultaneous double fault in 40 of 72 runs of a real flight. The output needs no
// verdict: the likely faulty one is out of it meanwhile.
void FaultTolerantVoter::update_outvoted_gyros(ImuSet active) {
  detail::SensorAutomaton& a = automata_[static_cast<std::size_t>(Sensor::kGyro)];
  if (a.state != MonitorState::kAlert && a.state != MonitorState::kUndecidable) {
    a.outvoted = {};
    return;
  }
  const double band = config_.gyro.fault_threshold - config_.gyro.recover_threshold;
  a.outvoted &= active;
  for (int i = 0; i < imu_count_; ++i) {
    if (!active.contains(i) || ch_[static_cast<std::size_t>(i)].gyro_pred_valid) continue;
    if (outvoted(Sensor::kGyro, active, i)) a.outvoted.insert(i);
    bool others_worse = true;
    for (int j = 0; j < imu_count_; ++j)
      if (j != i && active.contains(j))
        others_worse = others_worse && a.statistic[static_cast<std::size_t>(j)] >
                                           a.statistic[static_cast<std::size_t>(i)] + band;
    if (others_worse) a.outvoted.erase(i);
  }
}

// An IMU whose gyro took a step no vehicle makes (SampleGate::took_step: beyond
// max_angular_accel, and it stayed) while another's did not is left out of the output
// at once, until the gyros agree again or the automaton has decided: direct evidence,
// from a physical bound, that needs no alert window. Without it a 0.1 s burst of
// +30 rad/s on one gyro went into the blend for the 20 ms of the alert window, and the
// published attitude was 13° off (test_ingress_burst.cpp). Steps on every IMU at once
// (a hard landing) say nothing about which one is wrong.
ImuSet FaultTolerantVoter::stepped_gyros(ImuSet active) {
  const detail::SensorAutomaton& a = automata_[static_cast<std::size_t>(Sensor::kGyro)];
  const bool agreeing = a.disagreement <= config_.gyro.clear_threshold;
  ImuSet stepped;
  for (int i = 0; i < imu_count_; ++i) {
    detail::ImuChannel& c = ch_[static_cast<std::size_t>(i)];
    if (!active.contains(i) || (agreeing && !c.frame.gyro_step)) c.gyro_stepped = false;
    if (c.gyro_stepped) stepped.insert(i);
  }
  return stepped == active ? ImuSet{} : stepped;
}

void FaultTolerantVoter::update_statistic_suspects(Sensor s, ImuSet active) {
  detail::SensorAutomaton& a = automata_[static_cast<std::size_t>(s)];
  const SensorFdirConfig& cfg = detail::sensor_config(config_, s);
  a.suspects &= active;
  // Normal, or an IMU isolated and the rest agreeing: nobody is suspected. With an IMU
  // isolated and the rest still apart (the second of a double fault), the suspects stay.
  const bool undecided = a.state == MonitorState::kAlert || a.state == MonitorState::kUndecidable;
  if (a.state == MonitorState::kNormal || active.size() < 2 ||
      (!undecided && a.disagreement <= cfg.clear_threshold)) {
    a.suspects = {};
    return;
  }
  double lo = std::numeric_limits<double>::infinity();
  for (int i = 0; i < imu_count_; ++i)
    if (active.contains(i)) lo = std::min(lo, a.statistic[static_cast<std::size_t>(i)]);
  ImuSet now;
  for (int i = 0; i < imu_count_; ++i) {
    const double si = a.statistic[static_cast<std::size_t>(i)];
    if (active.contains(i) && si > cfg.recover_threshold && lo < 0.5 * si) now.insert(i);
  }
  if (now.empty()) return;
  // A suspect leaves only as the smallest statistic of a separation (below half of
  // another's): one drifting IMU past the bound before the other after a restart must
  // not take the other back in.
  a.suspects |= now;
  for (int i = 0; i < imu_count_; ++i)
    if (active.contains(i) && a.statistic[static_cast<std::size_t>(i)] == lo) a.suspects.erase(i);
}

// The IMUs the output is made of: the healthy ones with a usable frame now.
// A missed sample is a link Alert, not a lost IMU (docs/FDIR.md): a set without
// any healthy IMU's frame (the pairer refused a late one after a host stall) goes
// on from the last estimate of each healthy IMU whose filter is still usable, its
// last frame younger than link.timeout (update_channel), instead of "no valid
// output" between two good sets. With a healthy IMU in the set the missing one is
// left out, as always.
ImuSet FaultTolerantVoter::output_set(ImuSet healthy) const {
  ImuSet h = healthy & usable_imus();
  if (h.empty()) {
    for (int i = 0; i < imu_count_; ++i) {
      const detail::ImuChannel& c = ch_[static_cast<std::size_t>(i)];
      if (!c.present && c.usable) h.insert(i);
    }
    h &= healthy;
  }
  return h;
}

// Weight 1 per IMU of `h`, every automaton's suspects left out (update_suspects; none
// in triplex and single, which have no isolation statistic). Automata that suspect
// different IMUs so that none is left: the blend.
std::array<double, kMaxImus> FaultTolerantVoter::output_weights(ImuSet h) const {
  ImuSet keep = h;
  if (h.size() >= 2) {
    for (const auto& a : automata_) keep -= a.suspects | a.stepped | a.outvoted;
    if (keep.empty()) keep = h;
  }
  std::array<double, kMaxImus> w{};
  for (int i = 0; i < imu_count_; ++i)
    w[static_cast<std::size_t>(i)] = keep.contains(i) ? 1.0 : 0.0;
  return w;
}

// The automata as the datagram reports them: A, G, M as they are; the link automata
// as one, the worst of them (a lost link before one in Alert before Normal), the
// lost links its faulty set.
void FaultTolerantVoter::report_states() {
  VotedAttitude& o = out_;
  for (int z = 0; z < 3; ++z) {
    const detail::SensorAutomaton& a = automata_[static_cast<std::size_t>(z)];
    o.automata[static_cast<std::size_t>(z)] = {a.state, a.faulty};
  }
  AutomatonReport link;
  for (int i = 0; i < imu_count_; ++i) {
    const MonitorState st = links_[static_cast<std::size_t>(i)].state;
    if (st == MonitorState::kFault) link.faulty.insert(i);
    if (st == MonitorState::kAlert && link.state == MonitorState::kNormal) link.state = st;
  }
  if (!link.faulty.empty()) link.state = MonitorState::kFault;
  o.automata[3] = link;
  o.faulty = ImuSet::first(imu_count_) - healthy_imus();
}

// The published attitude follows `target` without a step when the weights `w` change
// (published = target ⊗ offset, the offset decaying to identity), or steps and counts
// the step (PX4's quat_reset_counter) where a blend would hide a real jump.
Quat FaultTolerantVoter::bumpless(const Quat& target, const std::array<double, kMaxImus>& w,
                                  bool restarted) {
  detail::OutputState& s = out_state_;
  const double dt = s.last_t_ns >= 0 ? std::max(0.0, ns_to_seconds(t_ns_ - s.last_t_ns)) : 0.0;
  s.last_t_ns = t_ns_;
  // Nothing healthy for link.timeout (what makes a link lost): the held attitude is
  // stale, and the offset from it is whatever the vehicle and the filters did in the
  // meantime, not the difference of two current sources that a bumpless switch
  // blends. Carried, it would also vanish at once in the decay over that long dt:
  // both IMUs lost for 2 s and re-initialised stepped the output 3.84° uncounted.
  // Stepped and counted instead, so a client sees the jump and its delta.
  const bool stale = s.valid && t_ns_ - s.last_valid_ns >= seconds_to_ns(config_.link.timeout);
  s.last_valid_ns = t_ns_;
  if (!s.valid) {
    s.valid = true;
    s.offset = Quat::Identity();
    s.published = target;
  } else {
    bool changed = restarted || stale;
    for (int i = 0; i < imu_count_; ++i)
      changed = changed || w[static_cast<std::size_t>(i)] != s.weight[static_cast<std::size_t>(i)];
    if (changed) {
      const Quat offset = (target.conjugate() * s.published).normalized();
      if (stale || angle_between(offset, Quat::Identity()) > config_.output.max_step) {
        const Quat before = s.published;
        s.offset = Quat::Identity();
        out_.delta_q_reset = (target * before.conjugate()).normalized();
        ++out_.reset_counter;
      } else {
        s.offset = offset;
      }
    }
    // Exactly identity (no switch pending, the usual case) stays identity: skip the decay.
    if (s.offset.coeffs() != Quat::Identity().coeffs()) {
      const double k = std::exp(-dt / config_.output.blend_time_constant);
      s.offset = quat_exp(quat_log(s.offset) * k);
    }
    s.published = (target * s.offset).normalized();
  }
  s.weight = w;
  return s.published;
}

void FaultTolerantVoter::publish() {
  const ImuSet healthy = filter_healthy_imus();  // voter_feeds.cpp
  const ImuSet candidates = output_set(healthy);
  const ImuSet h = rejoined(healthy, candidates);  // voter_rejoin.cpp
  const int nh = h.size();
  const std::array<double, kMaxImus> w = output_weights(h);
  VotedAttitude& o = out_;
  o.t_ns = t_ns_;
  report_states();
  bool undecidable = false;
  for (const auto& a : automata_)
    undecidable = undecidable || a.state == MonitorState::kUndecidable;
  if (nh == 0) {
    // Nothing healthy: hold the last output, flagged, never a silent guess.
    if (o.status != OutputStatus::kNoValidOutput) o.no_output_since_ns = t_ns_;
    o.status = OutputStatus::kNoValidOutput;
    o.source = OutputSource::kNone;
    out_state_.weight = {};
    out_state_.last_t_ns = t_ns_;
    update_heading_aided(out_state_.weight);
    return;
  }
  o.no_output_since_ns = -1;
  // Degraded (docs/PROTOCOL.md: "a fault is isolated or suspected, output still
  // valid"): any automaton Undecidable, any IMU isolated (redundancy reduced, in
  // every mode: one of two in duplex, one of three in triplex), one IMU left, or a
  // healthy IMU left out of the output as an automaton's suspect (Alert) or while its
  // filter, come back, does not agree yet: the output then rests on fewer IMUs than the
  // controller was told. And while the output is `aligning` (update_aligning): its tilt
  // is not shown right yet, so never ok.
  o.suspected = candidates - h;
  o.rejoining = o.suspected;
  for (int i = 0; i < imu_count_; ++i)
    if (h.contains(i) && w[static_cast<std::size_t>(i)] <= 0.0) o.suspected.insert(i);
  o.status = undecidable || !o.faulty.empty() || (imu_count_ > 1 && nh == 1) ||
                     !o.suspected.empty() || o.aligning
                 ? OutputStatus::kDegraded
                 : OutputStatus::kOk;

  std::array<Quat, kMaxImus> q;
  q.fill(Quat::Identity());
  Vec3 rate = Vec3::Zero(), force = Vec3::Zero();
  double wsum = 0.0;
  int nw = 0, only = -1;
  bool restarted = false;
  for (int i = 0; i < imu_count_; ++i) {
    const detail::ImuChannel& c = ch_[static_cast<std::size_t>(i)];
    q[static_cast<std::size_t>(i)] = (c.frame.estimate.q * c.align).normalized();
    const double wi = w[static_cast<std::size_t>(i)];
    if (wi <= 0.0) continue;
    rate += wi * c.frame.estimate.rate;
    force += wi * c.frame.sample.accel;
    wsum += wi;
    ++nw;
    only = i;
    restarted = restarted || c.filter_reset_now;
  }
  update_heading_aided(w);
  o.q = canonical(bumpless(detail::weighted_mean(q, w, imu_count_), w, restarted));
  o.euler = euler_zyx(o.q);
  o.rate = rate / wsum;
  o.specific_force = force / wsum;
  o.source = nw == 1 ? static_cast<OutputSource>(only + 1) : OutputSource::kBlend;
}

bool FaultTolerantVoter::alignment(int imu, Quat& align) const {
  const detail::ImuChannel& c = ch_[static_cast<std::size_t>(imu)];
  if (!c.align_valid) return false;
  align = c.align;
  return true;
}

void FaultTolerantVoter::restore_alignment(int imu, const Quat& align) {
  detail::ImuChannel& c = ch_[static_cast<std::size_t>(imu)];
  c.align = align.normalized();
  c.align_valid = true;
}

}  // namespace ftimu
