// A second IMU made from a recording of one: the recorded samples pass through the
// simulator's sensor-error model (imu_model.hpp) with the unit's own seed — scale
// factors, cross-axis terms, mounting rotation, biases, hard iron, white noise and
// bias random walk, drawn as ImuModel draws them. The recording's own errors and
// its motion, vibration and magnetic disturbances stay in; the copy adds what a
// second, independent part of the same type would read differently. Used to run a
// duplex on real data (tools/ftimu-bench-fdir) where only one IMU was recorded.
// Pure: no files, no threads; allocation-free per sample.
#pragma once

#include <cstdint>

#include "ftimu/core/estimation/imu_sample.hpp"
#include "ftimu/sim/imu_model.hpp"
#include "ftimu/sim/rng.hpp"

namespace ftimu::sim {

class RecordedUnit {
 public:
  // `field_norm`: |B| of the recording in its own magnetometer unit (hard iron and
  // noise, given in µT by ImuParams, are scaled to it against EarthParams::field).
  RecordedUnit(const ImuParams& params, double rate_hz, double field_norm, std::uint64_t seed);
  // The copy of one recorded sample (same time, same magnetometer validity).
  ImuSample apply(const ImuSample& recorded);

 private:
  ImuModel model_;  // the drawn matrices and biases of the unit
  Rng rng_;
  double dt_;
  double mag_scale_;  // recording unit per µT
  ImuParams p_;
  Vec3 accel_walk_ = Vec3::Zero(), gyro_walk_ = Vec3::Zero();
  Vec3 hard_iron_ = Vec3::Zero();
};

}  // namespace ftimu::sim
