// Fig. 1 of the paper as one transition function (fdir_automaton.hpp), shared by
// the duplex, triplex-ukf and hardware triplex monitors.
#include "ftimu/core/fdir/fdir_automaton.hpp"

#include <cassert>

namespace ftimu::detail {
namespace {

// Fault: an isolated IMU back in (eqs. 31, 33, 35) once its guard held for the
// probation; the automaton stays in Fault on the others, or goes back to Normal.
void readmit(AutomatonMemory& m, const Evidence& e, const SensorFdirConfig& cfg, Decision& d,
             std::int64_t t) {
  for (int i = 0; i < e.imu_count; ++i) {
    if (!m.faulty.contains(i)) continue;
    auto& probation = m.recover[static_cast<std::size_t>(i)];
    // Without a new sample the probation runs on, on its last verdict.
    const bool ok = e.readmit.contains(i) && (!e.stale.contains(i) || probation.holding());
    if (!probation.update(ok, t, cfg.probation)) continue;
    m.faulty.erase(i);
    probation.reset();
    settle(m, d, t);
    if (m.faulty.empty()) {
      m.alert.reset();
      m.clear.reset();
    }
  }
}

// Rows 1-3 of the table: the IMUs isolated in this step (direct evidence on some
// candidates, or isolation evidence that held for fault_window), and Undecidable where
// direct evidence convicts every candidate.
ImuSet convictions(AutomatonMemory& m, const Evidence& e, const SensorFdirConfig& cfg, Decision& d,
                   std::int64_t t) {
  const int n_active = e.active.size();
  // Isolation evidence counts in Alert and Undecidable, and with IMUs already out
  // while the rest still disagree (the second fault of a double fault).
  const bool isolating = m.state == MonitorState::kAlert || m.state == MonitorState::kUndecidable ||
                         (!m.faulty.empty() && n_active >= 2);
  ImuSet newly;
  for (int i = 0; i < e.imu_count; ++i) {
    const bool ev = isolating && e.vouched.contains(i) && (m.faulty.empty() || e.exceed);
    if (m.isolate[static_cast<std::size_t>(i)].update(ev, t, cfg.fault_window)) newly.insert(i);
  }
  const ImuSet convicted = e.direct & e.active;
  if (convicted.empty() || convicted != e.active || n_active < 2) return newly | convicted;
  // Every candidate shows it: which IMU is at fault is not known.
  if (m.state != MonitorState::kUndecidable && m.faulty.empty()) {
    if (m.state == MonitorState::kNormal) enter(m, d, MonitorState::kAlert, 0, t);
    enter(m, d, MonitorState::kUndecidable, 0, t);
    m.clear.reset();
  }
  return newly;
}

// Fault on each IMU of `newly` (through Alert from Normal), one transition each.
void isolate(AutomatonMemory& m, const Evidence& e, ImuSet newly, Decision& d, std::int64_t t) {
  if (m.state == MonitorState::kNormal) enter(m, d, MonitorState::kAlert, 0, t);
  for (int i = 0; i < e.imu_count; ++i) {
    if (!newly.contains(i)) continue;
    m.faulty.insert(i);
    m.isolate[static_cast<std::size_t>(i)].reset();
    m.recover[static_cast<std::size_t>(i)].reset();
    enter(m, d, MonitorState::kFault, i + 1, t);
  }
  m.alert.reset();
  m.clear.reset();
  m.both.reset();
}

}  // namespace

bool Persistence::update(bool cond, std::int64_t t_ns, double window_s) {
  if (!cond) {
    since_ns = -1;
    return false;
  }
  if (since_ns < 0) since_ns = t_ns;
  return t_ns - since_ns >= seconds_to_ns(window_s);
}

void enter(AutomatonMemory& m, Decision& d, MonitorState to, int imu, std::int64_t t_ns) {
  assert(d.count < Decision::kMax);
  if (d.count < Decision::kMax)
    d.transitions[static_cast<std::size_t>(d.count++)] = {m.state, to, imu, m.faulty};
  m.state = to;
  if (to == MonitorState::kAlert) m.alert_since_ns = t_ns;
  if (to == MonitorState::kUndecidable) m.retry_ns = t_ns;
}

// The table, row by row (δ_Z1 alert, δ_Z2 clear, δ_Z3 fault, δ_Z4 recover thresholds):
//   from          guard                                                  to
//   any           direct evidence on some, not all, candidates          Fault, them isolated
//   any but Und.  direct evidence on every candidate (≥ 2), none out    Undecidable (ours)
//   Alert, Und.,  isolation evidence on i (32-35) for fault_window      Fault, i isolated
//   or isolated   (with IMUs out: while the rest still exceed δ_Z1)
//   Normal        disagreement > δ_Z1 for alert_window (24-29)          Alert
//   Alert, Und.   disagreement ≤ δ_Z2 for clear_window, no direct ev.   Normal, or Fault
//                                                                        on those still out
//   Fault         a tie of the rest (hardware vote of two) for           Undecidable, those
//                 fault_window                                           out kept out
//   Alert         every candidate unexplained for fault_window, or
//                 undecidable_after in Alert                             Undecidable (ours)
//   Undecidable   undecidable_retry since the last test                  (a fresh test window)
//   Fault, Und.   re-admission guard on i for probation (31, 33, 35)     i back: Normal, or
//   with i out                                                           Fault on the others
void settle(AutomatonMemory& m, Decision& d, std::int64_t t_ns) {
  if (!m.faulty.empty())
    enter(m, d, MonitorState::kFault, m.faulty.lowest() + 1, t_ns);
  else
    enter(m, d, MonitorState::kNormal, 0, t_ns);
}

Decision next(AutomatonMemory& m, const Evidence& e, const SensorFdirConfig& cfg,
              const AutomatonTiming& timing, std::int64_t t) {
  Decision d;
  const ImuSet newly = convictions(m, e, cfg, d, t);
  if (!newly.empty()) {
    isolate(m, e, newly, d, t);
    return d;
  }
  const bool convicted = !(e.direct & e.active).empty();
  switch (m.state) {
    case MonitorState::kNormal:
      if (m.alert.update(e.exceed, t, cfg.alert_window)) {
        enter(m, d, MonitorState::kAlert, 0, t);
        m.clear.reset();
        m.both.reset();
      }
      break;
    case MonitorState::kAlert:
    case MonitorState::kUndecidable:
      // A tie with IMUs out (hardware voting): those can come back meanwhile.
      if (!m.faulty.empty()) readmit(m, e, cfg, d, t);
      if (d.count > 0) break;
      // Agreement clears only without direct evidence: IMUs frozen alike agree, and
      // clearing them cycled Normal → Alert → Undecidable → Normal at every sample.
      if (m.clear.update(e.within && !convicted, t, cfg.clear_window)) {
        settle(m, d, t);
        m.alert.reset();
        for (auto& p : m.isolate) p.reset();
      } else if (m.state == MonitorState::kAlert) {
        const bool both = m.both.update(e.all_high, t, cfg.fault_window);
        if (both || t - m.alert_since_ns >= seconds_to_ns(timing.undecidable_after))
          enter(m, d, MonitorState::kUndecidable, 0, t);
      } else if (t - m.retry_ns >= seconds_to_ns(timing.undecidable_retry)) {
        d.restart_isolation = true;
        for (auto& p : m.isolate) p.reset();
        m.retry_ns = t;
      }
      break;
    case MonitorState::kFault:
      if (m.both.update(e.tie, t, cfg.fault_window)) {
        enter(m, d, MonitorState::kUndecidable, 0, t);
        m.clear.reset();
      } else {
        readmit(m, e, cfg, d, t);
      }
      break;
  }
  return d;
}

}  // namespace ftimu::detail
