// The spike guard: a gyro sample that the next sample takes back never reaches the
// attitude (issue 23).
//
// Why: the gyro is the filter's process input (paper eq. 3), so whatever one sample
// carries is integrated into q for good; the accelerometer takes it back over tens of
// seconds. One frame with 30 rad/s on one axis of one IMU turned the published pitch
// by 4°; the ingress step bound (sample_gate.hpp) refuses that one, but a spike below
// the bound (10 rad/s per sample) still moved one filter by up to 2.9° at 200 Hz.
//
// How, without delaying the filter: a sample whose gyro differs from the last one
// consumed by more than the threshold is *held*: the filter steps with the last
// reading instead (the zero-order hold of a missed sample) and keeps a copy of its
// state from before. The next sample decides:
// - back within the threshold of the level before: the held samples were spikes. The
//   copy is restored and they are stepped again with the gyro on the line from the
//   level to the sample that came back (their best guess), then the new one; counted,
//   and the estimate says so;
// - not back, and `spike_max_samples` held: the change stayed (or went on). The copy
//   is restored and the held samples stepped as they read, then the new one. The
//   filter is then exactly where it would have been without the guard; only the
//   estimates published meanwhile lagged;
// - not back, fewer held: held as well (a spike two samples wide, or one of the other
//   sign right after the first).
// So a spike of any size below the step bound, one or two samples wide, moves the
// attitude by no more than the vibration under it, and a real change beyond the
// threshold costs `spike_max_samples` samples of lag (10 ms at 200 Hz), once.
//
// The threshold, per sample: the larger of
// - `spike_angle` / dt: the change that, integrated over the sample's period, would
//   turn the attitude by 0.2° (0.70 rad/s at 200 Hz, 0.42 at 120 Hz);
// - `spike_sigmas` × σ, σ the IMU's own learned sample-to-sample change (1.25 × the
//   mean of the largest axis change, each clipped at the threshold; time constant
//   `spike_learn_time`). A vibrating vehicle changes from sample to sample by far more
//   than 0.2°: four Xsens DOTs on a quadrotor (tests/data/ansfl-mimu, 120 Hz) by
//   0.15-0.21 rad/s at the median and up to 1.43 rad/s in healthy flight, i.e. 0.7°.
//   There a change that is part of the vibration must not be held, and a spike within
//   it cannot be told from it; σ is ≈ 0.2 rad/s there, the threshold ≈ 1.5 rad/s.
//   Hand-held and tapped (BROAD, 286 Hz) σ ≈ 0.02-0.08, a PX4 flight (250 Hz) 0.002:
//   there the 0.2° term rules.
// Pure: the filter owns the state (SpikeGuardState in its AttitudeFilterState) and the
// copy; these functions only judge.
#pragma once

#include "ftimu/core/estimation/rotation.hpp"
#include "ftimu/core/estimation/sample_gate.hpp"

namespace ftimu {

// What the guard learns, kept in the filter's state (saved and restored with it).
struct SpikeGuardState {
  double mean_change = 0.0;  // rad/s: learned mean of the largest axis change per sample
  double learned_s = 0.0;    // s of samples learned, up to spike_learn_time
};

// The longest run of samples the guard holds (spike_max_samples ≤ this: the filter
// keeps them in a fixed array).
inline constexpr int kMaxSpikeSamples = 4;

// The threshold for a change over dt seconds, rad/s.
double spike_threshold(const IngressConfig& c, const SpikeGuardState& s, double dt);

// The largest axis change between two gyro readings, rad/s.
inline double gyro_change(const Vec3& a, const Vec3& b) {
  return (a - b).cwiseAbs().maxCoeff();
}

// Learns one sample's change (clipped at `threshold`, so a spike cannot teach the
// guard to let the next one through, while a vibration that grows is followed). Over
// the first `spike_learn_time` the plain mean of what was seen, then a low-pass with
// that time constant: the first seconds of a vibrating vehicle are not judged against
// the 0.2° term alone.
void learn_change(const IngressConfig& c, SpikeGuardState& s, double change, double threshold,
                  double dt);

}  // namespace ftimu
