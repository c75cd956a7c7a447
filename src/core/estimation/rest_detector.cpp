#include "ftimu/core/estimation/rest_detector.hpp"

#include <cmath>

namespace ftimu {

RestThresholds::RestThresholds(const FilterConfig& config)
    : enabled(config.rest_window > 0.0),
      window_ns(seconds_to_ns(config.rest_window)),
      gyro_var_limit(config.rest_gyro_std * config.rest_gyro_std),
      accel_var_limit(config.rest_accel_std * config.rest_accel_std),
      turn(config.rest_max_rate * config.rest_window) {}

void RestDetector::Moments::add(const Vec3& v) {
  if (n == 0) shift.view() = v;
  const Vec3 d = v - shift.view();
  sum.view() += d;
  sum_sq.view() += d.cwiseProduct(d);
  ++n;
}

Vec3 RestDetector::Moments::variance() const {
  const Vec3 m = sum.view() / n;
  return (sum_sq.view() / n - m.cwiseProduct(m)).cwiseMax(0.0);
}

bool RestDetector::Moments::valid() const {
  return n >= 0 && shift.all_finite() && sum.all_finite() && sum_sq.all_finite();
}

bool RestDetector::valid() const {
  return plain_bool(started_) && gyro_.valid() && accel_.valid() && mag_.valid() &&
         plain_bool(previous_.quiet) && plain_bool(previous_.has_mag) &&
         previous_.accel_dir.all_finite() && previous_.mag_dir.all_finite() &&
         std::isfinite(previous_.accel_noise) && std::isfinite(previous_.mag_noise);
}

void RestDetector::reset() {
  started_ = false;
  gyro_ = accel_ = mag_ = Moments{};
  previous_ = Summary{};
}

RestVerdict RestDetector::add(const ImuSample& s, const RestThresholds& limits, RestWindow& out) {
  if (!limits.enabled) return RestVerdict::kMoving;
  if (!s.gyro.allFinite() || !s.accel.allFinite()) {
    reset();  // a broken sample says nothing about stillness: start over
    return RestVerdict::kMoving;
  }
  if (!started_) {
    started_ = true;
    start_ns_ = s.t_ns;
  }
  gyro_.add(s.gyro);
  accel_.add(s.accel);
  if (s.mag_valid && s.mag.allFinite()) mag_.add(s.mag);
  if (s.t_ns - start_ns_ < limits.window_ns) return RestVerdict::kOpen;
  const bool still = close(limits, out);
  started_ = false;
  gyro_ = accel_ = mag_ = Moments{};
  return still ? RestVerdict::kStill : RestVerdict::kMoving;
}

bool RestDetector::close(const RestThresholds& limits, RestWindow& out) {
  Summary now;
  const Vec3 gyro_var = gyro_.variance(), accel_var = accel_.variance();
  const double gyro_limit = limits.gyro_var_limit;
  const double accel_limit = limits.accel_var_limit;
  const Vec3 accel_mean = accel_.mean();
  // Quiet, but alive: a live MEMS output carries several LSB of noise on every axis, so
  // an axis that repeated one value for the whole window is frozen (a stuck driver or a
  // dead sensor), and its value may be any rate at all, not a bias.
  now.quiet = gyro_.n >= 2 && gyro_var.maxCoeff() < gyro_limit &&
              accel_var.maxCoeff() < accel_limit && gyro_var.minCoeff() > 0.0 &&
              accel_var.minCoeff() > 0.0 && accel_mean.norm() > 0.0;
  if (now.quiet) {
    now.accel_dir.view() = accel_mean.normalized();
    now.accel_noise = std::sqrt(accel_var.sum() / accel_.n) / accel_mean.norm();
    const Vec3 mag_mean = mag_.n >= 2 ? mag_.mean() : Vec3::Zero();
    now.has_mag = mag_mean.norm() > 0.0;
    if (now.has_mag) {
      now.mag_dir.view() = mag_mean.normalized();
      now.mag_noise = std::sqrt(mag_.variance().sum() / mag_.n) / mag_mean.norm();
    }
  }
  // Still: this window and the one before are quiet, and neither gravity nor the field
  // turned between them by more than the rotation allowed plus three σ of the two means.
  bool still = now.quiet && previous_.quiet;
  if (still) {
    auto within = [&](const PlainVec3& a, const PlainVec3& b, double noise_a, double noise_b) {
      return angle_between(a.view(), b.view()) <= limits.turn + 3.0 * std::hypot(noise_a, noise_b);
    };
    still = within(now.accel_dir, previous_.accel_dir, now.accel_noise, previous_.accel_noise);
    if (still && now.has_mag && previous_.has_mag)
      still = within(now.mag_dir, previous_.mag_dir, now.mag_noise, previous_.mag_noise);
  }
  if (still) {
    out.gyro_mean = gyro_.mean();
    out.gyro_mean_var = gyro_var / gyro_.n;
    out.accel_mean = accel_mean;
    out.accel_turn = limits.turn + 3.0 * now.accel_noise;
  }
  previous_ = now;
  return still;
}

}  // namespace ftimu
