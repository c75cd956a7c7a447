// The preflight consistency check in the monitor (preflight_check.hpp; issue 18, item 5):
// while the vehicle stands still, what a part reads beyond its type's tolerance is
// direct evidence against it, and the static difference it was learned away as during
// start-up shows again in the comparison.
#include <cassert>

#include "ftimu/core/fdir/fdir_automaton.hpp"
#include "ftimu/core/fdir/voter.hpp"

namespace ftimu {

using detail::at;

// At rest by the vehicle's verdict of the last set (restart_offsets_on_motion: every
// IMU's filter said still, and not most of them moving since), each IMU whose own filter
// says still adds its raw readings; once the vehicle moves the means start again.
void FaultTolerantVoter::update_preflight() {
  preflight_verdict_ = {};
  preflight_gravity_ = 0.0;
  if (!at_rest_) {
    if (preflight_started_) preflight_.restart();
    preflight_started_ = false;
    return;
  }
  const ImuSet m = usable_imus() & link_healthy_imus();
  for (int i = 0; i < imu_count_; ++i) {
    const detail::ImuChannel& c = ch_[at(i)];
    if (!m.contains(i) || !c.present || !c.frame.estimate.at_rest) continue;
    const ImuSample& s = c.frame.sample;
    preflight_.add(i, s.t_ns, s.accel, s.gyro, s.mag_valid ? &s.mag : nullptr, config_.preflight);
    preflight_started_ = true;
    preflight_gravity_ = c.frame.estimate.accel_predicted.norm();
  }
}

// The parts the check convicts of `s` (its verdict kept for preflight()): those of
// `usable` it blames on their own (an isolated one too: no re-admission while it reads
// so) or as the odd one of three candidates; where it cannot tell which of two parted
// candidates of `active` is wrong, every candidate (Undecidable: a fault is certain, its
// IMU is not). Never one of a parted pair alone.
ImuSet FaultTolerantVoter::preflight_evidence(Sensor s, ImuSet usable, ImuSet active) {
  detail::PreflightVerdict& v = preflight_verdict_[at(s)];
  if (!(preflight_gravity_ > 0.0)) return {};
  v = preflight_.judge(s, usable & link_healthy_imus(), active & link_healthy_imus(),
                       preflight_gravity_, config_.preflight);
  return (v.blamed & usable) | ((v.undecided & active).empty() ? ImuSet{} : active);
}

// A part convicted at rest: its learned static difference is taken back (its offset the
// mean of the `reference` parts'), so that after take-off, with the check silent, the
// comparison still holds what the part reads beyond the others and the re-admission guard
// does not take it for agreement. Not where the check could not tell which part is wrong:
// there the isolation test would be left to choose, after take-off, between two filters
// that each levelled on their own accelerometer (a healthy part was isolated, and the
// blame moved between the two, on the real recordings of ftimu-bench-preflight). The pair
// is reported at rest; in flight the automaton goes on as it did before the check.
void FaultTolerantVoter::unlearn_static_difference(Sensor s, ImuSet parts, ImuSet reference) {
  assert(!reference.empty());
  Vec3 mean = Vec3::Zero();
  for (int i = 0; i < imu_count_; ++i)
    if (reference.contains(i)) mean += ch_[at(i)].track(s).offset;
  mean /= reference.size();
  for (int i = 0; i < imu_count_; ++i)
    if (parts.contains(i)) ch_[at(i)].track(s).offset = mean;
}

// After Fig. 1's step of `s` (decision `d`, candidates `active`, the check's `evidence`):
// the parts it isolated have their offsets taken back; an Undecidable on a pair it could
// not tell apart is marked as such.
void FaultTolerantVoter::apply_preflight(Sensor s, ImuSet active, ImuSet evidence,
                                         const detail::Decision& d) {
  detail::SensorAutomaton& a = automata_[at(s)];
  if (a.state == MonitorState::kUndecidable &&
      !(preflight_verdict_[at(s)].undecided & active).empty())
    a.undecided_at_rest = true;
  for (int k = 0; k < d.count; ++k) {
    const detail::Decision::Transition& x = d.transitions[at(k)];
    if (x.to != MonitorState::kFault || x.imu <= 0 || !evidence.contains(x.imu - 1)) continue;
    const ImuSet rest = active - evidence;
    if (!rest.empty()) unlearn_static_difference(s, ImuSet::of(x.imu - 1), rest);
    // A gyro's filter stood right at rest (levelled and headed on its own accelerometer
    // and magnetometer, its bias taken by the zero-rate update): the blend it shared in
    // was right, and one filter alone is no better than it.
    if (s != Sensor::kGyro) realign_without(x.imu - 1);
  }
}

// The filters' alignments to the blend were learned in start-up with the part's filter
// in the blend: a magnetometer 2 |M_E| off put its filter's heading 130° from the others'
// and the blend of three 43° from the truth, and as the alignments learn only while no
// automaton has isolated anybody, the output stayed 43° off for the whole flight (the
// triplex-ukf rows of ftimu-bench-preflight). The healthy filters are aligned afresh to
// their own mean: the output steps once, at rest, as the part is declared (published
// with reset_counter where beyond output.max_step). The part's own filter, which goes on
// with another IMU's accelerometer or magnetometer (reconfiguration), is restarted from
// that mean: it had levelled and taken its field reference on the part (16° of heading
// left in the blend when it was only fed the other's field).
void FaultTolerantVoter::realign_without(int faulty) {
  ImuSet h = healthy_imus() & usable_imus();
  h.erase(faulty);
  if (h.empty()) return;
  std::array<Quat, kMaxImus> q;
  q.fill(Quat::Identity());
  std::array<double, kMaxImus> w{};
  for (int i = 0; i < imu_count_; ++i) {
    q[at(i)] = ch_[at(i)].frame.estimate.q;
    w[at(i)] = h.contains(i) ? 1.0 : 0.0;
  }
  const Quat mean = detail::weighted_mean(q, w, imu_count_);
  for (int i = 0; i < imu_count_; ++i) {
    if (!h.contains(i)) continue;
    detail::ImuChannel& c = ch_[at(i)];
    c.align = (c.frame.estimate.q.conjugate() * mean).normalized();
    c.align_valid = true;
  }
  detail::ImuChannel& k = ch_[at(faulty)];
  k.align = Quat::Identity();  // one body frame by configuration; what was learned held the part
  k.align_valid = true;
  k.reseed = true;
}

// An automaton Undecidable on a pair the check could not tell apart (the two filters each
// levelled on its own part, so their isolation test cannot tell either): while the
// vehicle stands, its test chooses nobody (on a real recording it chose the healthy part
// as the vehicle was picked up); the vehicle's first move ends the check's verdict, and
// the automaton starts afresh in Normal on the offsets it learned, as after start-up
// (an event of the check's own). A difference that goes on in flight is judged then as
// any other. True: this step of `s` ends here.
bool FaultTolerantVoter::undecided_at_rest(Sensor s, detail::Evidence& e) {
  detail::SensorAutomaton& a = automata_[at(s)];
  if (a.state != MonitorState::kUndecidable) a.undecided_at_rest = false;
  if (!a.undecided_at_rest) return false;
  if (at_rest_) {
    e.vouched = {};
    e.all_high = false;
    return false;
  }
  a.undecided_at_rest = false;
  detail::Decision d;
  detail::settle(a, d, t_ns_);
  a.alert.reset();
  a.clear.reset();
  a.both.reset();
  for (auto& p : a.isolate) p.reset();
  emit(s, d, EventCause::kPreflight);
  return true;
}

}  // namespace ftimu
