// One reading of one IMU, in the units of CONVENTIONS.md.
#pragma once

#include <cmath>
#include <cstdint>

#include "ftimu/core/estimation/rotation.hpp"

namespace ftimu {

struct ImuSample {
  std::int64_t t_ns = 0;      // CLOCK_MONOTONIC (daemon) or log time (replay), nanoseconds
  Vec3 accel = Vec3::Zero();  // specific force, body FRD, m/s²
  Vec3 gyro = Vec3::Zero();   // body rates p, q, r, rad/s
  Vec3 mag = Vec3::Zero();    // magnetic field, body FRD, any unit (see CONVENTIONS.md)
  bool mag_valid = false;     // false: no new magnetometer sample in this row
};

// Rounded half away from zero, as std::llround, but inline: the voter converts its
// configured windows on every step, and the libm call cost more than the comparison
// it feeds. For |x| < 2^62 truncation is exact and so is x − trunc(x); beyond that
// (and for NaN) llround itself decides.
inline std::int64_t seconds_to_ns(double s) {
  const double x = s * 1e9;
  if (!(std::abs(x) < 0x1p62)) return static_cast<std::int64_t>(std::llround(x));
  std::int64_t i = static_cast<std::int64_t>(x);
  const double frac = x - static_cast<double>(i);
  if (frac >= 0.5) ++i;
  if (frac <= -0.5) --i;
  return i;
}
inline double ns_to_seconds(std::int64_t ns) {
  return static_cast<double>(ns) * 1e-9;
}

}  // namespace ftimu
