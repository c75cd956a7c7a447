#include "ftimu/io/replay/simulated_set.hpp"

#include "ftimu/core/fdir/imu_filter_set.hpp"

namespace ftimu::io {

SimulatedOutcome run_simulated_set(const sim::Scenario& scenario, const Config& config,
                                   const SimulatedRun& run) {
  sim::Flight flight(scenario);
  const int n = flight.imu_count();
  ImuFilterSet filters(n, config.filter, config.fdir.reconfiguration);
  std::array<double, kMaxImus> periods{};
  for (int i = 0; i < n; ++i) periods[static_cast<std::size_t>(i)] = 1.0 / flight.unit_rate(i);
  FramePairer pairer(n, config.pairing, std::span<const double>(periods.data(), n));
  FaultTolerantVoter voter(n, run.mode, config.fdir);
  sim::FlightStep step;
  while (flight.next(step)) {
    const double t = ns_to_seconds(step.truth.t_ns);
    for (int i = 0; i < n; ++i) {
      const auto& sample = step.imu[static_cast<std::size_t>(i)];
      if (!sample || (run.withhold && run.withhold(i, t))) continue;
      ImuFrame f;
      if (filters.step(i, *sample, f, &voter.output())) pairer.push(f);
    }
    AlignedFrames set;
    while (pairer.pop(step.truth.t_ns, set)) {
      const VotedAttitude& v = voter.step(set);
      if (run.observe) run.observe(set, v, voter, step.truth);
    }
  }
  SimulatedOutcome o;
  for (int i = 0; i < n; ++i) o.ingress[static_cast<std::size_t>(i)] = filters.gate(i).counters();
  return o;
}

}  // namespace ftimu::io
