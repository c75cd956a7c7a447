// Whether a filter's tilt is shown right (issue 19, item 4): the `aligning` test of a
// filter that levelled itself with nothing better to start from.
//
// Why a test of its own, and not the filter's covariance: a filter levels itself on one
// accelerometer sample, which in flight is off by the vehicle's acceleration (0.47 rad
// in the simulator's aggressive profile, 0.35-1.3 rad in the ANSFL Phantom's slaloms),
// and its own roll/pitch σ falls to 0.05 rad within 2.6 s of such a start while the
// attitude is still 0.47 rad off: the covariance only says how much the filter has been
// told, not whether what it was told was gravity. The test must be one the data can fail.
//
// The two tests, either of which shows the tilt:
// - At rest (a still window of rest_detector.hpp: rotors off, nothing moving) the
//   specific force *is* gravity: the filter's predicted gravity must be within
//   alignment_tilt / 2 of the window's mean accelerometer direction.
// - In motion the accelerometer is no gravity reference sample by sample (a multirotor's
//   reads "level" in a coordinated bank), but the velocity it integrates is bounded. At
//   the start of each window of `alignment_window` the test takes the filter's attitude
//   and turns it on with the gyro alone (less the filter's bias): an earth-frame tilt
//   error δ of that attitude then stays in the earth frame whatever the vehicle does, so
//   the horizontal specific force it turns into the earth frame integrates to the
//   vehicle's horizontal velocity plus g·sin(δ)·τ. (Integrated with the filter's own
//   attitude instead, the error a multirotor filter makes in each bank of a slalom
//   changes sign with the bank and its leak averages out: that first version of the test
//   passed 10 s into the ANSFL slaloms with the tilt 0.22 rad off.) The least-squares
//   slope of that velocity at the window's start (velocity ≈ c0 + c1·τ + c2·τ², the τ²
//   term taking the leak of a bias error as the gyro-turned attitude drifts) must be
//   within g·alignment_tilt: a bounded true velocity projects onto it far less than onto
//   the window's end points. Two windows in a row must pass, so that the attitude was
//   right at the start of the last one too. A vehicle whose velocity has a trend (a
//   sustained acceleration, the simulator's aggressive profile) fails and is tested
//   again: the flag then clears late or not at all, never early; a trend that cancels the
//   leak would pass it (a straight acceleration held against the tilt error for 20 s).
// Once shown, the tilt stays shown until the filter levels itself again: a later error
// is the fault monitor's (eqs. 30-35), not this test's.
//
// Pure and allocation-free; plain numbers, so it sits in the filter's saved state.
#pragma once

#include <cstdint>

#include "ftimu/core/estimation/imu_sample.hpp"
#include "ftimu/core/estimation/plain_matrix.hpp"

namespace ftimu {

inline constexpr int kTiltPasses = 2;  // windows in a row

struct TiltCheckState {
  bool aligned = true;  // false from a levelling until one of the tests passes
  std::int64_t window_start_ns = 0;
  bool window_open = false;         // the window's attitude is taken (at its first step)
  int passes = 0;                   // windows passed in a row
  PlainQuat q;                      // the window's attitude: the filter's at its start, gyro-turned
  double velocity[2] = {0.0, 0.0};  // m/s: horizontal (north, east) since the window began
  // Least squares of velocity = c0 + c1·τ + c2·τ² over the window (τ: s since its start):
  // Σ τ^k for k = 0..4 and Σ τ^k·v for k = 0..2, per axis.
  double tau_sums[5] = {0.0, 0.0, 0.0, 0.0, 0.0};
  double v_sums[2][3] = {{0.0, 0.0, 0.0}, {0.0, 0.0, 0.0}};
};

struct TiltCheckLimits {
  std::int64_t window_ns = 0;  // alignment_window; 0: the test is off
  double slope = 0.0;          // m/s²: g · alignment_tilt
  double still_angle = 0.0;    // rad: alignment_tilt / 2
};

TiltCheckLimits tilt_check_limits(double window_s, double tilt, double gravity);

// A new start at t_ns; `aligned`: started from a known attitude (seed, restore, reset).
void start_tilt_check(TiltCheckState& s, std::int64_t t_ns, bool aligned,
                      const TiltCheckLimits& limits);
// One step of dt seconds ending at t_ns: `filter_q` the filter's attitude at t_ns before
// this sample is fused (taken as the window's at its start), `rate` the gyro less the
// filter's bias (rad/s),
// `accel` the sample's specific force (m/s², body).
void add_tilt_step(TiltCheckState& s, const TiltCheckLimits& limits, std::int64_t t_ns, double dt,
                   const Quat& filter_q, const Vec3& rate, const Vec3& accel);
// A still window closed: `angle` between the filter's predicted gravity and its mean.
void add_still_tilt(TiltCheckState& s, const TiltCheckLimits& limits, double angle);

}  // namespace ftimu
