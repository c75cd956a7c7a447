// Automata A, G, M on the filters (paper Fig. 1, eqs. 24-35): duplex, and
// triplex-ukf, where isolation against each IMU's own UKF lets a double fault,
// even a simultaneous one, leave the healthy IMU in charge.
#include <algorithm>
#include <bit>
#include <cmath>

#include "ftimu/core/voter.hpp"

namespace ftimu {
namespace {

int lowest_bit(std::uint8_t m) {
  return m ? std::countr_zero(static_cast<unsigned>(m)) : -1;
}

}  // namespace

// With two candidates, each one's change along the direction in which the two part;
// with more, each one's own change (eqs. 32-35).
std::array<double, kMaxImus> FaultTolerantVoter::isolation_statistics(
    const std::array<Vec3, kMaxImus>& delta, std::uint8_t active) const {
  std::array<double, kMaxImus> st{};
  if (std::popcount(active) == 2) {
    const int i0 = lowest_bit(active),
              i1 = lowest_bit(static_cast<std::uint8_t>(active & (active - 1)));
    const Vec3 apart = delta[static_cast<std::size_t>(i0)] - delta[static_cast<std::size_t>(i1)];
    const double n = apart.norm();
    for (int i : {i0, i1})
      st[static_cast<std::size_t>(i)] =
          n > 1e-12 ? std::abs(delta[static_cast<std::size_t>(i)].dot(apart) / n)
                    : delta[static_cast<std::size_t>(i)].norm();
  } else {
    for (int i = 0; i < imu_count_; ++i)
      if (active >> i & 1)
        st[static_cast<std::size_t>(i)] = delta[static_cast<std::size_t>(i)].norm();
  }
  return st;
}

// The residual baselines of `s` move to the current residuals of `imus`, at both time
// scales (the gyro's: its accelerometer witness).
void FaultTolerantVoter::follow_baselines(Sensor s, std::uint8_t imus) {
  for (int i = 0; i < imu_count_; ++i) {
    if (!(imus >> i & 1)) continue;
    for (detail::ResidualPath& r : ch_[static_cast<std::size_t>(i)].res) {
      if (s == Sensor::kAccel) r.accel_base = r.accel, r.raw_base = r.raw;
      if (s == Sensor::kMag) r.mag_base = r.mag;
      if (s == Sensor::kGyro) r.gyro_accel_base = r.accel;
    }
  }
}

// The isolation test of `s` starts afresh for `imus` from their current readings: the
// baselines follow them, and the gyro's open-loop magnetometer prediction starts from
// the measured field (low-passed, as the fast residual is).
void FaultTolerantVoter::restart_isolation(Sensor s, std::uint8_t imus) {
  follow_baselines(s, imus);
  if (s != Sensor::kGyro) return;
  for (int i = 0; i < imu_count_; ++i) {
    if (!(imus >> i & 1)) continue;
    detail::ImuChannel& c = ch_[static_cast<std::size_t>(i)];
    c.gyro_mag_pred += c.res[0].gyro;
    for (detail::ResidualPath& r : c.res) r.gyro.setZero();
  }
}

// Isolation statistic (eqs. 32-35): the change of each IMU's residual since the IMUs
// last agreed; with two candidates, its component along the direction in which their
// residuals part, so a change common to both (linear acceleration, a common magnetic
// disturbance) counts against neither. Each in units of the IMU's own healthy spread
// (healthy_spread.hpp): it counts against the thresholds only beyond spread.factor
// healthy σ of that residual over a test window, so vibration never isolates a unit.
int FaultTolerantVoter::path_statistics(Sensor s, std::uint8_t active, int path,
                                        ModelStatistics& by_model) const {
  const auto p = static_cast<std::size_t>(path);
  auto residual = [&](int i) -> const detail::ResidualPath& {
    return ch_[static_cast<std::size_t>(i)].res[p];
  };
  std::array<Vec3, kMaxImus> w;  // per-axis weights of each IMU's residual
  for (int i = 0; i < imu_count_; ++i)
    w[static_cast<std::size_t>(i)] = isolation_weights(s, i, path);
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
  bool without_mag = false;  // a candidate whose gyro has no magnetometer witness
  for (int i = 0; i < imu_count_; ++i)
    without_mag =
        without_mag || ((active >> i & 1) && !ch_[static_cast<std::size_t>(i)].gyro_pred_valid);
  if (s == Sensor::kGyro && without_mag) {
    // Without a magnetometer the gyro's witness is silent; a second one stands in, each
    // in ≈ rad: the accelerometer (its filter's gravity residual since the gyros agreed,
    // parting as the two filters' tilts part). The larger of the two counts. Not used
    // beside a magnetometer: in a multirotor's manoeuvre the gravity residual carries the
    // linear acceleration, which the magnetometer's earth-fixed field does not.
    std::array<Vec3, kMaxImus> tilt;
    tilt.fill(Vec3::Zero());
    for (int i = 0; i < imu_count_; ++i)
      if (ch_[static_cast<std::size_t>(i)].res_valid)
        tilt[static_cast<std::size_t>(i)] =
            (residual(i).accel - residual(i).gyro_accel_base).cwiseProduct(tilt_weights(i, path)) /
            kStandardGravity;
    const std::array<double, kMaxImus> by_tilt = isolation_statistics(tilt, active);
    for (int i = 0; i < imu_count_; ++i) {
      const auto k = static_cast<std::size_t>(i);
      by_model[0][k] = std::max(by_model[0][k], by_tilt[k]);
    }
  }
  return models;
}

void FaultTolerantVoter::step_duplex_like(Sensor s) {
  const int z = static_cast<int>(s);
  detail::SensorAutomaton& a = automata_[static_cast<std::size_t>(z)];
  const SensorFdirConfig& cfg = detail::sensor_config(config_, s);
  const std::int64_t t = t_ns_;
  // Candidates: IMUs with a usable frame now, not isolated by this automaton.
  const std::uint8_t usable = usable_mask();
  const std::uint8_t active = usable & static_cast<std::uint8_t>(~a.faulty);
  const int n_active = std::popcount(active);

  // Per-IMU evidence that needs no second IMU: exact repeats (frozen, zero) and,
  // for the magnetometer, the field norm (eq. 30).
  std::uint8_t direct = 0;
  bool fresh = true;  // magnetometer: every active IMU has a new sample
  for (int i = 0; i < imu_count_; ++i) {
    if (!(usable >> i & 1)) continue;
    const detail::ImuChannel& c = ch_[static_cast<std::size_t>(i)];
    const bool stuck = s == Sensor::kAccel  ? c.accel_stuck
                       : s == Sensor::kGyro ? c.gyro_stuck
                                            : c.mag_stuck;
    // Eq. 30 only once the magnetometers disagree (not in Normal): a field-norm
    // change that both IMUs see alike (motor currents, a nearby magnet) never
    // isolates one of them.
    const bool norm_bad =
        s == Sensor::kMag && a.state != MonitorState::kNormal && c.mag_norm_bad.since_ns >= 0 &&
        t - c.mag_norm_bad.since_ns >= seconds_to_ns(config_.mag.norm_fault_window);
    if (stuck || norm_bad) direct |= static_cast<std::uint8_t>(1u << i);
    if (s == Sensor::kMag && (active >> i & 1) && !c.frame.sample.mag_valid) fresh = false;
  }

  // Eqs. 24-29: the largest pairwise distance of the offset-free readings, less the
  // part tolerance that grows with the reading (pair_disagreement).
  update_pairs(s, usable);
  double d = 0.0;
  if (fresh) {
    for (int i = 0; i < imu_count_; ++i)
      for (int j = i + 1; j < imu_count_; ++j)
        if ((active >> i & 1) && (active >> j & 1)) d = std::max(d, pair_disagreement(s, i, j));
    a.disagreement = d;
  }
  const bool exceed = n_active >= 2 && a.disagreement > cfg.alert_threshold;
  const bool within = n_active < 2 || a.disagreement <= cfg.clear_threshold;

  // Each IMU's statistic under each model of the sensor (path_statistics): one for gyro
  // and magnetometer, three for the accelerometer. At both time scales where the
  // healthy spread weighs the fast residuals down (a vibrating airframe), the larger of
  // the two counting: a fault shows in either, a healthy IMU is quiet in both. a.statistic: the
  // smallest over the models, so an IMU counts against itself only as far as no model explains its
  // reading.
  ModelStatistics by_model{};
  const int models = path_statistics(s, active, 0, by_model);
  bool vibrating = false;  // the spread weighs some candidate's fast residual down
  for (int i = 0; i < imu_count_; ++i)
    if (active >> i & 1)
      vibrating = vibrating || isolation_weights(s, i, 0).minCoeff() < 1.0 ||
                  (s == Sensor::kGyro && tilt_weights(i, 0).minCoeff() < 1.0);
  if (vibrating) {
    ModelStatistics slow{};
    path_statistics(s, active, 1, slow);
    for (int m = 0; m < models; ++m)
      for (int i = 0; i < imu_count_; ++i) {
        double& x = by_model[static_cast<std::size_t>(m)][static_cast<std::size_t>(i)];
        x = std::max(x, slow[static_cast<std::size_t>(m)][static_cast<std::size_t>(i)]);
      }
  }
  for (int i = 0; i < imu_count_; ++i) {
    const auto k = static_cast<std::size_t>(i);
    a.statistic[k] = by_model[0][k];
    for (int m = 1; m < models; ++m)
      a.statistic[k] = std::min(a.statistic[k], by_model[static_cast<std::size_t>(m)][k]);
  }

  // Baselines follow while the IMUs agree; they freeze the moment they part.
  a.agreeing =
      in_startup() || (within && (a.state == MonitorState::kNormal || (a.faulty && !exceed)));
  if (a.agreeing) {
    follow_baselines(s, active);
    learn_residual_spreads(s, active);
  }
  learn_pair_spreads(s, active);

  if (in_startup()) {
    // Learning only: offsets, references and baselines settle before any verdict.
    a.agreeing = true;
    return;
  }

  // Isolation evidence on IMU i (eqs. 32-35): no model explains it (a.statistic beyond
  // δ_Z3) while another candidate j stays below δ_Z4 under some model (j vouches), and
  // no model relative to the moment they agreed (0, 1) finds j worse than i by more than
  // δ_Z3. The IMUs share one motion, so a model that points the other way is a reason to
  // wait: without that check, a drift that cancelled the gravity model's error of a
  // sustained pitch made the faulty IMU look explained and the healthy one was isolated
  // (the rigid-body model had the faulty one 2 m/s² worse). The unaccelerated model (2)
  // explains but never speaks against: it fails in every manoeuvre by design.
  std::uint8_t evidence = 0;
  bool all_high = n_active >= 2;
  for (int i = 0; i < imu_count_; ++i) {
    if (!(active >> i & 1)) continue;
    const auto ki = static_cast<std::size_t>(i);
    const bool unexplained = a.statistic[ki] > cfg.fault_threshold;
    if (!unexplained) all_high = false;
    bool vouched = false;
    for (int j = 0; j < imu_count_ && unexplained && !vouched; ++j) {
      const auto kj = static_cast<std::size_t>(j);
      if (j == i || !(active >> j & 1) || a.statistic[kj] > cfg.recover_threshold) continue;
      bool none_against = true;
      for (int m = 0; m < std::min(models, 2); ++m) {
        const auto& sm = by_model[static_cast<std::size_t>(m)];
        none_against = none_against && sm[kj] - sm[ki] <= cfg.fault_threshold;
      }
      vouched = none_against;
    }
    if (vouched) evidence |= static_cast<std::uint8_t>(1u << i);
  }

  const MonitorState st = a.state;
  const bool isolating = st == MonitorState::kAlert || st == MonitorState::kUndecidable ||
                         (a.faulty != 0 && n_active >= 2);
  std::uint8_t newly = 0;
  for (int i = 0; i < imu_count_; ++i) {
    // With IMUs already isolated, the remaining ones isolate only while they disagree.
    const bool ev = isolating && (evidence >> i & 1) && (a.faulty == 0 || exceed);
    if (a.isolate[static_cast<std::size_t>(i)].update(ev, t, cfg.fault_window))
      newly |= static_cast<std::uint8_t>(1u << i);
  }
  // Direct evidence isolates at once, unless every candidate shows it (then which
  // IMU is at fault is not known).
  if (direct & active) {
    if ((direct & active) == active && n_active >= 2) {
      if (st != MonitorState::kUndecidable && !a.faulty) {
        if (st == MonitorState::kNormal) set_state(a, s, MonitorState::kAlert, 0);
        set_state(a, s, MonitorState::kUndecidable, 0);
        a.clear.reset();
      }
    } else {
      newly |= direct & active;
    }
  }
  if (newly) {
    if (a.state == MonitorState::kNormal) set_state(a, s, MonitorState::kAlert, 0);
    for (int i = 0; i < imu_count_; ++i) {
      if (!(newly >> i & 1)) continue;
      a.faulty |= static_cast<std::uint8_t>(1u << i);
      a.isolate[static_cast<std::size_t>(i)].reset();
      a.recover[static_cast<std::size_t>(i)].reset();
      set_state(a, s, fault_on(lowest_bit(a.faulty)), i + 1);
    }
    a.alert.reset();
    a.clear.reset();
    a.both.reset();
    return;
  }

  switch (a.state) {
    case MonitorState::kNormal:
      if (a.alert.update(exceed, t, cfg.alert_window)) {
        set_state(a, s, MonitorState::kAlert, 0);
        a.alert_since_ns = t;
        a.clear.reset();
        a.both.reset();
      }
      break;
    case MonitorState::kAlert:
    case MonitorState::kUndecidable: {
      // Agreement clears the alert only without direct evidence: IMUs frozen alike
      // agree, and clearing them made the automaton cycle Normal → Alert →
      // Undecidable → Normal at every sample (an event flood, a state that flickers).
      if (a.clear.update(within && !(direct & active), t, cfg.clear_window)) {
        set_state(a, s, MonitorState::kNormal, 0);
        a.alert.reset();
        for (auto& p : a.isolate) p.reset();
        break;
      }
      if (a.state == MonitorState::kAlert) {
        const bool both = a.both.update(all_high, t, cfg.fault_window);
        if (both || t - a.alert_since_ns >= seconds_to_ns(config_.undecidable_after))
          set_state(a, s, MonitorState::kUndecidable, 0);
      } else if (t - a.retry_ns >= seconds_to_ns(config_.undecidable_retry)) {
        restart_isolation(s, active);
        for (auto& p : a.isolate) p.reset();
        a.retry_ns = t;
      }
      break;
    }
    default: {
      // Fault on some IMUs: re-admission after probation (eqs. 31, 33, 35) once the
      // recovered IMU agrees again with a healthy one and so does its attitude.
      for (int i = 0; i < imu_count_; ++i) {
        if (!(a.faulty >> i & 1)) continue;
        bool ok = (usable >> i & 1) && !(direct >> i & 1) && readmittable(i);
        if (s == Sensor::kMag) ok = ok && ch_[static_cast<std::size_t>(i)].mag_norm_ok;
        double di = 0.0;
        int others = 0;
        for (int j = 0; j < imu_count_; ++j) {
          if (j == i || !(active >> j & 1)) continue;
          di = std::max(di, pair_disagreement(s, i, j));
          ++others;
        }
        if (others > 0) ok = ok && di <= cfg.clear_threshold;
        if (s == Sensor::kMag && !ch_[static_cast<std::size_t>(i)].frame.sample.mag_valid) {
          // No new sample: keep the probation running on the last verdict.
          ok = a.recover[static_cast<std::size_t>(i)].holding() && ok;
        }
        if (a.recover[static_cast<std::size_t>(i)].update(ok, t, cfg.probation)) {
          a.faulty &= static_cast<std::uint8_t>(~(1u << i));
          a.recover[static_cast<std::size_t>(i)].reset();
          const MonitorState to = a.faulty ? fault_on(lowest_bit(a.faulty)) : MonitorState::kNormal;
          set_state(a, s, to, a.faulty ? lowest_bit(a.faulty) + 1 : 0);
          if (!a.faulty) {
            a.alert.reset();
            a.clear.reset();
          }
        }
      }
      break;
    }
  }
}

}  // namespace ftimu
