#include "ftimu/sim/recorded_unit.hpp"

#include <cmath>

namespace ftimu::sim {
namespace {

Vec3 normal3(Rng& r, double sigma) {
  return Vec3(r.normal(), r.normal(), r.normal()) * sigma;
}

// The ImuModel applies M = (I + scale + cross)·mounting to body-frame truth; the
// recording is already in the first part's axes, so the copy's relative error is
// the same matrix applied to the recorded vector.
}  // namespace

RecordedUnit::RecordedUnit(const ImuParams& params, double rate_hz, double field_norm,
                           std::uint64_t seed)
    : model_(params, VibrationParams{}, rate_hz, mix_seed(seed, kStreamImu)),
      rng_(mix_seed(seed, kStreamImu + 0x80)),
      dt_(1.0 / rate_hz),
      mag_scale_(field_norm / EarthParams{}.field),
      p_(params) {
  hard_iron_ = normal3(rng_, p_.mag_hard_iron_sigma * mag_scale_);
}

ImuSample RecordedUnit::apply(const ImuSample& in) {
  ImuSample out = in;
  const double sq = std::sqrt(dt_);
  accel_walk_ += normal3(rng_, p_.accel_bias_walk * sq);
  gyro_walk_ += normal3(rng_, p_.gyro_bias_walk * sq);
  out.accel = model_.accel_matrix() * in.accel + model_.accel_bias() + accel_walk_ +
              normal3(rng_, model_.accel_sigma());
  out.gyro = model_.gyro_matrix() * in.gyro + model_.gyro_bias() + gyro_walk_ +
             normal3(rng_, model_.gyro_sigma());
  if (in.mag_valid)
    out.mag =
        model_.mag_matrix() * in.mag + hard_iron_ + normal3(rng_, model_.mag_sigma() * mag_scale_);
  return out;
}

}  // namespace ftimu::sim
