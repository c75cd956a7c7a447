// Sensor-error model of one MEMS IMU.
#include "ftimu/sim/imu_model.hpp"

#include <algorithm>
#include <cmath>

namespace ftimu::sim {
namespace {

Vec3 normal3(Rng& rng, double sigma) {
  const double x = rng.normal(), y = rng.normal(), z = rng.normal();
  return sigma * Vec3(x, y, z);
}

// (I + diag(scale) + cross-axis) · mounting: what the sensor's axes make of a
// body-frame vector. Cross-axis terms are independent per pair (non-orthogonal axes).
Mat3 error_matrix(Rng& rng, double scale_sigma, double cross_sigma, const Mat3& mounting) {
  Mat3 m = Mat3::Identity();
  for (int i = 0; i < 3; ++i) m(i, i) += scale_sigma * rng.normal();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      if (i != j) m(i, j) = cross_sigma * rng.normal();
    }
  }
  return m * mounting;
}

// Saturate to ±range, then round to the converter's step.
double quantise(double x, double lsb, double range) {
  const double c = std::clamp(x, -range, range);
  return lsb > 0.0 ? std::round(c / lsb) * lsb : c;
}

Vec3 quantise(const Vec3& v, double lsb, double range) {
  return {quantise(v.x(), lsb, range), quantise(v.y(), lsb, range), quantise(v.z(), lsb, range)};
}

}  // namespace

double lpf_noise_bandwidth(double cutoff_hz) {
  return (kPi / 4.0) / std::sin(kPi / 4.0) * cutoff_hz;
}

Vec3 earth_field_ned(const EarthParams& e) {
  const double dip = e.dip * kDegToRad, dec = e.declination * kDegToRad;
  return e.field *
         Vec3(std::cos(dip) * std::cos(dec), std::cos(dip) * std::sin(dec), std::sin(dip));
}

ImuModel::ImuModel(const ImuParams& p, const VibrationParams& v, double rate_hz, std::uint64_t seed)
    : p_(p), v_(v), dt_(1.0 / rate_hz), rng_(seed) {
  accel_sigma_ = p.accel_noise_density * std::sqrt(lpf_noise_bandwidth(p.accel_lpf));
  gyro_sigma_ = p.gyro_noise_density * std::sqrt(lpf_noise_bandwidth(p.gyro_lpf));
  // The draws below happen once, in a fixed order, so a unit's errors depend on
  // the seed only (not on the flight, the rate or the faults).
  const Vec3 mount_rv = normal3(rng_, p.mounting_sigma);
  const Mat3 mounting = earth_to_body(quat_exp(mount_rv));  // body → sensor axes
  accel_bias_ = normal3(rng_, p.accel_bias_sigma);
  gyro_bias_ = normal3(rng_, p.gyro_bias_sigma);
  hard_iron_ = normal3(rng_, p.mag_hard_iron_sigma);
  const Vec3 dir = normal3(rng_, 1.0);
  motor_field_ = p.mag_motor * dir / std::max(dir.norm(), 1e-12);
  accel_m_ = error_matrix(rng_, p.accel_scale_sigma, p.accel_cross_sigma, mounting);
  gyro_m_ = error_matrix(rng_, p.gyro_scale_sigma, p.gyro_cross_sigma, mounting);
  mag_m_ = error_matrix(rng_, p.mag_scale_sigma, p.mag_cross_sigma, mounting);
  mag_period_ns_ = p.mag_rate > 0.0 ? std::max<std::int64_t>(1, std::llround(1e9 / p.mag_rate)) : 1;
}

Vec3 ImuModel::vibration(const Vec3& a1, const Vec3& a2, double cutoff,
                         const VibrationState& v) const {
  // The vibration is a slowly varying sinusoid, so the low-pass acts on it as its
  // frequency response: gain and phase of a 2nd-order Butterworth at f. This is the
  // continuous signal the ADC samples, so what lands above Nyquist aliases as it
  // does on a real board.
  static constexpr double kAxisPhase[3] = {0.0, 0.5 * kPi, kPi / 3.0};
  Vec3 out = Vec3::Zero();
  for (int h = 1; h <= 2; ++h) {
    const Vec3& amp = h == 1 ? a1 : a2;
    const double x = h * v.freq / cutoff;
    const double gain = 1.0 / std::sqrt(1.0 + x * x * x * x);
    const double lag = std::atan2(std::sqrt(2.0) * x, 1.0 - x * x);
    for (int i = 0; i < 3; ++i) {
      out[i] += v.scale * amp[i] * gain * std::sin(h * v.phase + kAxisPhase[i] - lag);
    }
  }
  return out;
}

void ImuModel::sample(const SensorTruth& in, const VibrationState& vib, ImuSample& out) {
  out.t_ns = in.t_ns;
  // Noise is drawn for every sensor on every sample, magnetometer or not, so the
  // stream of numbers (and so every later sample) never depends on the mag schedule.
  const Vec3 na = normal3(rng_, accel_sigma_);
  const Vec3 ng = normal3(rng_, gyro_sigma_);
  const Vec3 nm = normal3(rng_, p_.mag_noise);
  const Vec3 wa = normal3(rng_, p_.accel_bias_walk * std::sqrt(dt_));
  const Vec3 wg = normal3(rng_, p_.gyro_bias_walk * std::sqrt(dt_));

  const Vec3 a = in.specific_force + vibration(v_.accel_1p, v_.accel_2p, p_.accel_lpf, vib);
  const Vec3 w = in.rates + vibration(v_.gyro_1p, v_.gyro_2p, p_.gyro_lpf, vib);
  out.accel = quantise(accel_m_ * a + accel_bias_ + na, p_.accel_lsb, p_.accel_range);
  out.gyro = quantise(gyro_m_ * w + gyro_bias_ + ng, p_.gyro_lsb, p_.gyro_range);

  out.mag_valid = in.t_ns >= next_mag_ns_;
  if (out.mag_valid) {
    while (next_mag_ns_ <= in.t_ns) next_mag_ns_ += mag_period_ns_;
    const Vec3 m = in.field_body + motor_field_ * in.current;
    out.mag = quantise(mag_m_ * m + hard_iron_ + nm, p_.mag_lsb, p_.mag_range);
  } else {
    out.mag = Vec3::Zero();
  }
  accel_bias_ += wa;
  gyro_bias_ += wg;
}

}  // namespace ftimu::sim
