#include "ftimu/core/fdir/mag_scale.hpp"

#include <algorithm>
#include <cmath>

#include "ftimu/core/fdir/fdir_config.hpp"

namespace ftimu::detail {
namespace {

// The prior g = 1 weighs as much as this rms change (|M_E|) over the whole memory.
constexpr double kPriorChange = 0.05;

}  // namespace

void MagScaleEstimator::learn(const std::array<Vec3, kMaxImus>& m,
                              const std::array<double, kMaxImus>& norm, ImuSet imus, double dt,
                              const MagScaleConfig& cfg) {
  if (!(cfg.time_constant > 0.0) || !(dt > 0.0) || imus.size() < 2) return;
  // The prior gains: one unit for all when the norms allow it.
  double lo = INFINITY, hi = 0.0, log_norm = 0.0;
  for (int i = 0; i < kMaxImus; ++i) {
    if (!imus.contains(i)) continue;
    const double n = norm[static_cast<std::size_t>(i)];
    if (!(n > 0.0) || !std::isfinite(n)) return;
    lo = std::min(lo, n), hi = std::max(hi, n);
    log_norm += std::log(n);
  }
  const double common = std::exp(log_norm / imus.size());
  const bool one_unit = hi <= kSameUnits * lo;
  const double hp = cfg.time_constant / 20.0;
  // Each reading's change from its running mean, over its own current gain (what the
  // monitor compares), and their mean.
  std::array<Vec3, kMaxImus> change{};
  int primed = 0;
  for (int i = 0; i < kMaxImus; ++i) {
    if (!imus.contains(i)) continue;
    Unit& u = unit_[static_cast<std::size_t>(i)];
    const Vec3& z = m[static_cast<std::size_t>(i)];
    if (!z.allFinite()) return;
    u.age += dt;
    u.mean += dt / std::min(u.age, hp) * (z - u.mean);
    change[static_cast<std::size_t>(i)] = z - u.mean;
    primed += u.age >= hp;
  }
  if (primed < 2) return;
  const double keep = std::exp(-dt / cfg.time_constant);
  const double prior = kPriorChange * kPriorChange * cfg.time_constant;
  double log_sum = 0.0;
  int n = 0;
  for (int i = 0; i < kMaxImus; ++i) {
    Unit& u = unit_[static_cast<std::size_t>(i)];
    if (!imus.contains(i) || u.age < hp) continue;
    // The others' mean change, each in the units the monitor compares it in.
    Vec3 others = Vec3::Zero();
    int k = 0;
    for (int j = 0; j < kMaxImus; ++j) {
      const Unit& v = unit_[static_cast<std::size_t>(j)];
      if (j == i || !imus.contains(j) || v.age < hp) continue;
      others += change[static_cast<std::size_t>(j)] / v.gain;
      ++k;
    }
    others /= k;
    u.cross = keep * u.cross + dt * change[static_cast<std::size_t>(i)].dot(others);
    u.power = keep * u.power + dt * others.squaredNorm();
    const double g0 = one_unit ? common / norm[static_cast<std::size_t>(i)] : 1.0;
    u.gain =
        std::clamp((u.cross + prior * g0) / (u.power + prior), 1.0 / cfg.max_ratio, cfg.max_ratio);
    log_sum += std::log(u.gain);
    ++n;
  }
  // The set keeps the mean scale of its norms: geometric mean 1.
  const double mean_gain = std::exp(log_sum / n);
  for (int i = 0; i < kMaxImus; ++i) {
    Unit& u = unit_[static_cast<std::size_t>(i)];
    if (imus.contains(i) && u.age >= hp) u.gain /= mean_gain;
  }
}

}  // namespace ftimu::detail
