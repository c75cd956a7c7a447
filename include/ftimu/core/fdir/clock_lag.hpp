// Each IMU's clock lag, learned in flight, so that the IMUs are compared at one common
// instant (issue 18, item 4: clock offsets up to ±10 ms; docs/FDIR.md, "Clock lags").
//
// Why: a board whose stamps are τ late (USB or UART latency, a stamp taken at the end of
// a FIFO read, a clock set a few ms off) reads at stamp t what the vehicle did at t − τ.
// Paired by stamp with a board on time, two healthy IMUs differ by what τ of motion
// makes: −(τ_i − τ_j) ẋ at the manoeuvres' frequencies, and at the rotors' the vibration
// that boards mounted together share. In the simulator's aggressive flights 10 ms of it
// raised accelerometer alerts: 21 and 32 false isolations or Undecidable states in 900
// fault-free flight·modes (ftimu-bench-fdir --offsets).
//
// How: the lag is learned from the gyros, whose difference is the cleanest picture of
// it (the accelerometers' is buried in vibration: a DOT's is 4 m/s² rms, and a fit of
// its lag on the accelerometers alone scatters by ±0.1 s). Each gyro's deviation e from
// the mean ω̄ of the learning set is regressed on ω̄ (a 3×3 scale and cross-axis matrix)
// and on x = −dω̄/dt (the lag), both band-passed as the lever arm's fit is
// (lever_arm.hpp): a low-pass of kSmoothing, the running mean of time_constant / 10
// removed. The matrix is there because in a finite window a scale or misalignment
// difference correlates with ω̇ too: fitted with a lag alone, a simulated pair on one
// clock wandered by ±2 ms. The fit is a recursive least squares per IMU with an
// exponential memory of time_constant, each sample weighed by the unit's learned
// unexplained variance (Huber beyond 3 σ), and a ridge prior (lag 0 with σ max_lag, the
// matrix 0 with σ kScaleSigma): without rotation the lag stays near 0, and none goes
// beyond ±max_lag. The lags are relative to the centroid of the learning set; the
// caller compares each IMU at its own sample nearest one common instant
// (reading_history.hpp). Learning runs only while the gyro automaton is Normal and
// within δ_G2 (the caller's rule), so a fault is never learned as a lag.
// Pure: no I/O, no clock, fixed sizes.
#pragma once

#include <array>

#include "ftimu/core/estimation/rotation.hpp"
#include "ftimu/core/fdir/imu_set.hpp"

namespace ftimu {

struct ClockLagConfig;

namespace detail {

class ClockLagEstimator {
 public:
  // Learns from the gyros of `imus` (≥ 2; gyro[i] for each) over dt s since the
  // previous set (0: nothing to learn from, a set between a slower IMU's samples): once
  // per set while the gyro automaton agrees.
  void learn(const std::array<Vec3, kMaxImus>& gyro, ImuSet imus, double dt,
             const ClockLagConfig& cfg);
  // Ends the band-pass history of IMU i (it left the set, or its filter restarted); its
  // learned lag stays.
  void forget(int i);
  // Every lag back to 0 (the compensation turned off).
  void reset();

  // IMU i's lag from the centroid of the learning set (s; > 0: its stamps are late).
  double lag(int i) const { return unit_[static_cast<std::size_t>(i)].lag; }
  double lag_sigma(int i) const { return unit_[static_cast<std::size_t>(i)].lag_sigma; }

 private:
  // The fit's sums, kept in the structure of its regressor H = [I ⊗ ω̄ᵀ | −dω̄/dt] (the
  // cross-axis matrix row by row, then the lag): HᵀH is three equal blocks ω̄ω̄ᵀ and a
  // lag column, so the 10-parameter least squares is one 3×3 solve and a Schur
  // complement, not a 10×10 factorisation per set (that cost 1.8 µs of a 3.3 µs step).
  struct Sums {
    Mat3 omega_omega = Mat3::Zero();  // Σ w ω̄ω̄ᵀ
    Mat3 omega_x = Mat3::Zero();      // Σ w ω̄ xᵀ (column r: the lag's coupling to row r)
    double x_x = 0.0;                 // Σ w |x|², x = −dω̄/dt
    Mat3 omega_e = Mat3::Zero();      // Σ w ω̄ eᵀ
    double x_e = 0.0;                 // Σ w xᵀe
  };
  struct Unit {
    double lag = 0.0;        // s
    double lag_sigma = 1.0;  // s
    // The sums with the exponential memory (λ^k), and those of the sets since the last
    // solve, added to them (the memory applied once) at the next: within kSolveInterval
    // the memory's decay is 0.2 % at the default, and per set it was a third of the fit.
    Sums memory;
    Sums batch;
    Mat3 cross = Mat3::Zero();  // the fitted matrix: e ≈ crossᵀ ω̄ + x lag
    double residual_var = 0.0;  // learned mean square of what the fit leaves ((rad/s)²)
    double residual_age = 0.0;  // s of learning it
    double unsolved = 0.0;      // s of sums since the last solve
    Vec3 gyro_lp = Vec3::Zero();
    Vec3 gyro_mean = Vec3::Zero();
    double primed_age = 0.0;  // s since the band-pass started
    bool primed = false;
  };

  std::array<Unit, kMaxImus> unit_{};
  // The learning set's low-passed mean gyro (for its derivative), the running mean of
  // that derivative, since when, and the set they were made of (another set: a new start).
  Vec3 mean_lp_ = Vec3::Zero();
  Vec3 mean_dot_mean_ = Vec3::Zero();
  double mean_age_ = 0.0;
  ImuSet learned_;
};

}  // namespace detail
}  // namespace ftimu
