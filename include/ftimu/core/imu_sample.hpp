// One reading of one IMU, in the units of CONVENTIONS.md.
#pragma once

#include <cstdint>

#include "ftimu/core/rotation.hpp"

namespace ftimu {

struct ImuSample {
  std::int64_t t_ns = 0;  // CLOCK_MONOTONIC (daemon) or log time (replay), nanoseconds
  Vec3 accel = Vec3::Zero();  // specific force, body FRD, m/s²
  Vec3 gyro = Vec3::Zero();   // body rates p, q, r, rad/s
  Vec3 mag = Vec3::Zero();    // magnetic field, body FRD, any unit (see CONVENTIONS.md)
  bool mag_valid = false;     // false: no new magnetometer sample in this row
};

inline std::int64_t seconds_to_ns(double s) { return static_cast<std::int64_t>(std::llround(s * 1e9)); }
inline double ns_to_seconds(std::int64_t ns) { return static_cast<double>(ns) * 1e-9; }

}  // namespace ftimu
