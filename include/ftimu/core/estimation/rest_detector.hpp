// Stillness detection for the zero-rate update of the gyro bias.
//
// Why: a MEMS gyro's zero-rate offset is up to ±5 °/s before calibration (MPU-9250
// datasheet), and a filter that has to learn it from accelerometer and magnetometer
// alone is wrong for 10-20 s after start-up, consistently, so no innovation shows it
// (docs/FDIR.md). Every flight stack calibrates the gyro while the vehicle stands still
// before arming (ArduPilot at boot, PX4 whenever disarmed and at rest). At rest the true
// rate is zero, so the mean gyro reading *is* the bias: a direct measurement of the
// filter's bias state (a "zero angular rate update" of strapdown navigation).
//
// What "at rest" means here, per window of `rest_window` seconds:
// - every gyro axis's standard deviation below `rest_gyro_std` and every accelerometer
//   axis's below `rest_accel_std`: spinning rotors shake a board far beyond either (a few
//   tenths of m/s² even behind an isolator), so a vehicle with motors running is never
//   at rest; and every axis must vary at all (an axis repeating one value is frozen);
// - the mean accelerometer and magnetometer directions turned by less than
//   `rest_max_rate`·window (plus three noise σ of the means) since the previous window,
//   which also passed: a slow constant rotation has a steady gyro but turns gravity or
//   the field.
// A rotation slower than `rest_max_rate` may still pass, so that is the σ the filter
// gives the measurement "true rate = 0" (attitude_filter.cpp).
//
// Pure and allocation-free: sums of fixed-size vectors, time as an argument. Its
// members are plain numbers, so the detector is trivially copyable and sits whole in the
// attitude filter's saved state (attitude_filter_state.hpp).
#pragma once

#include <cstdint>

#include "ftimu/core/estimation/filter_config.hpp"
#include "ftimu/core/estimation/imu_sample.hpp"
#include "ftimu/core/estimation/plain_matrix.hpp"

namespace ftimu {

// What a still window yields.
struct RestWindow {
  Vec3 gyro_mean = Vec3::Zero();      // rad/s: the bias, if truly at rest
  Vec3 gyro_mean_var = Vec3::Zero();  // (rad/s)²: variance of that mean per axis (σ²/n)
  Vec3 accel_mean = Vec3::Zero();     // m/s², body: gravity's specific force
  double accel_turn = 0.0;            // rad: how far a still direction may be from the mean
};

// The configuration's figures the test compares against, derived once per configuration.
struct RestThresholds {
  explicit RestThresholds(const FilterConfig& config);
  bool enabled;            // rest_window > 0
  std::int64_t window_ns;  // rest_window
  double gyro_var_limit;   // rest_gyro_std²
  double accel_var_limit;  // rest_accel_std²
  double turn;             // rest_max_rate·rest_window: rotation allowed between windows
};

enum class RestVerdict : std::uint8_t {
  kOpen,    // the window goes on
  kMoving,  // the sample closed a window that is not still
  kStill,   // the sample closed a still window (`out` filled)
};

class RestDetector {
 public:
  // Adds one sample; says whether it closed a window, and whether that one was still.
  RestVerdict add(const ImuSample& s, const RestThresholds& limits, RestWindow& out);
  // Forget everything (re-initialisation, reset of the filter).
  void reset();
  // Finite sums and non-negative counts: what a restored copy must hold.
  bool valid() const;

 private:
  // Sums of one vector over a window, shifted by its first value so that the variance
  // keeps its digits when the mean is large against the spread (accelerometer: 9.8 vs 0.02).
  struct Moments {
    int n = 0;
    PlainVec3 shift;
    PlainVec3 sum;
    PlainVec3 sum_sq;
    void add(const Vec3& v);
    Vec3 mean() const { return shift.view() + sum.view() / n; }
    Vec3 variance() const;  // per axis, population
    bool valid() const;
  };
  struct Summary {  // one closed window
    bool quiet = false;
    PlainVec3 accel_dir;
    double accel_noise = 0.0;  // rad: σ of accel_dir from the sample noise
    bool has_mag = false;
    PlainVec3 mag_dir;
    double mag_noise = 0.0;
  };

  bool close(const RestThresholds& limits, RestWindow& out);

  bool started_ = false;
  std::int64_t start_ns_ = 0;
  Moments gyro_, accel_, mag_;
  Summary previous_;
};

}  // namespace ftimu
