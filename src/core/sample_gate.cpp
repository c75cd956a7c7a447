#include "ftimu/core/sample_gate.hpp"

#include <algorithm>

namespace ftimu {
namespace {

// Finite and within ±range on every axis (NaN compares false, so it is never within).
bool within(const Vec3& v, double range) {
  return v.allFinite() && v.cwiseAbs().maxCoeff() <= range;
}

}  // namespace

SampleVerdict SampleGate::check(ImuSample& s) {
  if (s.mag_valid && !within(s.mag, config_.mag_range)) {
    s.mag_valid = false;
    ++counters_.mag_dropped;
  }
  if (!s.accel.allFinite() || !s.gyro.allFinite()) {
    ++counters_.not_finite;
    return SampleVerdict::kNotFinite;
  }
  if (!within(s.accel, config_.accel_range) || !within(s.gyro, config_.gyro_range)) {
    ++counters_.out_of_range;
    return SampleVerdict::kOutOfRange;
  }
  if (have_last_ && s.t_ns > last_t_ns_) {
    const double dt = static_cast<double>(s.t_ns - last_t_ns_) * 1e-9;
    const double bound = std::max(config_.min_gyro_step, config_.max_angular_accel * dt);
    if (!((s.gyro - last_gyro_).cwiseAbs().maxCoeff() <= bound) &&
        step_rejects_ < config_.max_step_rejects) {
      ++step_rejects_;
      ++counters_.gyro_step;
      return SampleVerdict::kGyroStep;
    }
  }
  have_last_ = true;
  last_gyro_ = s.gyro;
  last_t_ns_ = s.t_ns;
  step_rejects_ = 0;
  return SampleVerdict::kAccepted;
}

}  // namespace ftimu
