// Error model of one low-cost MEMS IMU (accelerometer, gyroscope, magnetometer).
//
// Per unit, drawn once from the unit's own RNG: constant biases, scale factors,
// cross-axis sensitivity (non-orthogonality), a small mounting rotation, a
// residual hard-iron offset and the direction of the motor-current field. Per
// sample: white noise (σ from the noise density and the internal low-pass's
// noise bandwidth), bias random walk, rotor vibration through the internal
// low-pass, saturation and quantisation. Faults are applied afterwards, to the
// output, as the paper injected them into recorded data (fault.hpp).
//
// Defaults: MPU-9250 (InvenSense PS-MPU-9250A-01 rev. 1.1, "PS" below) with its
// AK8963 magnetometer; ICM-20948 (DS-000189 rev. 1.3) has the same or better
// figures. Where a datasheet gives a tolerance (min/max), σ is a third of it.
#pragma once

#include <cstdint>

#include "ftimu/core/estimation/imu_sample.hpp"
#include "ftimu/core/estimation/rotation.hpp"
#include "ftimu/sim/rng.hpp"

namespace ftimu::sim {

inline constexpr double kDegToRad = kPi / 180.0;

struct ImuParams {
  // --- accelerometer (m/s²) ---
  // PS table 3, "noise power spectral density" 300 µg/√Hz.
  double accel_noise_density = 300e-6 * kStandardGravity;  // m/s²/√Hz
  // PS gives zero-g initial tolerance ±60 mg (x, y), ±80 mg (z) before
  // calibration; flight stacks level-calibrate, leaving the temperature drift
  // (PS: ±1.5 mg/°C) of a few °C of warm-up: 3σ = 10 mg.
  double accel_bias_sigma = 10e-3 / 3.0 * kStandardGravity;  // m/s²
  // No datasheet figure; Allan-variance figures reported for MPU-9250 class parts.
  double accel_bias_walk = 6e-5;                         // m/s²/√s
  double accel_scale_sigma = 0.03 / 3.0;                 // PS: sensitivity initial tolerance ±3 %
  double accel_cross_sigma = 0.02 / 3.0;                 // PS: cross-axis sensitivity ±2 %
  double accel_range = 16.0 * kStandardGravity;          // m/s²: ±16 g, PX4/ArduPilot setting
  double accel_lsb = 16.0 * kStandardGravity / 32768.0;  // m/s²: 16-bit over ±16 g (PS: 2048 LSB/g)
  double accel_lpf = 44.8;  // Hz: PS register map, A_DLPF_CFG = 3 (44.8 Hz 3-dB bandwidth)

  // --- gyroscope (rad/s) ---
  double gyro_noise_density = 0.01 * kDegToRad;    // rad/s/√Hz: PS table 2, 0.01 °/s/√Hz
  double gyro_bias_sigma = 5.0 / 3.0 * kDegToRad;  // rad/s: PS ZRO initial tolerance ±5 °/s
  // No datasheet figure; MPU-9250 Allan-variance studies report ~1e-5 rad/s/√s
  // (the filter's FilterConfig assumes a more cautious 5e-5).
  double gyro_bias_walk = 2e-5;                    // rad/s/√s
  double gyro_scale_sigma = 0.03 / 3.0;            // PS: sensitivity scale factor tolerance ±3 %
  double gyro_cross_sigma = 0.02 / 3.0;            // PS: cross-axis sensitivity ±2 %
  double gyro_range = 2000.0 * kDegToRad;          // rad/s: ±2000 °/s, PX4/ArduPilot setting
  double gyro_lsb = 2000.0 * kDegToRad / 32768.0;  // rad/s: PS 16.4 LSB/(°/s)
  double gyro_lpf = 41.0;                          // Hz: PS register map, DLPF_CFG = 3 (41 Hz)

  // --- magnetometer (µT), AK8963 inside the MPU-9250 ---
  double mag_rate = 100.0;  // Hz: AK8963 continuous measurement mode 2
  // No datasheet noise figure (AK8963 gives none); ~2-3 LSB rms is what is measured.
  double mag_noise = 0.4;               // µT rms per sample
  double mag_lsb = 0.15;                // µT: PS table 4, 16-bit output, 0.15 µT/LSB
  double mag_range = 4800.0;            // µT: PS table 4, ±4800 µT
  double mag_scale_sigma = 0.01;        // residual after the factory sensitivity adjustment (ASA)
  double mag_cross_sigma = 0.02 / 3.0;  // same order as the inertial sensors
  // Residual hard iron after a flight stack's compass calibration (raw boards
  // carry 10–50 µT): 3σ = 3 µT.
  double mag_hard_iron_sigma = 1.0;  // µT per axis
  // Field of the motor currents at hover current, in body axes (direction drawn
  // per unit, magnitude this); scales with current ∝ thrust^1.5 (momentum theory).
  // ArduPilot "compassmot" typically finds a few µT at hover for a mast-mounted compass.
  double mag_motor = 2.0;  // µT at hover current

  // Mounting: each board is screwed down with a small rotation from the body axes.
  double mounting_sigma = 0.3 * kDegToRad;  // rad per axis
};

// Per-sample σ of the white noise: density · √(noise bandwidth of the low-pass).
// A 2nd-order Butterworth has equivalent noise bandwidth (π/4)/sin(π/4)·fc.
double lpf_noise_bandwidth(double cutoff_hz);

// Rotor vibration, shared by all units (one airframe). The rotors turn at f_1P
// = rotor_hz·√(T/g) (thrust ∝ ω²) and shake the board at 1P (imbalance) and 2P
// (blade passage of two-bladed props), with amplitude ∝ ω² (imbalance force).
// Amplitudes are before the IMU's low-pass, at hover thrust.
struct VibrationParams {
  double rotor_hz = 120.0;  // Hz: 1P at hover, ~7200 rpm, 10-inch props on a 1.5 kg quad
  // m/s². ArduPilot "Measuring vibration": VIBE below 15 m/s² is good; a well
  // isolated board sees a few m/s² of raw vibration, most on z.
  Vec3 accel_1p = Vec3(1.5, 1.5, 3.0);
  Vec3 accel_2p = Vec3(0.8, 0.8, 1.5);
  Vec3 gyro_1p = Vec3(0.03, 0.03, 0.01);  // rad/s: rocking of the frame
  Vec3 gyro_2p = Vec3(0.01, 0.01, 0.005);
};

// The vibration at one instant (computed once per step, shared by the units).
struct VibrationState {
  double phase = 0.0;  // rad, of 1P
  double freq = 0.0;   // Hz, of 1P
  double scale = 0.0;  // amplitude relative to hover (thrust / g)
};

struct EarthParams {
  double gravity = kStandardGravity;  // m/s²
  // WMM2020 for southern Italy (where the paper was flown): |F| ≈ 46 µT, dip ≈ 56°;
  // 48 µT / 60° is typical of mid-latitude Europe and North America.
  double field = 48.0;       // µT
  double dip = 60.0;         // deg, positive down (northern hemisphere)
  double declination = 0.0;  // deg, east of true north
};
Vec3 earth_field_ned(const EarthParams& e);  // µT

// The inputs one unit needs at one instant.
struct SensorTruth {
  std::int64_t t_ns = 0;
  Vec3 rates = Vec3::Zero();           // rad/s, body
  Vec3 specific_force = Vec3::Zero();  // m/s², body
  Vec3 field_body = Vec3::Zero();      // µT, body (earth field only)
  double current = 1.0;                // motor current relative to hover
};

class ImuModel {
 public:
  ImuModel(const ImuParams& p, const VibrationParams& v, double rate_hz, std::uint64_t seed);
  // One output sample; advances the bias random walks by one period.
  void sample(const SensorTruth& in, const VibrationState& vib, ImuSample& out);

  // Per-sample σ of the white noise, per sensor (used by the noise fault).
  double accel_sigma() const { return accel_sigma_; }
  double gyro_sigma() const { return gyro_sigma_; }
  double mag_sigma() const { return p_.mag_noise; }
  // The unit's drawn errors (for tests and documentation).
  const Vec3& accel_bias() const { return accel_bias_; }
  const Vec3& gyro_bias() const { return gyro_bias_; }
  const Mat3& accel_matrix() const { return accel_m_; }
  const Mat3& gyro_matrix() const { return gyro_m_; }
  const Mat3& mag_matrix() const { return mag_m_; }

 private:
  Vec3 vibration(const Vec3& a1, const Vec3& a2, double cutoff, const VibrationState& v) const;

  ImuParams p_;
  VibrationParams v_;
  double dt_;
  Rng rng_;
  double accel_sigma_, gyro_sigma_;
  Vec3 accel_bias_, gyro_bias_, hard_iron_, motor_field_;
  Mat3 accel_m_, gyro_m_, mag_m_;  // scale, cross-axis and mounting, body → sensor
  std::int64_t mag_period_ns_;
  std::int64_t next_mag_ns_ = 0;
};

}  // namespace ftimu::sim
