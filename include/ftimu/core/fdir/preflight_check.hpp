// The preflight consistency check (issue 18, item 5): what each IMU reads while the
// vehicle stands still, against what a healthy part of its type reads there and what two
// such parts can differ by.
//
// Why: the monitor learns the static difference of two healthy parts (scale, bias,
// mounting) as an offset and removes it before eqs. 24-29. A part that is wrong from
// power-on (an accelerometer 0.3 g off, a gyro 0.5 rad/s off, a board rotation mis-set)
// was learned away in the same start-up window: replayed on a simulated flight, each of
// those was silent for the whole flight. At rest each IMU's reading is what physics says
// it must be, up to its part's tolerance: the accelerometer's norm is gravity, the gyro
// reads its own turn-on bias, two magnetometers see one field. Beyond those bounds the
// difference is a fault, reported, never learned. Flight stacks make the same check
// before arming (PX4: accelerometers within 0.7 m/s^2, gyros within 0.25 rad/s, field
// directions within an angle, on calibrated parts; our bounds are for uncalibrated ones).
//
// How: per IMU, running means of the raw accelerometer, gyro and magnetometer while the
// vehicle is still (then low-passes of `window`), restarted when it moves. judge():
// - per part: |‖ā_i‖ − g| > accel, ‖ω̄_i‖ > gyro: that part is wrong, on its own;
// - per pair of the other candidates: ‖ā_i − ā_j‖ > accel, the angle of m̄_i and m̄_j >
//   mag_angle. Of three, one beyond both others while they agree is the wrong one;
//   otherwise (two, or no odd one out) which part is wrong is not known: undecided.
// Pure: no I/O, no clock, fixed sizes.
#pragma once

#include <array>
#include <cstdint>

#include "ftimu/core/estimation/rotation.hpp"
#include "ftimu/core/fdir/imu_set.hpp"
#include "ftimu/core/fdir/sensor.hpp"

namespace ftimu {

struct PreflightConfig;

namespace detail {

// One sensor's verdict at rest.
struct PreflightVerdict {
  ImuSet blamed;       // parts out of bounds: on their own, or the odd one of three
  ImuSet undecided;    // parts beyond the bound of a pair, none of them the odd one
  ImuSet judged;       // parts with `window` of rest (and, for the magnetometer, a field)
  double worst = 0.0;  // the largest statistic over its bound (> 1: a part failed)
  bool any() const { return !blamed.empty() || !undecided.empty(); }
};

class PreflightCheck {
 public:
  // The vehicle moved: the means start again at its next rest.
  void restart();
  // One still sample of IMU i, stamped `t_ns` (`mag` null without a new magnetometer
  // sample).
  void add(int i, std::int64_t t_ns, const Vec3& accel, const Vec3& gyro, const Vec3* mag,
           const PreflightConfig& cfg);
  // Seconds of rest IMU i's means cover.
  double rest(int i) const { return units_[static_cast<std::size_t>(i)].rest; }
  // The verdict on sensor `s` (accel, gyro or mag): each of `parts` on its own, and the
  // pairs of `candidates` (those of an automaton's comparison: an isolated part is no
  // longer compared), each part with at least `window` of rest; `gravity`: the
  // filters' |g|, m/s^2.
  PreflightVerdict judge(Sensor s, ImuSet parts, ImuSet candidates, double gravity,
                         const PreflightConfig& cfg) const;

 private:
  struct Unit {
    Vec3 accel = Vec3::Zero(), gyro = Vec3::Zero(), mag = Vec3::Zero();
    double rest = 0.0, mag_rest = 0.0;            // s covered by the means
    std::int64_t last_ns = -1, mag_last_ns = -1;  // the latest sample's stamp (-1: none)
  };
  std::array<Unit, kMaxImus> units_{};
};

}  // namespace detail
}  // namespace ftimu
