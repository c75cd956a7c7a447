// The three sensor automata Z in {A, G, M} of the fault monitor (paper Fig. 1,
// eqs. 24-35): keys fdir.accel.*, fdir.gyro.* and fdir.mag.*. They share one struct,
// SensorFdirConfig, but not their defaults and units, so each has its own rows.
// Per automaton: alert_* = delta_Z1/k_Z1, clear_* = delta_Z2/k_Z2, fault_* =
// delta_Z3/k_Z3, recover_threshold = delta_Z4, probation = k_Z4.
#pragma once

#include "ftimu/core/config/setting.hpp"

namespace ftimu {

// clang-format off
// Windows may be 0 ("on the first sample"); negative or infinite ones are typos. A
// relative tolerance of a quarter of the reading would blind detection; MEMS parts
// of one type differ by a few %. Two healthy parts differ by scale factor, cross-axis
// sensitivity and mounting, a difference proportional to the reading that the learned
// offset removes only at the reading where it was learned (gyro: rate ~ 0; accel:
// specific force ~ hover). A live MEMS output carries noise: a reading that repeats
// bit for bit (each axis checked alone) is frozen or zero; an axis whose live runs
// are longer by chance (noise below one LSB) needs the longer run it learned
// (stuck_detector.hpp).
#define FTIMU_FDIR_ACCEL_SETTINGS(X)                                                               \
  X(double, alert_threshold, "m/s^2", kPositive, kLive,                                            \
    "Normal -> Alert (eq. 24, delta_A1): the IMUs differ by more (after their learned "            \
    "offset) ...", 0.6)                                                                            \
  X(double, alert_window, "s", kNonNegative, kLive, "... for this long (k_A1)", 0.02)              \
  X(double, clear_threshold, "m/s^2", kPositive, kLive,                                            \
    "Alert -> Normal (eq. 25, delta_A2 <= delta_A1): they differ by at most this ...", 0.3)        \
  X(double, clear_window, "s", kNonNegative, kLive, "... for this long (k_A2)", 0.5)               \
  X(double, fault_threshold, "m/s^2", kPositive, kLive,                                            \
    "Alert -> Fault on IMU i (eq. 32, delta_A3): change of measured - C_BE(q-) g since they "      \
    "agreed beyond this, while the other's stays below recover_threshold ...", 0.45)               \
  X(double, fault_window, "s", kNonNegative, kLive, "... for this long (k_A3)", 0.03)              \
  X(double, recover_threshold, "m/s^2", kPositive, kLive,                                          \
    "delta_A4 <= delta_A3: the bound under which the other IMU looks healthy", 0.25)               \
  X(double, probation, "s", kNonNegative, kLive,                                                   \
    "Fault -> Normal (eq. 33, k_A4): the IMUs agree again within clear_threshold and their "       \
    "attitudes within output.readmit_attitude this long", 2.0)                                     \
  X(double, stuck_window, "s", kNonNegative, kLive,                                                \
    "an axis repeating bit for bit this long is frozen or zero (a part with noise "                \
    "below one LSB needs the longer run it learned by chance); 0 = off", 0.1)                      \
  X(double, relative_threshold, "1", in_closed(0.0, 0.25), kLive,                                  \
    "alert/clear thresholds of two IMUs grow by this times |f - f0| (f0: the specific force "      \
    "where their offset was learned): scale factor, cross-axis and mounting of two parts; "        \
    "0 = fixed thresholds", 0.05)

#define FTIMU_FDIR_GYRO_SETTINGS(X)                                                                \
  X(double, alert_threshold, "rad/s", kPositive, kLive,                                            \
    "Normal -> Alert (eq. 26, delta_G1): the bias-corrected rates (G - b_0) differ by more "       \
    "...", 0.08)                                                                                   \
  X(double, alert_window, "s", kNonNegative, kLive, "... for this long (k_G1)", 0.02)              \
  X(double, clear_threshold, "rad/s", kPositive, kLive,                                            \
    "Alert -> Normal (eq. 27, delta_G2 <= delta_G1): they differ by at most this ...", 0.04)       \
  X(double, clear_window, "s", kNonNegative, kLive, "... for this long (k_G2)", 0.5)               \
  /* The gyro is isolated through the magnetometer (voter.hpp): ~ attitude error in rad. */        \
  X(double, fault_threshold, "|M_E|", kPositive, kLive,                                            \
    "Alert -> Fault on IMU i (eq. 34, delta_G3): own magnetometer vs the one predicted by "        \
    "the own gyro alone since the gyros agreed (~ attitude error in rad) ...", 0.03)               \
  X(double, fault_window, "s", kNonNegative, kLive, "... for this long (k_G3)", 0.03)              \
  X(double, recover_threshold, "|M_E|", kPositive, kLive,                                          \
    "delta_G4 <= delta_G3: the bound under which the other IMU looks healthy", 0.015)              \
  X(double, probation, "s", kNonNegative, kLive,                                                   \
    "Fault -> Normal (eq. 35, k_G4): agreement again this long", 2.0)                              \
  X(double, stuck_window, "s", kNonNegative, kLive,                                                \
    "an axis repeating bit for bit this long is frozen or zero (a part with noise "                \
    "below one LSB needs the longer run it learned by chance); 0 = off", 0.1)                      \
  X(double, relative_threshold, "1", in_closed(0.0, 0.25), kLive,                                  \
    "alert/clear thresholds grow by this times |w - w0| (w0 ~ 0: the rate where the offset "       \
    "was learned)", 0.05)

#define FTIMU_FDIR_MAG_SETTINGS(X)                                                                 \
  X(double, alert_threshold, "|M_E|", kPositive, kLive,                                            \
    "Normal -> Alert (eq. 28, delta_M1): the fields differ by more (after their learned "          \
    "offset) ...", 0.1)                                                                            \
  X(double, alert_window, "s", kNonNegative, kLive, "... for this long (k_M1)", 0.02)              \
  X(double, clear_threshold, "|M_E|", kPositive, kLive,                                            \
    "Alert -> Normal (eq. 29, delta_M2 <= delta_M1): they differ by at most this ...", 0.05)       \
  X(double, clear_window, "s", kNonNegative, kLive, "... for this long (k_M2)", 0.5)               \
  X(double, fault_threshold, "|M_E|", kPositive, kLive,                                            \
    "Alert -> Fault on IMU i (eq. 32 for M, delta_M3): change of measured - C_BE(q-) M_E "         \
    "since they agreed ...", 0.08)                                                                 \
  X(double, fault_window, "s", kNonNegative, kLive, "... for this long (k_M3)", 0.03)              \
  X(double, recover_threshold, "|M_E|", kPositive, kLive,                                          \
    "delta_M4 <= delta_M3: the bound under which the other IMU looks healthy", 0.04)               \
  X(double, probation, "s", kNonNegative, kLive,                                                   \
    "Fault -> Normal (eq. 31, k_M4): agreement again this long", 2.0)                              \
  /* The magnetometer runs slower: fewer samples per second. */                                    \
  X(double, stuck_window, "s", kNonNegative, kLive,                                                \
    "an axis repeating bit for bit this long is frozen or zero (a part with noise "                \
    "below one LSB needs the longer run it learned by chance); 0 = off", 0.15)                     \
  X(double, relative_threshold, "1", in_closed(0.0, 0.25), kLive,                                  \
    "as for accel/gyro, times |m - m0| in |M_E| (m0: the field where the offset was "              \
    "learned): soft iron and the motor-current field, which follows thrust", 0.08)

// The magnetometer's own test of the field strength against |M_E|.
#define FTIMU_FDIR_MAG_NORM_SETTINGS(X)                                                            \
  X(double, norm_fault_threshold, "|M_E|", kPositive, kLive,                                       \
    "eq. 30: | |M_i| - |M_E| | beyond it ...", 0.12)                                               \
  X(double, norm_fault_window, "s", kNonNegative, kLive,                                           \
    "... for this long: fault on IMU i", 0.05)                                                     \
  X(double, norm_recover_threshold, "|M_E|", kPositive, kLive,                                     \
    "eq. 31: | |M_i| - |M_E| | at most this (part of the re-admission)", 0.06)
// clang-format on

struct SensorFdirConfig {
  FTIMU_FDIR_ACCEL_SETTINGS(FTIMU_SETTING_ZERO_FIELD)
  bool operator==(const SensorFdirConfig&) const = default;
};

struct MagFdirConfig : SensorFdirConfig {
  FTIMU_FDIR_MAG_NORM_SETTINGS(FTIMU_SETTING_ZERO_FIELD)
  bool operator==(const MagFdirConfig&) const = default;
};

// The three automata declare the same fields (a row missing from one list would
// leave that field at 0 and unbound).
#define FTIMU_SETTING_COUNT(...) +1
static_assert(0 FTIMU_FDIR_GYRO_SETTINGS(FTIMU_SETTING_COUNT) ==
              0 FTIMU_FDIR_ACCEL_SETTINGS(FTIMU_SETTING_COUNT));
static_assert(0 FTIMU_FDIR_MAG_SETTINGS(FTIMU_SETTING_COUNT) ==
              0 FTIMU_FDIR_ACCEL_SETTINGS(FTIMU_SETTING_COUNT));
static_assert(sizeof(SensorFdirConfig) ==
              (0 FTIMU_FDIR_ACCEL_SETTINGS(FTIMU_SETTING_COUNT)) * sizeof(double));

constexpr SensorFdirConfig accel_fdir_defaults() {
  SensorFdirConfig part;
  FTIMU_FDIR_ACCEL_SETTINGS(FTIMU_SETTING_DEFAULT)
  return part;
}
constexpr SensorFdirConfig gyro_fdir_defaults() {
  SensorFdirConfig part;
  FTIMU_FDIR_GYRO_SETTINGS(FTIMU_SETTING_DEFAULT)
  return part;
}
constexpr MagFdirConfig mag_fdir_defaults() {
  MagFdirConfig part;
  FTIMU_FDIR_MAG_SETTINGS(FTIMU_SETTING_DEFAULT)
  FTIMU_FDIR_MAG_NORM_SETTINGS(FTIMU_SETTING_DEFAULT)
  return part;
}

template <class V, class... S>
constexpr void visit_accel_fdir(V&& v, S&... s) {
  FTIMU_FDIR_ACCEL_SETTINGS(FTIMU_SETTING_VISIT)
}
template <class V, class... S>
constexpr void visit_gyro_fdir(V&& v, S&... s) {
  FTIMU_FDIR_GYRO_SETTINGS(FTIMU_SETTING_VISIT)
}
template <class V, class... S>
constexpr void visit_mag_fdir(V&& v, S&... s) {
  FTIMU_FDIR_MAG_SETTINGS(FTIMU_SETTING_VISIT)
  FTIMU_FDIR_MAG_NORM_SETTINGS(FTIMU_SETTING_VISIT)
}

// The rows fdir.accel, fdir.gyro and fdir.mag of FdirConfig's visit_settings.
template <class V, class... S>
constexpr void visit_sensor_fdir_parts(V&& v, S&... s) {
  v.section(
      SettingInfo{"accel", "", kAnyValue, kLive, "Accelerometer automaton A: units m/s^2."},
      [](auto&& w, auto&... z) { visit_accel_fdir(w, z...); }, s.accel...);
  v.section(
      SettingInfo{"gyro", "", kAnyValue, kLive,
                  "Gyro automaton G: detection in rad/s, isolation in fractions of |M_E| "
                  "(through the gyro-propagated magnetometer)."},
      [](auto&& w, auto&... z) { visit_gyro_fdir(w, z...); }, s.gyro...);
  v.section(
      SettingInfo{"mag", "", kAnyValue, kLive, "Magnetometer automaton M: units |M_E|."},
      [](auto&& w, auto&... z) { visit_mag_fdir(w, z...); }, s.mag...);
}

}  // namespace ftimu
