// The single-IMU filter on simulated flights, against the simulator's truth: how
// much of its error is the start-up transient of an unknown gyro bias.
#pragma once

#include "ftimu/core/estimation/filter_config.hpp"
#include "ftimu/sim/profile.hpp"

namespace ftimu::eval {

struct SimFlightsResult {
  int flights = 0;
  double rms_rad = 0.0;  // total attitude error, over every sample from take-off on
  double max_rad = 0.0;
  double rms_after_rad = 0.0;  // the same from `settle_s` after take-off on
};

// `seeds` flights of `kind` (seeds seed0 + 1 .. seed0 + seeds), IMU 1 of each.
// `true_bias_at_start`: the filter starts from the unit's own gyro bias, as an
// at-rest calibration before take-off would give it.
SimFlightsResult evaluate_sim_flights(sim::ProfileKind kind, int seeds, int seed0,
                                      const FilterConfig& config, bool true_bias_at_start,
                                      double settle_s);

}  // namespace ftimu::eval
