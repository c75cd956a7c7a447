// The IMUs' ingress gates and filters as one set stepped in one thread, with the
// voter's feeds applied (sensor_feed.hpp): what the replay, the benchmarks and the
// tests run. The daemon runs the same step_frame per IMU in its reader threads, the
// newest samples exchanged through lock-free slots (io/daemon/source_slots.hpp).
#pragma once

#include <array>

#include "ftimu/core/estimation/attitude_filter.hpp"
#include "ftimu/core/estimation/sample_gate.hpp"
#include "ftimu/core/fdir/fdir_config.hpp"
#include "ftimu/core/fdir/fdir_types.hpp"

namespace ftimu {

// Starts `filter` from the voter's seed (sensor_feed.hpp) when it is a new one (its
// generation differs from `applied`, which it updates): the step the replay and the
// daemon's reader threads both take before a sample.
void apply_seed(AttitudeFilter& filter, const FilterSeed& seed, std::uint32_t& applied);

class ImuFilterSet {
 public:
  ImuFilterSet(int imu_count, const FilterConfig& filter, const ReconfigurationConfig& feeds);

  // IMU k's sample through its gate and filter into `frame` (its `imu` set to k), the
  // filter fed as `voted` says (the voter's last output; null: every filter on its own
  // sensors). False: the gate refused the sample (step_frame).
  bool step(int k, const ImuSample& sample, ImuFrame& frame, const VotedAttitude* voted);

  int imu_count() const { return n_; }
  AttitudeFilter& filter(int k) { return filters_[static_cast<std::size_t>(k)]; }
  SampleGate& gate(int k) { return gates_[static_cast<std::size_t>(k)]; }
  const SampleGate& gate(int k) const { return gates_[static_cast<std::size_t>(k)]; }

 private:
  int n_;
  double max_source_age_s_;
  std::array<SampleGate, kMaxImus> gates_;
  std::array<AttitudeFilter, kMaxImus> filters_;
  std::array<SensorFeeder, kMaxImus> feeders_{};
  std::array<SourceSample, kMaxImus> latest_{};
  std::array<std::uint32_t, kMaxImus> seeded_{};  // the generation of the last seed applied
};

}  // namespace ftimu
