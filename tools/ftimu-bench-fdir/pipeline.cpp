#include "pipeline.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "ftimu/core/estimation/attitude_filter.hpp"
#include "ftimu/sim/flight.hpp"

namespace bench {

using namespace ftimu;

RunResult run_flight(const RunSpec& spec, const Config& config, const Reference* ref,
                     Reference* record, Trace* trace, const Reference* ideal) {
  sim::Flight flight(spec.scenario);
  const int n = flight.imu_count();
  std::array<SampleGate, kMaxImus> gates{SampleGate(config.filter.ingress),
                                         SampleGate(config.filter.ingress),
                                         SampleGate(config.filter.ingress)};
  std::array<AttitudeFilter, kMaxImus> filters{
      AttitudeFilter(config.filter), AttitudeFilter(config.filter), AttitudeFilter(config.filter)};
  std::array<double, kMaxImus> periods{};
  for (int i = 0; i < n; ++i) periods[static_cast<std::size_t>(i)] = 1.0 / flight.unit_rate(i);
  FramePairer pairer(n, config.pairing, std::span<const double>(periods.data(), n));
  FaultTolerantVoter duplex(2, kVoteModes[0], config.fdir);
  FaultTolerantVoter triplex(3, kVoteModes[1], config.fdir);
  FaultTolerantVoter tukf(3, kVoteModes[2], config.fdir);
  std::array<FaultTolerantVoter*, kModes> voters{&duplex, &triplex, &tukf};
  RunResult r;
  // Diagnostics: FTIMU_FDIR_TRACE=<mode 0-2> prints that mode's transitions.
  const char* trace_env = std::getenv("FTIMU_FDIR_TRACE");
  const int trace_mode = trace_env ? std::atoi(trace_env) : -1;
  sim::FlightStep step;
  std::array<std::size_t, kModes> ref_at{};  // cursors into the reference flights
  std::size_t ideal_at = 0;
  if (record)
    for (auto& v : *record) v.reserve(static_cast<std::size_t>(flight.sample_count()) + 1);
  const std::uint8_t duplex_faulty = spec.faulty_mask & 0x3;
  const double warmup = spec.scenario.profile.ground_time + spec.warmup;
  while (flight.next(step)) {
    for (int i = 0; i < n; ++i) {
      if (!step.imu[static_cast<std::size_t>(i)]) continue;
      if (i == spec.withhold_imu && ns_to_seconds(step.truth.t_ns) >= spec.t_fault) continue;
      ImuFrame f;
      f.imu = static_cast<std::uint8_t>(i);
      const auto u = static_cast<std::size_t>(i);
      if (step_frame(gates[u], filters[u], *step.imu[u], f)) pairer.push(f);
    }
    AlignedFrames set;
    while (pairer.pop(step.truth.t_ns, set)) {
      const double t = ns_to_seconds(set.t_ns);
      const bool after = t >= spec.t_fault;
      for (int m = 0; m < kModes; ++m) {
        AlignedFrames s = set;
        if (m == 0) s.frame[2] = nullptr;
        const VotedAttitude& v = voters[static_cast<std::size_t>(m)]->step(s);
        ModeResult& mr = r.mode[static_cast<std::size_t>(m)];
        const std::uint8_t faulty = m == 0 ? duplex_faulty : spec.faulty_mask;
        for (const MonitorEvent& e : voters[static_cast<std::size_t>(m)]->events()) {
          if (e.from == MonitorState::kNormal && e.to == MonitorState::kAlert) ++mr.alerts;
          if (trace_mode == m) {
            const FaultTolerantVoter& vv = *voters[static_cast<std::size_t>(m)];
            const sim::FaultSpec* fault =
                spec.scenario.faults.empty() ? nullptr : &spec.scenario.faults.front();
            const Sensor es = e.sensor == Sensor::kLink ? Sensor::kGyro : e.sensor;
            std::fprintf(
                stderr,
                "TRACE seed %llu prof %d tf %.2f mask %d %s.%s.%s | t %.3f s%d %d->%d imu %d "
                "d=%.4f st=[%.4f %.4f %.4f]\n",
                static_cast<unsigned long long>(spec.scenario.seed),
                static_cast<int>(spec.scenario.profile.kind), spec.t_fault, spec.faulty_mask,
                fault ? to_string(fault->sensor) : "-", fault ? sim::to_string(fault->axis) : "-",
                fault ? sim::to_string(fault->type) : "-", t, static_cast<int>(e.sensor),
                static_cast<int>(e.from), static_cast<int>(e.to), e.imu, vv.disagreement(es),
                vv.isolation_statistic(es, 0), vv.isolation_statistic(es, 1),
                vv.isolation_statistic(es, 2));
          }
        }
        bool any_state = false;
        for (const AutomatonReport& a : v.automata)
          any_state = any_state || a.state != MonitorState::kNormal;
        if (after && any_state && !mr.alerted) mr.alerted = true, mr.t_alert = t - spec.t_fault;
        if (v.faulty.bits() & ~faulty) mr.wrong = true;
        // Early: a declaration before the fault (an IMU isolated, Undecidable, one left,
        // no output); a suspicion alone (an IMU left out in Alert) is not one.
        bool undecided = false;
        for (const AutomatonReport& a : v.automata)
          undecided = undecided || a.state == MonitorState::kUndecidable;
        // (A suspect left out implies two healthy IMUs or more: not "one left".)
        const bool suspicion_only = v.status == OutputStatus::kDegraded && v.faulty.empty() &&
                                    !v.suspected.empty() && !undecided;
        // Nor the first second's `aligning` (filters levelled on the ground until a still
        // window shows their tilt, tilt_check.hpp): degraded, but no fault declared.
        const bool aligning_only =
            v.status == OutputStatus::kDegraded && v.aligning && v.faulty.empty() && !undecided;
        if (!after && (v.faulty.bits() ||
                       (v.status != OutputStatus::kOk && !suspicion_only && !aligning_only)))
          mr.early = true;
        for (const AutomatonReport& a : v.automata)
          mr.undecidable = mr.undecidable || a.state == MonitorState::kUndecidable;
        if (t > warmup && v.status == OutputStatus::kNoValidOutput) mr.no_output = true;
        if (after && faulty && mr.t_isolated < 0.0 && (v.faulty.bits() & faulty) == faulty)
          mr.t_isolated = t - spec.t_fault;
        mr.final_source = static_cast<int>(v.source);
        if (record) (*record)[static_cast<std::size_t>(m)].push_back({set.t_ns, v.euler});
        // The largest Euler-angle displacement so far against a reference run, and its angle,
        // at the reference's set of the same time (every set, with one clock for all).
        auto displacement = [&](const Reference* against, std::size_t& at, double& e_max,
                                int& axis) {
          if (!against) return;
          const auto& rows = (*against)[static_cast<std::size_t>(m)];
          while (at < rows.size() && rows[at].t_ns < set.t_ns) ++at;
          if (!after || at >= rows.size() || rows[at].t_ns != set.t_ns) return;
          const Vec3 d = v.euler - rows[at].euler;
          for (int a = 0; a < 3; ++a) {
            const double e = std::abs(wrap_pi(d[a]));
            if (e > e_max) e_max = e, axis = a;
          }
        };
        displacement(ref, ref_at[static_cast<std::size_t>(m)], mr.e_max, mr.e_axis);
        int ideal_axis = 0;
        if (m == 0) displacement(ideal, ideal_at, mr.e_ideal, ideal_axis);
        if (t > warmup && (after || spec.t_fault > 1e8)) {
          const double e = angle_between(v.q, step.truth.q);
          mr.err_max = std::max(mr.err_max, e);
          mr.err_sq += e * e;
          ++mr.err_n;
        }
        if (m == 0 && trace && spec.trace_angle >= 0) {
          const int a = spec.trace_angle;
          const int fi = (duplex_faulty & 1) ? 0 : 1;
          trace->t.push_back(t);
          trace->voted.push_back(v.euler[a]);
          const ImuFrame* ff = set.frame[static_cast<std::size_t>(fi)];
          const ImuFrame* hf = set.frame[static_cast<std::size_t>(1 - fi)];
          trace->faulty.push_back(ff ? ff->estimate.euler()[a] : NAN);
          trace->healthy.push_back(hf ? hf->estimate.euler()[a] : NAN);
        }
      }
    }
  }
  return r;
}

}  // namespace bench
