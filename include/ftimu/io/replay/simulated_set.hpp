// A simulated flight (sim::Flight) voted set by set through the same core as
// ftimu-replay and ftimud: each IMU's ingress gate and filter with the voter's feeds
// (ImuFilterSet), the FramePairer and the FaultTolerantVoter. What the tests of the
// fault monitor and the availability benchmark fly; recorded flights go through
// run_recorded_set (recorded_flight.hpp), the benchmark of the paper's tables through
// its own pipeline, which runs three voters on one set of filters.
#pragma once

#include <array>
#include <functional>

#include "ftimu/core/config/config.hpp"
#include "ftimu/core/fdir/voter.hpp"
#include "ftimu/sim/flight.hpp"

namespace ftimu::io {

struct SimulatedRun {
  VoteMode mode = VoteMode::kDuplex;  // over all of the scenario's IMUs
  // Whether IMU i's sample at time t (s) is left out, as if its link were lost.
  std::function<bool(int imu, double t)> withhold;
  // After every voter step, with the truth of the flight step it was voted in.
  std::function<void(const AlignedFrames&, const VotedAttitude&, const FaultTolerantVoter&,
                     const sim::TruthState&)>
      observe;
};

struct SimulatedOutcome {
  std::array<IngressCounters, kMaxImus> ingress{};  // each IMU's gate at the end
};

// Throws std::invalid_argument for an invalid scenario (sim::Flight).
SimulatedOutcome run_simulated_set(const sim::Scenario& scenario, const Config& config,
                                   const SimulatedRun& run);

}  // namespace ftimu::io
