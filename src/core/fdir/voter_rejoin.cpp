// Which filters make the output when one comes back (issue 19): a filter re-admitted by
// an automaton or its link, restarted, or switched to another IMU's sensor ran on a
// faulty sensor, or on nothing, until now. Its automaton judged the sensor (re-admission,
// readmittable(): its tilt within fdir.output.readmit_attitude, 0.15 rad), not what the
// filter made of it meanwhile: once a 0.5 rad/s gyro bias on one IMU was removed, its
// filter, re-admitted into the blend at once, was 2.3° off in roll, and the output 2.2°
// off for the rest of the flight. So a filter that comes back waits out of the output
// until its tilt, mapped by its learned alignment, agrees with every filter in the
// output within fdir.output.rejoin_attitude, and is a suspect meanwhile (degraded).
// When it is the only one, it is taken at once: the output is never left empty by
// filters waiting for each other.
#include "ftimu/core/fdir/voter.hpp"

namespace ftimu {
using detail::at;

// `candidates` (output_set of `healthy`) less the filters still rejoining. A filter comes
// back when it becomes healthy (in `healthy`, filter_healthy_imus(), its filter
// initialised) after it was not, and
// rejoins when there was an output to join: a missed frame (a candidate for none of one
// set, its link in Alert) is not a return. When every candidate is rejoining, those in
// the last output stay in it (else all).
ImuSet FaultTolerantVoter::rejoined(ImuSet healthy, ImuSet candidates) {
  bool had_output = false;
  for (int i = 0; i < imu_count_; ++i) had_output = had_output || out_state_.weight[at(i)] > 0.0;
  for (int i = 0; i < imu_count_; ++i) {
    detail::ImuChannel& c = ch_[at(i)];
    const bool now = healthy.contains(i) && c.frame.estimate.initialized;
    if (now && !c.candidate && had_output) c.rejoining = true;
    if (!now) c.rejoining = false;
    c.candidate = now;
  }
  ImuSet base;
  for (int i = 0; i < imu_count_; ++i)
    if (candidates.contains(i) && !ch_[at(i)].rejoining) base.insert(i);
  if (base.empty())
    for (int i = 0; i < imu_count_; ++i)
      if (candidates.contains(i) && out_state_.weight[at(i)] > 0.0) base.insert(i);
  if (base.empty()) base = candidates;
  ImuSet out = base;
  for (int i = 0; i < imu_count_; ++i) {
    if (!candidates.contains(i) || base.contains(i)) continue;
    if (!agrees_with(i, base, config_.output.rejoin_attitude, true)) continue;
    ch_[at(i)].rejoining = false;
    out.insert(i);
  }
  update_aligning(out);
  return out;
}

// The output is `aligning` while one of its filters has not had its tilt shown since it
// levelled itself (tilt_check.hpp): a blend is no better than its worst member. Such a
// filter is not left out instead: they come in two kinds only, both with every filter
// of the output levelled alike — a start on the ground, where all are shown at the same
// still window (leaving the one a sample late out would turn the output for nothing),
// and a start in flight with nothing to seed from, where none is known better. A filter
// restarted while others make the output is seeded (aligned) or waits as a rejoining one.
void FaultTolerantVoter::update_aligning(ImuSet out) {
  bool aligned = true;
  for (int i = 0; i < imu_count_; ++i)
    aligned = aligned && (!out.contains(i) || ch_[at(i)].frame.estimate.aligned);
  if (aligned)
    aligning_ns_ = -1;
  else if (aligning_ns_ < 0)
    aligning_ns_ = t_ns_;
  out_.aligning = !aligned;
  out_.aligning_since_ns = aligning_ns_;
}

// Whether IMU i's filter is within `max_angle` of every filter of `others` by its tilt
// (the direction of gravity in each body frame); `aligned`: each attitude first mapped by
// its filter's learned alignment. Where either has no alignment (none learned yet: the
// IMUs' mountings differ by degrees) only the tilts as they are can be compared, against
// fdir.output.readmit_attitude whatever `max_angle` says. Never the heading: two healthy
// filters' headings part by tenths of a radian (hard iron, motor fields; two gyro-only
// headings by their biases), and a filter fed another IMU's magnetometer converges to
// that heading with the magnetometer's time constant (1.8° to 1.4° in 20 s in the
// simulator); the bumpless offset absorbs what is left.
bool FaultTolerantVoter::agrees_with(int i, ImuSet others, double max_angle, bool aligned) const {
  const detail::ImuChannel& ci = ch_[at(i)];
  for (int j = 0; j < imu_count_; ++j) {
    if (j == i || !others.contains(j)) continue;
    const detail::ImuChannel& cj = ch_[at(j)];
    const Quat& qi = ci.frame.estimate.q;
    const Quat& qj = cj.frame.estimate.q;
    if (!aligned || !ci.align_valid || !cj.align_valid) {
      if (tilt_between(qi, qj) > (aligned ? config_.output.readmit_attitude : max_angle))
        return false;
      continue;
    }
    if (tilt_between((qi * ci.align).normalized(), (qj * cj.align).normalized()) > max_angle)
      return false;
  }
  return true;
}

}  // namespace ftimu
