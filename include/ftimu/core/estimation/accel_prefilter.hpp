// The accelerometer's prefilter: the specific force low-passed in a quasi-inertial frame
// before the UKF fuses its direction (attitude_filter.hpp says why: gravity is constant
// in that frame, linear acceleration averages out over a manoeuvre), with the two things
// the UKF must know to fuse it honestly.
//
// Why more than a low-pass. On a multirotor the specific force points along the thrust
// axis: in the ANSFL Phantom's slaloms, banked ±25° for 0.6 s at a time, every raw sample
// reads "level", and only the low-passed force in the inertial frame finds gravity. Fused
// as if it were a fresh, independent sample each step, the low-pass misled the UKF in
// three ways, each measured on those flights (docs/FDIR.md, "A filter for a multirotor"):
// - *Its start.* Started at the first raw sample (in the air, 20-60° off on a vibrating
//   airframe), it held that sample with weight (1 + t/τ)·e^(−t/τ), 74 % after τ; the UKF
//   took the slow fading of that error for gyro bias and learned 0.2-0.3 rad/s. Here the
//   low-pass may start empty (weight 0): its output is the weighted mean of the samples it
//   has, normalised by the weight they hold (the bias-corrected moving average).
// - *Its trust.* The raw sample's noise said nothing of the low-passed direction's error.
//   That error is now estimated from what the two stages remove: each stage of a
//   low-pass attenuates a motion by the same factor, so with σ₁² the spread of the force
//   about the first stage (vibration, linear acceleration) and σ₂² that of the first
//   stage about the second, the output's error is σ₂·(σ₂/σ₁): a handheld shake that the
//   first stage already removes costs no trust, a sustained acceleration that passes both
//   costs much. The error is one look per τ (the output changes over τ, not per sample),
//   so each step's variance is σ₂⁴/σ₁² · τ/dt; and while the low-pass holds T ≪ τ seconds
//   of samples its output is a mean of few, σ₁² · 16τ/(3T) more (the two-stage kernel's
//   Σw² · 4τ/dt for T ≪ τ). Measured against a fixed share of σ₁² (docs/FDIR.md, "A
//   filter for a multirotor"), this held on the flights, the handheld trials and the
//   simulator alike, and the result barely moves with a factor 3 either way.
// - *Its lag.* q_g is integrated with the bias estimate b̂; a bias error δb turns q_g's
//   frame, and the low-pass then lags gravity by ∫H(u)·S(t−u)·δb(t−u) du, where
//   H(u) = (1 + u/τ)·e^(−u/τ) is the tail of the two stages' impulse response (∫H = 2τ:
//   0.15 rad for a 0.025 rad/s bias at τ = 3 s). The UKF's measurement model turns the
//   predicted gravity by that lag for each sigma point's own bias (the idea of VQF's
//   motion bias estimation, Laidig & Seel 2023, written into the UKF's h): without it, the
//   lag is seen as attitude error, and the bias is never learned from it.
// The state is plain data (saved and restored with the filter's, issue 19).
#pragma once

#include "ftimu/core/estimation/attitude_model.hpp"
#include "ftimu/core/estimation/plain_matrix.hpp"

namespace ftimu {

struct AccelPrefilterState {
  PlainVec3 lp1;  // the two low-pass stages of the force in q_g's frame, m/s² (times weight)
  PlainVec3 lp2;
  double weight1 = 1.0;  // the same stages run on 1: the weight the samples and the start
  double weight2 = 1.0;  // value hold together; lp2 / weight2 is the output
  // Per-axis variances, (m/s²)²: of the force about the first stage (what that stage
  // removes), and of the first stage about the output (what the second removes).
  double spread = 0.0;
  double leak = 0.0;
  double age = 0.0;  // s of samples held (kTrustedAge after a trusted start)
  // The lag's memory: the two stages of ∫H(u)·S(t−u) du (s) and of ∫H(u)·S(t−u)·b̂(t−u) du
  // (rad), and ∫S du, ∫S·b̂ du since the start (what an empty start's normalisation takes
  // out again).
  PlainMatrix<3, 3> frame1;
  PlainMatrix<3, 3> frame2;
  PlainMatrix<3, 3> frame_total;
  PlainVec3 bias1;
  PlainVec3 bias2;
  PlainVec3 bias_total;
};

// What one step of the prefilter gives the UKF, in the body frame.
struct PrefilteredAccel {
  Vec3 force = Vec3::Zero();         // the low-passed specific force, m/s²
  double var = 0.0;                  // its per-axis variance as one step's sample, (m/s²)²
  Mat3 lag_per_bias = Mat3::Zero();  // d(lag)/d(b), s: the lag per rad/s of bias
  Vec3 lag = Vec3::Zero();           // the lag the bias estimate b̂ leaves, rad
};

// A start so trusted that its value weighs as a full low-pass of samples (gravity at a
// seeded restart, or a still window's mean): no early inflation of the variance.
inline constexpr double kTrustedAge = 1e9;

// Start from `force` (m/s², q_g's frame) holding `weight` ∈ [0, 1] of the output: 1 a
// trusted value, 0 an empty low-pass whose output is its samples' mean. The spreads learned
// so far are kept, the first never below `spread_prior`.
void restart_prefilter(AccelPrefilterState& s, const Vec3& force, double weight,
                       double spread_prior);

// One sample: the force `accel` (body frame, m/s²) at q_g's attitude `to_strapdown`
// (body to q_g's frame), q_g integrated with the bias `bias` over `dt` (s), time constant
// `tau` (s).
PrefilteredAccel step_prefilter(AccelPrefilterState& s, const Mat3& to_strapdown, const Vec3& accel,
                                const Vec3& bias, double dt, double tau);

// The output as it stands, in q_g's frame (m/s²); zero before any weight is held.
Vec3 prefilter_output(const AccelPrefilterState& s);

bool is_valid(const AccelPrefilterState& s);

}  // namespace ftimu
