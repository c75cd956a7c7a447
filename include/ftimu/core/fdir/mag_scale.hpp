// Each magnetometer's scale relative to the others, learned in flight (issue 18: real
// units differ far more than the simulator's).
//
// Why: a magnetometer reads m = s·u + b, u the earth field's direction in its body
// axes, s its scale and b the field of the iron and currents next to it (hard iron).
// The fault monitor compared magnetometers as m / |M_E|, |M_E| the norm each filter
// learned at start-up, which holds b. On the ANSFL straight flight three Xsens DOTs
// read norms of 1.25, 0.78 and 1.08 while a pitch manoeuvre changed their raw readings
// by the same 0.56-0.59: over their norms the changes differed by up to 0.3 |M_E| and
// the magnetometer automaton isolated a healthy unit. A constant b cancels in the
// difference of two readings once the learned offsets hold it; what must be right is
// the scale each reading is divided by, and that shows in how the readings change.
//
// How: per IMU, g_i is the regression of its reading's change (over |M_E|, high-passed
// by removing a running mean of `time_constant` / 20) on the change of the mean of the
// others' compared readings, with an exponential memory of `time_constant` and a prior
// worth 0.05 |M_E| of rms change over that memory: without rotation nothing is
// learned. The prior: the units read in one unit, g0_i = N̄ / N_i (N̄ the geometric
// mean of the norms), when their norms are within a factor kSameUnits of each other,
// which hard iron up to half the field explains; otherwise (µT beside gauss) g0 = 1,
// each over its own norm. The straight flight's DOTs (norms 1.25 / 0.78) are the
// first case, and a flight may show no rotation before the manoeuvre that parts them. The gains of
// a set are scaled to a geometric mean of 1 (the set keeps the mean scale of its norms) and bounded
// to [1/max_ratio, max_ratio]. The monitor compares m / (|M_E| · g_i). The caller learns only while
// the magnetometer automaton is Normal and the pairs agree, and keeps the comparison continuous at
// each update (the offsets move by the change of the compared reading), so learning never steps a
// difference. Pure: no I/O, no clock, fixed sizes.
#pragma once

#include <array>

#include "ftimu/core/estimation/rotation.hpp"
#include "ftimu/core/fdir/imu_set.hpp"

namespace ftimu {

struct MagScaleConfig;

namespace detail {

class MagScaleEstimator {
 public:
  // Learns from the readings `m` (each over its filter's |M_E|) of `imus` (≥ 2, each
  // with a new sample), `dt` s after the previous call.
  // `norm`: each IMU's |M_E| in its own unit.
  void learn(const std::array<Vec3, kMaxImus>& m, const std::array<double, kMaxImus>& norm,
             ImuSet imus, double dt, const MagScaleConfig& cfg);
  // Norms within this factor of each other read in one unit (the prior above).
  static constexpr double kSameUnits = 2.0;
  double gain(int i) const { return unit_[static_cast<std::size_t>(i)].gain; }
  // Ends the high-pass history of IMU i (it left the set, or its filter restarted).
  void forget(int i) { unit_[static_cast<std::size_t>(i)].age = 0.0; }

 private:
  struct Unit {
    double gain = 1.0;
    Vec3 mean = Vec3::Zero();  // running mean of the reading (the high-pass)
    double age = 0.0;          // s of that mean
    double cross = 0.0;        // Σ λ^k ⟨Δ_i, Δ̄⟩ dt
    double power = 0.0;        // Σ λ^k ⟨Δ̄, Δ̄⟩ dt
  };
  std::array<Unit, kMaxImus> unit_{};
};

}  // namespace detail
}  // namespace ftimu
