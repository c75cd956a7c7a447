// Hardware voting (paper section IV, first paragraph): per sensor the mean of the
// two readings nearest each other; the far one, beyond the threshold for the
// persistence time, is declared faulty. No filter is consulted, so two IMUs that
// fail alike outvote the healthy one — what triplex-ukf is there to prevent.
// This file gathers the vote's evidence; the states are Fig. 1's, in next().
#include <algorithm>
#include <cmath>

#include "ftimu/core/fdir/fdir_automaton.hpp"
#include "ftimu/core/fdir/voter.hpp"

namespace ftimu {

namespace {

double vote_threshold(const TriplexFdirConfig& cfg, Sensor s) {
  return s == Sensor::kAccel  ? cfg.accel_threshold
         : s == Sensor::kGyro ? cfg.gyro_threshold
                              : cfg.mag_threshold;
}

// The vote's timing in the automaton's terms: the classic scheme alerts and clears
// at once, isolates after the persistence time, never gives up on a test in Alert.
SensorFdirConfig vote_timing(const FdirConfig& config, Sensor s) {
  SensorFdirConfig c = detail::sensor_config(config, s);
  c.alert_window = 0.0;
  c.clear_window = 0.0;
  c.fault_window = config.triplex.persistence;
  return c;
}

// 30 years: past any flight, and still within int64 nanoseconds.
constexpr detail::AutomatonTiming kNoTimeout{1e9, 1e9};

}  // namespace

void FaultTolerantVoter::step_triplex(Sensor s) {
  detail::SensorAutomaton& a = automata_[static_cast<std::size_t>(s)];
  const ImuSet usable = usable_imus();
  detail::Evidence e;
  e.imu_count = imu_count_;
  e.active = usable - a.faulty;
  std::array<int, kMaxImus> idx{};
  int n = 0;
  for (int i = 0; i < imu_count_; ++i) {
    if (!e.active.contains(i)) continue;
    if (!has_new_sample(s, i)) return;  // vote on fresh samples
    idx[static_cast<std::size_t>(n++)] = i;
  }
  a.statistic = {};
  a.agreeing = true;
  if (in_startup()) return;
  if (n == 3) vote_of_three(s, idx, e);
  if (n == 2) vote_of_two(s, idx, e);
  triplex_readmission(s, usable, idx, n, e);
  emit(s, detail::next(a, e, vote_timing(config_, s), kNoTimeout, t_ns_));
}

// The nearest pair votes; the third, beyond the threshold, is the one they vouch
// against (isolated once that held for the persistence time).
void FaultTolerantVoter::vote_of_three(Sensor s, const std::array<int, kMaxImus>& idx,
                                       detail::Evidence& e) {
  detail::SensorAutomaton& a = automata_[static_cast<std::size_t>(s)];
  const Vec3 z0 = sensor_reading(s, idx[0]), z1 = sensor_reading(s, idx[1]),
             z2 = sensor_reading(s, idx[2]);
  const double d01 = (z0 - z1).norm(), d02 = (z0 - z2).norm(), d12 = (z1 - z2).norm();
  int far = idx[2];
  Vec3 voted = 0.5 * (z0 + z1), zf = z2;
  if (d02 < d01 && d02 <= d12)
    far = idx[1], voted = 0.5 * (z0 + z2), zf = z1;
  else if (d12 < d01 && d12 < d02)
    far = idx[0], voted = 0.5 * (z1 + z2), zf = z0;
  // Part tolerance (relative_threshold of the sensor, as in duplex): the
  // smallest departure of the three from their learned operating point.
  const double dep = std::min({departure(s, idx[0]), departure(s, idx[1]), departure(s, idx[2])});
  const double dist = std::max(0.0, (zf - voted).norm() - relative_threshold(s) * dep);
  a.disagreement = dist;
  a.statistic[static_cast<std::size_t>(far)] = dist;
  e.exceed = dist > vote_threshold(config_.triplex, s);
  e.within = !e.exceed;
  if (e.exceed) e.vouched.insert(far);
  a.agreeing = !e.exceed;
}

// Two left cannot outvote each other: a lasting disagreement is a tie, which the
// automaton reads as Undecidable.
void FaultTolerantVoter::vote_of_two(Sensor s, const std::array<int, kMaxImus>& idx,
                                     detail::Evidence& e) {
  detail::SensorAutomaton& a = automata_[static_cast<std::size_t>(s)];
  const double dist = pair_disagreement(s, idx[0], idx[1]);
  a.disagreement = dist;
  e.exceed = dist > vote_threshold(config_.triplex, s);
  e.within = !e.exceed;
  e.all_high = e.exceed;
  e.tie = e.exceed;
  a.agreeing = !e.exceed;
}

// Re-admission guard: the flagged IMU within half the threshold of the vote of the
// `n` others `idx` (held for the probation time by the automaton).
void FaultTolerantVoter::triplex_readmission(Sensor s, ImuSet usable,
                                             const std::array<int, kMaxImus>& idx, int n,
                                             detail::Evidence& e) {
  const detail::SensorAutomaton& a = automata_[static_cast<std::size_t>(s)];
  const double thr = vote_threshold(config_.triplex, s);
  for (int i = 0; i < imu_count_; ++i) {
    if (!a.faulty.contains(i)) continue;
    if (!has_new_sample(s, i)) {
      e.stale.insert(i);
      e.readmit.insert(i);  // the probation runs on its last verdict
      continue;
    }
    if (n == 0 || !usable.contains(i) || !readmittable(i)) continue;
    Vec3 ref = Vec3::Zero();
    double dep = departure(s, i);
    for (int k = 0; k < n; ++k) {
      ref += sensor_reading(s, idx[static_cast<std::size_t>(k)]);
      dep = std::min(dep, departure(s, idx[static_cast<std::size_t>(k)]));
    }
    if ((sensor_reading(s, i) - ref / n).norm() - relative_threshold(s) * dep <= 0.5 * thr)
      e.readmit.insert(i);
  }
}

}  // namespace ftimu
