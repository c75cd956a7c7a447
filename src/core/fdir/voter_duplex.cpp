// Automata A, G, M on the filters (paper Fig. 1, eqs. 24-35): duplex, and
// triplex-ukf, where isolation against each IMU's own UKF lets a double fault,
// even a simultaneous one, leave the healthy IMU in charge.
#include <algorithm>
#include <cmath>

#include "ftimu/core/fdir/voter.hpp"

namespace ftimu {

// With two candidates, each one's change along the direction in which the two part;
// with more, each one's own change (eqs. 32-35).
std::array<double, kMaxImus> FaultTolerantVoter::isolation_statistics(
    const std::array<Vec3, kMaxImus>& delta, ImuSet active) const {
  std::array<double, kMaxImus> st{};
  if (active.size() == 2) {
    const int i0 = active.lowest(), i1 = (active - ImuSet::of(i0)).lowest();
    const Vec3 apart = delta[static_cast<std::size_t>(i0)] - delta[static_cast<std::size_t>(i1)];
    const double n = apart.norm();
    for (int i : {i0, i1})
      st[static_cast<std::size_t>(i)] =
          n > 1e-12 ? std::abs(delta[static_cast<std::size_t>(i)].dot(apart) / n)
                    : delta[static_cast<std::size_t>(i)].norm();
  } else {
    for (int i = 0; i < imu_count_; ++i)
      if (active.contains(i))
        st[static_cast<std::size_t>(i)] = delta[static_cast<std::size_t>(i)].norm();
  }
  return st;
}

// The residual baselines of `s` move to the current residuals of `imus`, at both time
// scales (the gyro: its velocity witness starts again).
void FaultTolerantVoter::follow_baselines(Sensor s, ImuSet imus) {
  for (int i = 0; i < imu_count_; ++i) {
    if (!imus.contains(i)) continue;
    for (detail::ResidualPath& r : ch_[static_cast<std::size_t>(i)].res) {
      if (s == Sensor::kAccel) r.accel_base = r.accel, r.raw_base = r.raw;
      if (s == Sensor::kMag) r.mag_base = r.mag;
    }
    detail::ImuChannel& c = ch_[static_cast<std::size_t>(i)];
    if (s == Sensor::kGyro && c.usable) c.witness.start(c.frame.estimate.accel_predicted);
  }
}

// The isolation test of `s` starts afresh for `imus` from their current readings: the
// baselines follow them, and the gyro's open-loop magnetometer prediction starts from
// the measured field (low-passed, as the fast residual is). The velocity witness goes
// on until undecidable_after: its power grows with its age (velocity_witness.hpp), and
// its healthy level is known up to witness_window().
void FaultTolerantVoter::restart_isolation(Sensor s, ImuSet imus) {
  if (s != Sensor::kGyro) {
    follow_baselines(s, imus);
    return;
  }
  for (int i = 0; i < imu_count_; ++i) {
    if (!imus.contains(i)) continue;
    detail::ImuChannel& c = ch_[static_cast<std::size_t>(i)];
    c.gyro_mag_pred += c.res[0].gyro;
    for (detail::ResidualPath& r : c.res) r.gyro.setZero();
    if (c.usable && !(c.witness.age < config_.undecidable_after))
      c.witness.start(c.frame.estimate.accel_predicted);
  }
}

// Isolation statistic (eqs. 32-35): the change of each IMU's residual since the IMUs
// last agreed; with two candidates, its component along the direction in which their
// residuals part, so a change common to both (linear acceleration, a common magnetic
// disturbance) counts against neither. Each in units of the IMU's own healthy spread
// (healthy_spread.hpp): it counts against the thresholds only beyond spread.factor
// healthy σ of that residual over a test window, so vibration never isolates a unit.
int FaultTolerantVoter::path_statistics(Sensor s, ImuSet active, int path,
                                        ModelStatistics& by_model, bool weighted) const {
  const auto p = static_cast<std::size_t>(path);
  auto residual = [&](int i) -> const detail::ResidualPath& {
    return ch_[static_cast<std::size_t>(i)].res[p];
  };
  std::array<Vec3, kMaxImus> w;  // per-axis weights of each IMU's residual
  for (int i = 0; i < imu_count_; ++i)
    w[static_cast<std::size_t>(i)] = weighted ? isolation_weights(s, i, path) : Vec3::Ones();
  std::array<Vec3, kMaxImus> delta;
  delta.fill(Vec3::Zero());
  for (int i = 0; i < imu_count_; ++i) {
    const detail::ResidualPath& r = residual(i);
    const Vec3 d = s == Sensor::kAccel ? Vec3(r.accel - r.accel_base)
                   : s == Sensor::kMag ? Vec3(r.mag - r.mag_base)
                                       : r.gyro;
    delta[static_cast<std::size_t>(i)] = d.cwiseProduct(w[static_cast<std::size_t>(i)]);
  }
  int models = 1;
  by_model[0] = isolation_statistics(delta, active);
  if (s == Sensor::kAccel) {
    // 0, eq. 4's model, gravity alone, fails in a multirotor's manoeuvre: banked, its
    // accelerometer still reads along the thrust axis, so a healthy IMU's residual
    // changes by g·Δφ (≈ 6 m/s² per s in the paper's roll doublet) and none vouches.
    // 1, the rigid body's own model, a specific force that keeps its body direction
    // (the raw reading, same low-pass and baseline), fails the other way (a vehicle
    // turned by hand).
    // 2, unaccelerated flight, gravity without the baseline: the baseline removes the
    // linear acceleration of the moment the IMUs parted, so an alert that starts in a
    // manoeuvre keeps that acceleration in models 0-1 after the manoeuvre, when the
    // plain residual of a healthy IMU is back to ≈ 0 (the specific force is gravity's
    // reaction again). Without it a drift that started in a pitch doublet stayed
    // Undecidable.
    std::array<Vec3, kMaxImus> raw, plain;
    raw.fill(Vec3::Zero());
    plain.fill(Vec3::Zero());
    for (int i = 0; i < imu_count_; ++i) {
      const Vec3& wi = w[static_cast<std::size_t>(i)];
      raw[static_cast<std::size_t>(i)] = (residual(i).raw - residual(i).raw_base).cwiseProduct(wi);
      plain[static_cast<std::size_t>(i)] = residual(i).accel.cwiseProduct(wi);
    }
    by_model[1] = isolation_statistics(raw, active);
    by_model[2] = isolation_statistics(plain, active);
    models = 3;
  }
  if (s == Sensor::kGyro && path == 0 && weighted) add_velocity_witness(active, by_model[0]);
  return models;
}

// Without a magnetometer the gyro's witness is silent; the velocity witness stands in
// (velocity_witness.hpp), in ≈ rad: each IMU's velocity since the gyros agreed over g·T,
// the tilt error that, held since then, would explain it, each axis weighed down where
// the vehicle's healthy level of that velocity (the largest among the candidates: the
// motion is common) would reach the threshold. The larger of the two witnesses counts.
void FaultTolerantVoter::add_velocity_witness(ImuSet active,
                                              std::array<double, kMaxImus>& gyro) const {
  bool without_mag = false;  // a candidate whose gyro has no magnetometer witness
  double age = 0.0;
  for (int i = 0; i < imu_count_; ++i) {
    const detail::ImuChannel& c = ch_[static_cast<std::size_t>(i)];
    if (!active.contains(i)) continue;
    without_mag = without_mag || !c.gyro_pred_valid;
    age = std::max(age, c.witness.age);
  }
  if (!without_mag) return;
  Vec3 sigma = Vec3::Zero();
  const auto bin = static_cast<std::size_t>(witness_age_bin(age));
  for (int i = 0; i < imu_count_; ++i)
    if (active.contains(i))
      sigma = sigma.cwiseMax(ch_[static_cast<std::size_t>(i)].probe_spread[bin].sigma());
  const double floor = config_.gyro.fault_threshold, factor = config_.spread.factor;
  std::array<Vec3, kMaxImus> tilt;
  tilt.fill(Vec3::Zero());
  for (int i = 0; i < imu_count_; ++i) {
    const detail::VelocityWitness& v = ch_[static_cast<std::size_t>(i)].witness;
    if (!active.contains(i) || !(v.age > 0.0)) continue;
    const double g_t = kStandardGravity * v.age;  // m/s of velocity per rad of tilt
    Vec3 w = Vec3::Ones();
    for (int a = 0; a < 3; ++a)
      if (factor > 0.0 && factor * sigma[a] > floor * g_t) w[a] = floor * g_t / (factor * sigma[a]);
    tilt[static_cast<std::size_t>(i)] = v.velocity.cwiseProduct(w) / g_t;
  }
  const std::array<double, kMaxImus> by_velocity = isolation_statistics(tilt, active);
  for (int i = 0; i < imu_count_; ++i) {
    const auto k = static_cast<std::size_t>(i);
    gyro[k] = std::max(gyro[k], by_velocity[k]);
  }
}

// Per-IMU evidence that needs no second IMU: exact repeats (frozen, zero) and, for
// the magnetometer, the field norm (eq. 30). `fresh`: every candidate has a new
// sample of `s` (the magnetometer's is slower).
ImuSet FaultTolerantVoter::direct_evidence(Sensor s, ImuSet usable, ImuSet active, bool& fresh,
                                           ImuSet& preflight) {
  const detail::SensorAutomaton& a = automata_[static_cast<std::size_t>(s)];
  ImuSet stuck, norm, spiking;
  fresh = true;
  for (int i = 0; i < imu_count_; ++i) {
    if (!usable.contains(i)) continue;
    const detail::ImuChannel& c = ch_[static_cast<std::size_t>(i)];
    const bool repeats = c.track(s).stuck;
    // Eq. 30 only once the magnetometers disagree (not in Normal): a field-norm
    // change that both IMUs see alike (motor currents, a nearby magnet) never
    // isolates one of them.
    const bool norm_bad =
        s == Sensor::kMag && a.state != MonitorState::kNormal && c.mag_norm_bad.since_ns >= 0 &&
        t_ns_ - c.mag_norm_bad.since_ns >= seconds_to_ns(config_.mag.norm_fault_window);
    if (repeats) stuck.insert(i);
    if (norm_bad) norm.insert(i);
    // An intermittent gyro: a run of samples its spike guard dropped. Each one is
    // harmless to the attitude; as a run the part is failing (a loose connector, a
    // damaged MEMS), and nothing else would isolate it.
    if (s == Sensor::kGyro && c.spike_load >= config_.intermittent.spikes) spiking.insert(i);
    if (active.contains(i) && !has_new_sample(s, i)) fresh = false;
  }
  // The field norm convicts a candidate only beside another whose norm is right: an
  // anomaly that every remaining magnetometer sees (flying past steel) says nothing
  // about which one is wrong. Without this, with IMU 2 out, a common anomaly isolated
  // IMU 1 too and the blame moved from one unit to the other (issue 18, item 7).
  if ((active - norm).empty()) norm -= active;
  preflight = preflight_evidence(s, usable, active);
  return stuck | norm | spiking | preflight;
}

// Each IMU's statistic under each model of the sensor (path_statistics): one for gyro
// and magnetometer, three for the accelerometer. At both time scales where the healthy
// spread weighs the fast residuals down (a vibrating airframe), the larger of the two
// counting: a fault shows in either, a healthy IMU is quiet in both. `statistic`: the
// smallest over the models, so an IMU counts against itself only as far as no model
// explains its reading. Returns the number of models.
int FaultTolerantVoter::model_statistics(Sensor s, ImuSet active, bool vibrating, bool weighted,
                                         ModelStatistics& by_model,
                                         std::array<double, kMaxImus>& statistic) const {
  by_model = {};
  const int models = path_statistics(s, active, 0, by_model, weighted);
  if (vibrating) {
    ModelStatistics slow{};
    path_statistics(s, active, 1, slow, weighted);
    for (int m = 0; m < models; ++m)
      for (int i = 0; i < imu_count_; ++i) {
        double& x = by_model[static_cast<std::size_t>(m)][static_cast<std::size_t>(i)];
        x = std::max(x, slow[static_cast<std::size_t>(m)][static_cast<std::size_t>(i)]);
      }
  }
  for (int i = 0; i < imu_count_; ++i) {
    const auto k = static_cast<std::size_t>(i);
    statistic[k] = by_model[0][k];
    for (int m = 1; m < models; ++m)
      statistic[k] = std::min(statistic[k], by_model[static_cast<std::size_t>(m)][k]);
  }
  return models;
}

// a.statistic, and for the accelerometer with three candidates or more the same
// unweighted: what a verdict against the units that agree needs of the one they
// outvote (vouched).
int FaultTolerantVoter::update_statistics(Sensor s, ImuSet active, ModelStatistics& by_model) {
  detail::SensorAutomaton& a = automata_[static_cast<std::size_t>(s)];
  bool vibrating = false;  // the spread weighs some candidate's fast residual down
  for (int i = 0; i < imu_count_; ++i)
    if (active.contains(i)) vibrating = vibrating || isolation_weights(s, i, 0).minCoeff() < 1.0;
  const int models = model_statistics(s, active, vibrating, true, by_model, a.statistic);
  a.unweighted_statistic.fill(0.0);
  if (s == Sensor::kAccel && active.size() >= 3) {
    ModelStatistics unweighted;
    model_statistics(s, active, vibrating, false, unweighted, a.unweighted_statistic);
  }
  return models;
}

// Isolation evidence on IMU i (eqs. 32-35): no model explains it (a.statistic beyond
// δ_Z3) while another candidate j stays below δ_Z4 under some model (j vouches), and
// no model relative to the moment they agreed (0, 1) finds j worse than i by more than
// δ_Z3. The IMUs share one motion, so a model that points the other way is a reason to
// wait: without that check, a drift that cancelled the gravity model's error of a
// sustained pitch made the faulty IMU look explained and the healthy one was isolated
// (the rigid-body model had the faulty one 2 m/s² worse). The unaccelerated model (2)
// explains but never speaks against: it fails in every manoeuvre by design.
ImuSet FaultTolerantVoter::vouched(Sensor s, ImuSet active, const ModelStatistics& by_model,
                                   int models, bool& all_high) const {
  const detail::SensorAutomaton& a = automata_[static_cast<std::size_t>(s)];
  const SensorFdirConfig& cfg = detail::sensor_config(config_, s);
  ImuSet evidence;
  all_high = active.size() >= 2;
  // The accelerometer beyond δ_Z1 from each of the others, which are not beyond it
  // among themselves, if one is (three candidates or more).
  int odd = -1;
  if (s == Sensor::kAccel && active.size() >= 3)
    for (int i = 0; i < imu_count_ && odd < 0; ++i) {
      if (!active.contains(i)) continue;
      bool apart = true;
      for (int j = 0; j < imu_count_ && apart; ++j) {
        if (j == i || !active.contains(j)) continue;
        apart = pair_disagreement(s, i, j) > cfg.alert_threshold;
        for (int k = j + 1; k < imu_count_ && apart; ++k)
          if (k != i && active.contains(k))
            apart = pair_disagreement(s, j, k) <= cfg.alert_threshold;
      }
      if (apart) odd = i;
    }
  for (int i = 0; i < imu_count_; ++i) {
    if (!active.contains(i)) continue;
    const auto ki = static_cast<std::size_t>(i);
    const bool unexplained = a.statistic[ki] > cfg.fault_threshold;
    // Against the vote: one of the accelerometers that agree, on the word of the one
    // they outvote. Their readings agree, so they would be failing alike (a double
    // fault), and the one outvoted vouches because its residual did not change. That
    // holds only where the models hold: in a manoeuvre they fail alike for every unit,
    // and a fault of the opposite sign then makes the faulty unit's change the smaller
    // one. On the real four-IMU flights a 2 m/s² bias met a common −10 m/s² residual
    // change in a bank (−8 for the biased unit), the spread's weights made that the
    // least of the three statistics, and the two healthy units were isolated. So the
    // one outvoted vouches against the two only while its residual, unweighted, is
    // within δ_Z3: the change every unit shares is then small.
    if (odd >= 0 && i != odd &&
        !(a.unweighted_statistic[static_cast<std::size_t>(odd)] <= cfg.fault_threshold)) {
      all_high = all_high && unexplained;
      continue;
    }
    if (!unexplained) all_high = false;
    auto none_against = [&](int j) {
      bool none = true;
      for (int m = 0; m < std::min(models, 2); ++m) {
        const auto& sm = by_model[static_cast<std::size_t>(m)];
        none = none && sm[static_cast<std::size_t>(j)] - sm[ki] <= cfg.fault_threshold;
      }
      return none;
    };
    // Two units whose readings agree fail alike or not at all: one of them explained
    // clears the other. Without this, on the real flights a statistic a little above
    // δ_Z3 from the vehicle's motion alone convicted a unit that agreed with every other
    // one (a z bias that the learned spread weighs out of the readings' difference).
    bool cleared = false;
    for (int k = 0; k < imu_count_ && unexplained && !cleared; ++k)
      cleared = k != i && active.contains(k) &&
                a.statistic[static_cast<std::size_t>(k)] <= cfg.fault_threshold &&
                pair_disagreement(s, i, k) <= cfg.clear_threshold;
    if (cleared) continue;
    bool vouching = false;
    for (int j = 0; j < imu_count_ && unexplained && !vouching; ++j) {
      const auto kj = static_cast<std::size_t>(j);
      if (j == i || !active.contains(j) || a.statistic[kj] > cfg.recover_threshold) continue;
      vouching = none_against(j);
    }
    // A gyro without a magnetometer has no witness that speaks within a second: the
    // velocity witness needs seconds of flight (velocity_witness.hpp). The vote of the
    // two that agree convicts it once that witness finds it worse than one of them by
    // the band, without waiting for δ_Z3 (meanwhile it is out of the output:
    // outvoted_gyros); a witness that speaks against the two keeps the healthy third
    // of two gyros failing alike.
    const bool slow_witness = s == Sensor::kGyro && !ch_[ki].gyro_pred_valid;
    if ((unexplained || slow_witness) && !vouching && outvoted(s, active, i)) {
      // The others agree among themselves and vouch together: each passing the same
      // check of the models as a single voucher, and not every one of them within
      // the δ_Z3 − δ_Z4 band below i's statistic, or above it. Two IMUs that fail
      // alike agree and would outvote the healthy third; its own filter then explains
      // its reading about as well as theirs, or better (a slow accelerometer drift
      // on two of three in the simulator: all three statistics within 0.04).
      vouching = true;
      const double band = cfg.fault_threshold - cfg.recover_threshold;
      bool all_worse = true;
      for (int j = 0; j < imu_count_; ++j) {
        if (j == i || !active.contains(j)) continue;
        vouching = vouching && none_against(j);
        const double sj = a.statistic[static_cast<std::size_t>(j)];
        all_worse = all_worse && sj > a.statistic[ki] - band;
      }
      vouching = vouching && !all_worse;
    }
    if (vouching) evidence.insert(i);
  }
  return evidence;
}

// Triplex-ukf's vote: IMU i beyond δ_Z1 from each of the other (≥ 2) candidates, which
// agree among themselves within δ_Z2. On a vibrating airframe every filter's residual
// wanders, so often none stays below δ_Z4 to vouch alone (on real four-IMU flights a
// 0.5 rad/s gyro bias was then left Undecidable in most runs); two units that agree
// with each other are the voucher instead. The caller convicts only an IMU that its
// own filter does not explain (δ_Z3), clearly worse than the two (the band test); a
// gyro without a magnetometer, whose witness needs seconds, once that witness finds it
// worse than one of the two by the band (vouched), and it leaves the output meanwhile
// (update_outvoted_gyros).
bool FaultTolerantVoter::outvoted(Sensor s, ImuSet active, int i) const {
  const SensorFdirConfig& cfg = detail::sensor_config(config_, s);
  if (active.size() < 3) return false;
  for (int j = 0; j < imu_count_; ++j) {
    if (j == i || !active.contains(j)) continue;
    if (pair_disagreement(s, i, j) <= cfg.alert_threshold) return false;
    for (int k = j + 1; k < imu_count_; ++k)
      if (k != i && active.contains(k) && pair_disagreement(s, j, k) > cfg.clear_threshold)
        return false;
  }
  return true;
}

// The re-admission guard of each IMU this automaton isolated (eqs. 31, 33, 35): a
// usable frame without direct evidence, its attitude back beside the healthy ones,
// its reading within δ_Z2 of every candidate (and, for the magnetometer, its field
// norm back; for the gyro, its run of spikes over). `stale`: a magnetometer without a
// new sample.
void FaultTolerantVoter::readmission_guards(Sensor s, ImuSet usable, detail::Evidence& e) const {
  const detail::SensorAutomaton& a = automata_[static_cast<std::size_t>(s)];
  const SensorFdirConfig& cfg = detail::sensor_config(config_, s);
  for (int i = 0; i < imu_count_; ++i) {
    if (!a.faulty.contains(i)) continue;
    const detail::ImuChannel& c = ch_[static_cast<std::size_t>(i)];
    bool ok = usable.contains(i) && !e.direct.contains(i) && readmittable(i);
    if (s == Sensor::kMag) ok = ok && c.mag_norm_ok;
    // An intermittent gyro comes back only once its run has ended (the count below one
    // spike, ~window·ln(spikes) after the last): back at the threshold, a part spiking
    // twice a second went in and out every few seconds.
    if (s == Sensor::kGyro) ok = ok && c.spike_load < 1.0;
    double di = 0.0;
    int others = 0;
    for (int j = 0; j < imu_count_; ++j) {
      if (j == i || !e.active.contains(j)) continue;
      di = std::max(di, pair_disagreement(s, i, j));
      ++others;
    }
    if (others > 0) ok = ok && di <= cfg.clear_threshold;
    if (ok) e.readmit.insert(i);
    if (!has_new_sample(s, i)) e.stale.insert(i);
  }
}

// Baselines follow while the IMUs agree and freeze the moment they part; the healthy
// spreads learn from the same moments (healthy_spread.hpp).
void FaultTolerantVoter::learn_while_agreeing(Sensor s, const detail::Evidence& e) {
  detail::SensorAutomaton& a = automata_[static_cast<std::size_t>(s)];
  a.agreeing = in_startup() ||
               (e.within && (a.state == MonitorState::kNormal || (!a.faulty.empty() && !e.exceed)));
  if (a.agreeing) {
    follow_baselines(s, e.active);
    learn_residual_spreads(s, e.active);
    if (s == Sensor::kGyro) learn_witness_spreads(e.active);
  }
  learn_pair_spreads(s, e.active);
}

// Duplex and triplex-ukf: evidence (direct, eqs. 24-29 disagreement, eqs. 32-35
// statistics), then Fig. 1's transition (detail::next), then its events.
void FaultTolerantVoter::step_duplex_like(Sensor s) {
  detail::SensorAutomaton& a = automata_[static_cast<std::size_t>(s)];
  const SensorFdirConfig& cfg = detail::sensor_config(config_, s);
  const ImuSet usable = usable_imus();
  detail::Evidence e;
  e.imu_count = imu_count_;
  e.active = usable - a.faulty;
  const int n_active = e.active.size();
  bool fresh = true;
  ImuSet preflight;
  e.direct = direct_evidence(s, usable, e.active, fresh, preflight);

  // Eqs. 24-29: the largest pairwise distance of the offset-free readings, less the
  // part tolerance that grows with the reading (pair_disagreement).
  update_pairs(s, usable);
  if (fresh) {
    double d = 0.0;
    for (int i = 0; i < imu_count_; ++i)
      for (int j = i + 1; j < imu_count_; ++j)
        if (e.active.contains(i) && e.active.contains(j))
          d = std::max(d, pair_disagreement(s, i, j));
    a.disagreement = d;
  }
  e.exceed = n_active >= 2 && a.disagreement > cfg.alert_threshold;
  e.within = n_active < 2 || a.disagreement <= cfg.clear_threshold;

  ModelStatistics by_model;
  const int models = update_statistics(s, e.active, by_model);
  learn_while_agreeing(s, e);
  if (in_startup()) {
    // Learning only: offsets, references and baselines settle before any verdict.
    a.agreeing = true;
    return;
  }
  e.vouched = vouched(s, e.active, by_model, models, e.all_high);
  if (undecided_at_rest(s, e)) return;
  readmission_guards(s, usable, e);
  const detail::AutomatonTiming timing{config_.undecidable_after, config_.undecidable_retry};
  const detail::Decision d = detail::next(a, e, cfg, timing, t_ns_);
  if (d.restart_isolation) restart_isolation(s, e.active);
  emit(s, d, preflight.empty() ? EventCause::kMonitor : EventCause::kPreflight);
  if (!preflight.empty()) apply_preflight(s, e.active, preflight, d);
}

}  // namespace ftimu
