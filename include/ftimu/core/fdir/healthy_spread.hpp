// The healthy spread of a difference that the fault monitor learns in flight
// (issue 18: thresholds from the vehicle's own data, not hand-set).
//
// Why: the thresholds of eqs. 24-35 are set for a quiet pair of parts. Two healthy
// units on a real airframe differ by far more than two units of the simulator: each
// sees its own vibration at its own mounting point, a lever arm and its own clock
// (two Xsens DOTs on a Phantom 4 differ by ≈ 0.16 rad/s rms in gyro and 1-8 m/s² rms
// in accelerometer, ../shared/data/ansfl-mimu). A threshold below that spread alerts
// at every sample and, in Alert, isolates whichever unit the noise happens to favour.
//
// How: each difference the monitor judges (the pairwise disagreement of eqs. 24-29,
// each IMU's isolation residual of eqs. 32-35) has its per-axis mean square learned
// while the automaton agrees (a running mean during the first `time_constant`, then
// an exponential memory of that length). A threshold δ configured for a quiet pair
// then applies to the difference with each axis a weighed by
//     w_a = min(1, δ / (factor · σ_a)),
// i.e. an axis counts against δ only beyond `factor` of its own healthy σ: the
// configured δ stays the floor (a pair quieter than δ/factor is judged exactly as
// before), and a vibrating axis is judged against its own spread (for one axis alone
// the same as the threshold δ · max(1, factor · σ / δ)).
#pragma once

#include "ftimu/core/estimation/rotation.hpp"

namespace ftimu::detail {

struct HealthySpread {
  Vec3 mean_square = Vec3::Zero();  // per axis, units² of the difference
  double age = 0.0;                 // s of learning

  // Learns one sample `x` that covered `dt` s. With `clamp` > 0 each axis counts at
  // most `clamp` of its current σ (a Huber-style update): its mean square then grows by
  // at most e^((clamp² − 1)·t/time_constant) in t seconds (σ ×1.8 per second at 5 and
  // 20 s), enough to follow a vibration level that changes over a flight, not enough to
  // take in at once a fault that is still judged as agreement.
  void learn(const Vec3& x, double dt, double time_constant, double clamp = 0.0);
  Vec3 sigma() const { return mean_square.cwiseSqrt(); }
  void reset() { *this = HealthySpread{}; }
};

// Per-axis weights w_a = min(1, floor / (factor · σ_a)) (1 where nothing is learned).
Vec3 spread_weights(const HealthySpread& s, double floor, double factor);

}  // namespace ftimu::detail
