#include "ftimu/core/fdir/healthy_spread.hpp"

#include <algorithm>
#include <cmath>

namespace ftimu::detail {

void HealthySpread::learn(const Vec3& x, double dt, double time_constant, double clamp) {
  if (!(dt > 0.0) || !x.allFinite()) return;
  Vec3 sq = x.cwiseAbs2();
  if (clamp > 0.0 && age > 0.0) sq = sq.cwiseMin(clamp * clamp * mean_square);
  age += dt;
  // A running mean until the memory is full, so the first seconds count as much as
  // the later ones (a start in the air has only the startup time to learn from).
  const double g = std::min(1.0, dt / std::min(age, time_constant));
  mean_square += g * (sq - mean_square);
}

Vec3 spread_weights(const HealthySpread& s, double floor, double factor) {
  Vec3 w = Vec3::Ones();
  for (int a = 0; a < 3; ++a) {
    const double band = factor * std::sqrt(s.mean_square[a]);
    if (band > floor) w[a] = floor / band;
  }
  return w;
}

}  // namespace ftimu::detail
