#include "ftimu/core/estimation/sample_gate.hpp"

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
  took_step_ = false;
  // The bound is over the time since the previous sample, refused or not: the level is
  // the last accepted one's, but a step held over the refused samples is still a step
  // within one sample period. Over the time since the last accepted sample, two refused
  // samples widened the bound to 30 rad/s at 200 Hz and let the very step in.
  const bool compare = have_last_ && s.t_ns > last_t_ns_;
  const std::int64_t since =
      last_seen_ns_ < s.t_ns ? std::max(last_t_ns_, last_seen_ns_) : last_t_ns_;
  const double dt = static_cast<double>(s.t_ns - since) * 1e-9;
  last_seen_ns_ = std::max(last_seen_ns_, s.t_ns);
  if (compare) {
    const double bound = std::max(config_.min_gyro_step, config_.max_angular_accel * dt);
    took_step_ = !((s.gyro - last_gyro_).cwiseAbs().maxCoeff() <= bound);
    if (took_step_ && step_rejects_ < config_.max_step_rejects) {
      ++step_rejects_;
      ++counters_.gyro_step;
      took_step_ = false;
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
