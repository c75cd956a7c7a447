// Deterministic synthetic IMU streams for filter tests (seeded, no simulator).
#pragma once

#include <cstdio>
#include <random>
#include <string>

#include "ftimu/core/estimation/imu_sample.hpp"

namespace ftimu::test {

struct StaticImu {
  Quat attitude = Quat::Identity();        // body to NED, fixed
  Vec3 gyro_bias = Vec3::Zero();           // rad/s
  Vec3 field_ned = Vec3(0.22, 0.0, 0.42);  // gauss, dip ≈ 62°
  double accel_sigma = 0.02;               // m/s², white
  double gyro_sigma = 0.002;               // rad/s, white
  double mag_sigma = 0.002;                // gauss, white
  double rate_hz = 200.0;
  std::mt19937_64 rng{7};

  ImuSample sample(std::int64_t index) {
    std::normal_distribution<double> n(0.0, 1.0);
    auto noise = [&](double s) { return Vec3(s * n(rng), s * n(rng), s * n(rng)); };
    ImuSample out;
    out.t_ns = seconds_to_ns(static_cast<double>(index) / rate_hz);
    out.accel = earth_to_body(attitude) * Vec3(0, 0, -kStandardGravity) + noise(accel_sigma);
    out.gyro = gyro_bias + noise(gyro_sigma);
    out.mag = earth_to_body(attitude) * field_ned + noise(mag_sigma);
    out.mag_valid = true;
    return out;
  }
};

// A StaticImu's first `rows` samples as an IMU log (docs/CONVENTIONS.md), t to microseconds.
inline std::string static_imu_log(StaticImu imu, int rows) {
  std::string text = "t,ax,ay,az,gx,gy,gz,mx,my,mz\n";
  char line[256];
  for (int i = 0; i < rows; ++i) {
    const ImuSample s = imu.sample(i);
    std::snprintf(line, sizeof line, "%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f\n",
                  ns_to_seconds(s.t_ns), s.accel.x(), s.accel.y(), s.accel.z(), s.gyro.x(),
                  s.gyro.y(), s.gyro.z(), s.mag.x(), s.mag.y(), s.mag.z());
    text += line;
  }
  return text;
}
inline std::string static_imu_log(int rows) {
  return static_imu_log(StaticImu{}, rows);
}

}  // namespace ftimu::test
