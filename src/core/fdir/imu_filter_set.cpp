#include "ftimu/core/fdir/imu_filter_set.hpp"

namespace ftimu {

void apply_seed(AttitudeFilter& filter, const FilterSeed& seed, std::uint32_t& applied) {
  if (seed.generation == applied) return;
  applied = seed.generation;
  if (seed.generation == 0 || !filter.initialized()) return;
  filter.seed(seed.t_ns, seed.q, seed.sigma);
}

ImuFilterSet::ImuFilterSet(int imu_count, const FilterConfig& filter,
                           const ReconfigurationConfig& feeds)
    : n_(imu_count),
      max_source_age_s_(feeds.max_source_age),
      gates_{SampleGate(filter.ingress), SampleGate(filter.ingress), SampleGate(filter.ingress)},
      filters_{AttitudeFilter(filter), AttitudeFilter(filter), AttitudeFilter(filter)} {}

bool ImuFilterSet::step(int k, const ImuSample& sample, ImuFrame& frame,
                        const VotedAttitude* voted) {
  const auto u = static_cast<std::size_t>(k);
  frame.imu = static_cast<std::uint8_t>(k);
  FeedInput feed;
  if (voted) apply_seed(filters_[u], voted->feeds[u].seed, seeded_[u]);
  if (voted) {
    feed.feeds = &voted->feeds[u];
    feed.latest = std::span<const SourceSample>(latest_.data(), static_cast<std::size_t>(n_));
    feed.feeder = &feeders_[u];
    feed.max_source_age_s = max_source_age_s_;
  }
  if (!step_frame(gates_[u], filters_[u], sample, frame, voted ? &feed : nullptr)) return false;
  note_source(latest_[u], frame.sample);
  return true;
}

}  // namespace ftimu
