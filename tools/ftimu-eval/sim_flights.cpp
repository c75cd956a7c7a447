#include "sim_flights.hpp"

#include <algorithm>
#include <cmath>

#include "ftimu/core/estimation/attitude_filter.hpp"
#include "ftimu/sim/flight.hpp"

namespace ftimu::eval {

SimFlightsResult evaluate_sim_flights(sim::ProfileKind kind, int seeds, int seed0,
                                      const FilterConfig& config, bool true_bias_at_start,
                                      double settle_s) {
  SimFlightsResult out;
  double sum2 = 0.0, sum2_after = 0.0;
  long n = 0, n_after = 0;
  for (int k = 1; k <= seeds; ++k) {
    sim::Scenario scenario;
    scenario.imus = 1;
    scenario.seed = static_cast<std::uint64_t>(seed0 + k);
    scenario.profile.kind = kind;
    sim::Flight flight(scenario);
    // The error counts from take-off: standing still on the ground is the easy part.
    const double take_off = flight.scenario().profile.ground_time;
    AttitudeFilter filter(config);
    sim::FlightStep step;
    while (flight.next(step)) {
      if (!step.imu[0]) continue;
      const bool starting = !filter.initialized();
      const AttitudeEstimate& e = filter.step(*step.imu[0]);
      if (starting && filter.initialized() && true_bias_at_start)
        filter.reset(step.imu[0]->t_ns, e.q, flight.imu_model(0).gyro_bias(), e.mag_reference);
      const double t = ns_to_seconds(step.truth.t_ns) - take_off;
      if (!filter.initialized() || t < 0.0) continue;
      const double a = angle_between(filter.estimate().q, step.truth.q);
      sum2 += a * a;
      ++n;
      out.max_rad = std::max(out.max_rad, a);
      if (t >= settle_s) {
        sum2_after += a * a;
        ++n_after;
      }
    }
    ++out.flights;
  }
  out.rms_rad = n ? std::sqrt(sum2 / static_cast<double>(n)) : NAN;
  out.rms_after_rad = n_after ? std::sqrt(sum2_after / static_cast<double>(n_after)) : NAN;
  return out;
}

}  // namespace ftimu::eval
