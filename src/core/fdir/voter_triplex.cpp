// Hardware voting (paper section IV, first paragraph): per sensor the mean of the
// two readings nearest each other; the far one, beyond the threshold for the
// persistence time, is declared faulty. No filter is consulted, so two IMUs that
// fail alike outvote the healthy one — what triplex-ukf is there to prevent.
#include <algorithm>
#include <cmath>

#include "ftimu/core/fdir/voter.hpp"

namespace ftimu {

namespace {

double vote_threshold(const TriplexFdirConfig& cfg, Sensor s) {
  return s == Sensor::kAccel  ? cfg.accel_threshold
         : s == Sensor::kGyro ? cfg.gyro_threshold
                              : cfg.mag_threshold;
}

}  // namespace

void FaultTolerantVoter::step_triplex(Sensor s) {
  detail::SensorAutomaton& a = automata_[static_cast<std::size_t>(s)];
  const ImuSet usable = usable_imus();
  const ImuSet active = usable - a.faulty;
  std::array<int, kMaxImus> idx{};
  int n = 0;
  for (int i = 0; i < imu_count_; ++i) {
    if (!active.contains(i)) continue;
    if (s == Sensor::kMag && !ch_[static_cast<std::size_t>(i)].frame.sample.mag_valid)
      return;  // vote on fresh samples
    idx[static_cast<std::size_t>(n++)] = i;
  }
  a.statistic = {};
  a.agreeing = true;
  if (in_startup()) return;
  detail::Decision d;
  if (n == 3) vote_of_three(s, idx, d);
  if (n == 2) vote_of_two(s, idx, d);
  triplex_readmission(s, usable, idx, n, d);
  emit(s, d);
}

// The nearest pair votes; the third, beyond the threshold for the persistence time,
// is declared faulty.
void FaultTolerantVoter::vote_of_three(Sensor s, const std::array<int, kMaxImus>& idx,
                                       detail::Decision& d) {
  detail::SensorAutomaton& a = automata_[static_cast<std::size_t>(s)];
  const TriplexFdirConfig& cfg = config_.triplex;
  const std::int64_t t = t_ns_;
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
  const bool exceed = dist > vote_threshold(cfg, s);
  a.agreeing = !exceed;
  for (int i = 0; i < imu_count_; ++i)
    if (i != far) a.isolate[static_cast<std::size_t>(i)].reset();
  if (exceed && a.state == MonitorState::kNormal) detail::enter(a, d, MonitorState::kAlert, 0, t);
  if (a.isolate[static_cast<std::size_t>(far)].update(exceed, t, cfg.persistence)) {
    a.faulty.insert(far);
    a.isolate[static_cast<std::size_t>(far)].reset();
    detail::enter(a, d, MonitorState::kFault, far + 1, t);
  } else if (!exceed && a.state == MonitorState::kAlert && a.faulty.empty()) {
    detail::enter(a, d, MonitorState::kNormal, 0, t);
  }
}

// Two left cannot outvote each other: a lasting disagreement is undecidable.
void FaultTolerantVoter::vote_of_two(Sensor s, const std::array<int, kMaxImus>& idx,
                                     detail::Decision& d) {
  detail::SensorAutomaton& a = automata_[static_cast<std::size_t>(s)];
  const TriplexFdirConfig& cfg = config_.triplex;
  const double dist = pair_disagreement(s, idx[0], idx[1]);
  a.disagreement = dist;
  const bool exceed = dist > vote_threshold(cfg, s);
  a.agreeing = !exceed;
  if (a.both.update(exceed, t_ns_, cfg.persistence) && a.state != MonitorState::kUndecidable)
    detail::enter(a, d, MonitorState::kUndecidable, 0, t_ns_);
  else if (!exceed && a.state == MonitorState::kUndecidable)
    detail::settle(a, d, t_ns_);
}

// Re-admission: the flagged IMU back within half the threshold of the vote of the
// `n` others `idx` for the probation time.
void FaultTolerantVoter::triplex_readmission(Sensor s, ImuSet usable,
                                             const std::array<int, kMaxImus>& idx, int n,
                                             detail::Decision& d) {
  detail::SensorAutomaton& a = automata_[static_cast<std::size_t>(s)];
  const double thr = vote_threshold(config_.triplex, s);
  for (int i = 0; i < imu_count_; ++i) {
    if (!a.faulty.contains(i)) continue;
    if (s == Sensor::kMag && !ch_[static_cast<std::size_t>(i)].frame.sample.mag_valid) continue;
    Vec3 ref = Vec3::Zero();
    int m = 0;
    for (int k = 0; k < n; ++k) ref += sensor_reading(s, idx[static_cast<std::size_t>(k)]), ++m;
    bool ok = m > 0 && usable.contains(i) && readmittable(i);
    if (ok) {
      double dep = departure(s, i);
      for (int k = 0; k < n; ++k)
        dep = std::min(dep, departure(s, idx[static_cast<std::size_t>(k)]));
      ok = (sensor_reading(s, i) - ref / m).norm() - relative_threshold(s) * dep <= 0.5 * thr;
    }
    const SensorFdirConfig& zc = detail::sensor_config(config_, s);
    if (a.recover[static_cast<std::size_t>(i)].update(ok, t_ns_, zc.probation)) {
      a.faulty.erase(i);
      a.recover[static_cast<std::size_t>(i)].reset();
      detail::settle(a, d, t_ns_);
    }
  }
}

}  // namespace ftimu
