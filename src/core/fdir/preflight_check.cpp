// The preflight consistency check (preflight_check.hpp).
#include "ftimu/core/fdir/preflight_check.hpp"

#include <algorithm>
#include <cmath>

#include "ftimu/core/estimation/imu_sample.hpp"
#include "ftimu/core/fdir/fdir_config.hpp"

namespace ftimu::detail {
namespace {

// A running mean over the rest so far, then a low-pass of `window`: a long rest follows
// a part that changes (a vehicle lifted from a steel table) within a window.
void follow(Vec3& mean, const Vec3& x, double& rest, std::int64_t& last_ns, std::int64_t t_ns,
            double window) {
  if (last_ns < 0) {
    mean = x;
  } else {
    const double dt = std::clamp(ns_to_seconds(t_ns - last_ns), 0.0, 1.0);
    rest += dt;
    if (rest > 0.0) mean += std::min(1.0, dt / std::min(window, rest)) * (x - mean);
  }
  last_ns = t_ns;
}

double angle(const Vec3& a, const Vec3& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

// Of the pairs of `imus` beyond their bound (`beyond(i, j)`): the odd one of three, or
// every part of such a pair undecided.
template <class Beyond>
void pairs(ImuSet imus, Beyond beyond, PreflightVerdict& v) {
  ImuSet parted;
  std::array<int, kMaxImus> count{};
  int n = 0;
  for (int i = 0; i < kMaxImus; ++i) {
    if (!imus.contains(i)) continue;
    ++n;
    for (int j = i + 1; j < kMaxImus; ++j) {
      if (!imus.contains(j) || !beyond(i, j)) continue;
      parted.insert(i), parted.insert(j);
      ++count[static_cast<std::size_t>(i)], ++count[static_cast<std::size_t>(j)];
    }
  }
  if (parted.empty()) return;
  // Three, one pair apart from both others and they within: that one (two parts that
  // agree outvote one, as the hardware vote does, but on the static difference only).
  for (int i = 0; i < kMaxImus; ++i) {
    if (n == 3 && count[static_cast<std::size_t>(i)] == 2 && parted.size() == 3) {
      int others = 0;
      for (int j = 0; j < kMaxImus; ++j)
        if (j != i && imus.contains(j)) others += count[static_cast<std::size_t>(j)];
      if (others == 2) {  // each of the two parted from i alone
        v.blamed.insert(i);
        return;
      }
    }
  }
  v.undecided |= parted;
}

}  // namespace

void PreflightCheck::restart() {
  units_ = {};
}

void PreflightCheck::add(int i, std::int64_t t_ns, const Vec3& accel, const Vec3& gyro,
                         const Vec3* mag, const PreflightConfig& cfg) {
  Unit& u = units_[static_cast<std::size_t>(i)];
  std::int64_t last = u.last_ns;
  double rest = u.rest;
  follow(u.accel, accel, u.rest, u.last_ns, t_ns, cfg.window);
  follow(u.gyro, gyro, rest, last, t_ns, cfg.window);
  // A magnetometer at a lower rate than its IMU's frames: over its own samples' times.
  if (mag != nullptr && mag->allFinite())
    follow(u.mag, *mag, u.mag_rest, u.mag_last_ns, t_ns, cfg.window);
}

PreflightVerdict PreflightCheck::judge(Sensor s, ImuSet parts, ImuSet candidates, double gravity,
                                       const PreflightConfig& cfg) const {
  PreflightVerdict v;
  for (int i = 0; i < kMaxImus; ++i) {
    if (!parts.contains(i) && !candidates.contains(i)) continue;
    const Unit& u = units_[static_cast<std::size_t>(i)];
    const bool rested =
        s == Sensor::kMag ? u.mag_rest >= cfg.window && u.mag.norm() > 0.0 : u.rest >= cfg.window;
    if (rested) v.judged.insert(i);
  }
  parts &= v.judged;
  candidates &= v.judged;
  const auto beyond = [&v](double stat, double bound) {
    v.worst = std::max(v.worst, stat / bound);
    return stat > bound;
  };
  const auto unit = [this](int i) -> const Unit& { return units_[static_cast<std::size_t>(i)]; };
  switch (s) {
    case Sensor::kAccel:
      if (!(cfg.accel > 0.0)) break;
      for (int i = 0; i < kMaxImus; ++i)
        if (parts.contains(i) && beyond(std::abs(unit(i).accel.norm() - gravity), cfg.accel))
          v.blamed.insert(i);
      pairs(
          candidates - v.blamed,
          [&](int i, int j) { return beyond((unit(i).accel - unit(j).accel).norm(), cfg.accel); },
          v);
      break;
    case Sensor::kGyro:
      if (!(cfg.gyro > 0.0)) break;
      for (int i = 0; i < kMaxImus; ++i)
        if (parts.contains(i) && beyond(unit(i).gyro.norm(), cfg.gyro)) v.blamed.insert(i);
      break;
    case Sensor::kMag:
      if (!(cfg.mag_angle > 0.0)) break;
      pairs(
          candidates,
          [&](int i, int j) { return beyond(angle(unit(i).mag, unit(j).mag), cfg.mag_angle); }, v);
      break;
    case Sensor::kLink:
      break;
  }
  return v;
}

}  // namespace ftimu::detail
