#include "ftimu/core/estimation/spike_guard.hpp"

#include <algorithm>

namespace ftimu {

double spike_threshold(const IngressConfig& c, const SpikeGuardState& s, double dt) {
  // σ of a zero-mean Gaussian is √(π/2) ≈ 1.25 times its mean absolute value.
  constexpr double kSigmaPerMean = 1.2533141373155003;
  return std::max(c.spike_angle / dt, c.spike_sigmas * kSigmaPerMean * s.mean_change);
}

void learn_change(const IngressConfig& c, SpikeGuardState& s, double change, double threshold,
                  double dt) {
  // The weight of this sample: its share of the time learned so far, which grows to the
  // time constant and stays there: the running mean of the first spike_learn_time, then
  // a first-order low-pass over time (not samples), so the memory is the same at any rate.
  s.learned_s = std::min(s.learned_s + dt, c.spike_learn_time);
  const double a = std::min(dt / s.learned_s, 1.0);
  s.mean_change += a * (std::min(change, threshold) - s.mean_change);
}

}  // namespace ftimu
