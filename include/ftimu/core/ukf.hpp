// A generic unscented Kalman filter on a manifold, fixed-size, allocation-free.
//
// The state lives on a manifold (here: unit quaternion × R³); its uncertainty is
// an N-dimensional Gaussian in the tangent space at the estimate, and the
// manifold supplies ⊞ (retract) and ⊟ (local difference). This keeps the
// quaternion a rotation at every step (READING.md: no averaging of four free
// numbers, no additive Kalman correction of a quaternion).
//
// Sigma points and weights: the scaled unscented transform of the paper's
// eqs. 7-12 with λ = α²(n+κ) − n; its weights sum to one (eq. 16 does not).
// Predict (eqs. 14-17), innovation (eqs. 18-21) and update (eqs. 22-23) are
// separate calls so that a fault monitor can read each innovation, its
// covariance and NIS before the correction is applied.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>
#include <cstdint>

#include "ftimu/core/filter_config.hpp"

namespace ftimu {

template <int M>
using VecM = Eigen::Matrix<double, M, 1>;
template <int R, int C>
using MatRC = Eigen::Matrix<double, R, C>;

// What the filter predicts for one measurement, before it is applied.
template <int N, int M>
struct Innovation {
  VecM<M> predicted = VecM<M>::Zero();      // ŷ, eq. 19
  VecM<M> residual = VecM<M>::Zero();       // ν = y − ŷ (the caller's ⊟ for angles)
  MatRC<M, M> spread = MatRC<M, M>::Zero();  // Σ W_c (y_i − ŷ)(y_i − ŷ)ᵀ, eq. 20 without R
  MatRC<M, M> noise = MatRC<M, M>::Zero();   // R
  MatRC<M, M> S = MatRC<M, M>::Zero();       // spread + R, eq. 20
  MatRC<N, M> cross = MatRC<N, M>::Zero();   // P_xy, eq. 21
  double nis = 0.0;                          // νᵀ S⁻¹ ν (normalised innovation squared)
  bool valid = false;                        // S positive definite and ν finite
  Eigen::LLT<MatRC<M, M>> S_llt;

  // Replace R (adaptive trust), keeping the sigma-point statistics.
  void set_noise(const MatRC<M, M>& R) {
    noise = R;
    S = spread + R;
    S_llt.compute(S);
    valid = S_llt.info() == Eigen::Success && residual.allFinite();
    nis = valid ? residual.dot(S_llt.solve(residual)) : 0.0;
  }
};

// Health of the covariance: how often a factorisation had to be rescued.
struct UkfHealth {
  std::uint32_t cholesky_repairs = 0;  // P symmetrised and regularised, then factorised
  std::uint32_t covariance_resets = 0;  // P replaced by the reset covariance
  std::uint32_t rejected_updates = 0;   // update() called with an invalid innovation
};

// Manifold concept:
//   using State = ...;  static constexpr int kDim = N;
//   static State plus(const State&, const VecM<N>&);          // x ⊞ δ
//   static VecM<N> minus(const State& a, const State& b);     // a ⊟ b, so b ⊞ (a ⊟ b) = a
template <class Manifold>
class UnscentedKalmanFilter {
 public:
  static constexpr int N = Manifold::kDim;
  static constexpr int kSigma = 2 * N + 1;
  using State = typename Manifold::State;
  using Tangent = VecM<N>;
  using Cov = MatRC<N, N>;

  explicit UnscentedKalmanFilter(const UnscentedConfig& config = {}) { set_config(config); }

  void set_config(const UnscentedConfig& config) {
    const double n = N;
    const double lambda = config.alpha * config.alpha * (n + config.kappa) - n;
    gamma_ = std::sqrt(n + lambda);
    wm0_ = lambda / (n + lambda);
    wc0_ = wm0_ + (1.0 - config.alpha * config.alpha + config.beta);
    wi_ = 1.0 / (2.0 * (n + lambda));  // eq. 11; wm0 + 2n·wi = 1 exactly
  }

  // Weights, for tests: mean weights sum to one.
  double mean_weight(int i) const { return i == 0 ? wm0_ : wi_; }
  double cov_weight(int i) const { return i == 0 ? wc0_ : wi_; }

  // Eq. 13. `reset_cov` is what P falls back to if it can no longer be factorised.
  void reset(const State& x, const Cov& P) {
    x_ = x;
    P_ = P;
    reset_cov_ = P;
  }

  // Replace the estimate, keeping P (e.g. a heading alignment about earth z).
  void set_state(const State& x) { x_ = x; }

  const State& state() const { return x_; }
  const Cov& covariance() const { return P_; }
  const UkfHealth& health() const { return health_; }

  // Eqs. 14-17: x⁻ = E[f(X_i)], P⁻ = Σ W_c (X_i ⊟ x⁻)(X_i ⊟ x⁻)ᵀ + Q.
  // f: State(const State&), the process model for this step.
  template <class Process>
  void predict(Process&& f, const Cov& Q) {
    draw_sigma_points();
    for (int i = 0; i < kSigma; ++i) sigma_[i] = f(sigma_[i]);
    // Mean on the manifold: average the tangent vectors about the propagated
    // central point; one step is exact to second order for the small spreads here.
    const State& centre = sigma_[0];
    Tangent mean = Tangent::Zero();
    for (int i = 1; i < kSigma; ++i) {
      dev_[i] = Manifold::minus(sigma_[i], centre);
      mean += wi_ * dev_[i];
    }
    dev_[0].setZero();
    const State x_new = Manifold::plus(centre, mean);
    Cov P = Cov::Zero();
    for (int i = 0; i < kSigma; ++i) {
      const Tangent e = dev_[i] - mean;
      P.noalias() += cov_weight(i) * e * e.transpose();
    }
    x_ = x_new;
    P_ = 0.5 * (P + P.transpose()) + Q;
  }

  // Eqs. 18-21 for a measurement y = h(x) + v, v ~ N(0, R). Sigma points are
  // redrawn from P⁻ (eq. 18). `residual(y, y_i)` is y ⊟ y_i for the measurement
  // space (plain subtraction for vectors, wrapped difference for angles).
  template <int M, class Measure, class Residual>
  Innovation<N, M> innovation(Measure&& h, const VecM<M>& y, const MatRC<M, M>& R,
                              Residual&& residual) {
    draw_sigma_points();
    VecM<M> yi[kSigma];
    for (int i = 0; i < kSigma; ++i) yi[i] = h(sigma_[i]);
    // Mean about the central point, so that wrapped measurements average correctly.
    VecM<M> mean_dev = VecM<M>::Zero();
    for (int i = 1; i < kSigma; ++i) mean_dev += wi_ * residual(yi[i], yi[0]);
    Innovation<N, M> inn;
    inn.predicted = yi[0] + mean_dev;
    inn.residual = residual(y, yi[0]) - mean_dev;
    for (int i = 0; i < kSigma; ++i) {
      const VecM<M> ey = residual(yi[i], yi[0]) - mean_dev;
      const Tangent ex = dev_[i];  // sigma point ⊟ x⁻, exact by construction
      inn.spread.noalias() += cov_weight(i) * ey * ey.transpose();
      inn.cross.noalias() += cov_weight(i) * ex * ey.transpose();
    }
    inn.set_noise(R);
    return inn;
  }

  template <int M, class Measure>
  Innovation<N, M> innovation(Measure&& h, const VecM<M>& y, const MatRC<M, M>& R) {
    return innovation<M>(h, y, R, [](const VecM<M>& a, const VecM<M>& b) { return VecM<M>(a - b); });
  }

  // Eqs. 22-23: K = P_xy S⁻¹, x⁺ = x⁻ ⊞ Kν, P⁺ = P⁻ − K S Kᵀ. Returns false (and
  // changes nothing) for an invalid innovation.
  template <int M>
  bool update(const Innovation<N, M>& inn) {
    if (!inn.valid) {
      ++health_.rejected_updates;
      return false;
    }
    // K = P_xy S⁻¹, computed as (S⁻¹ P_xyᵀ)ᵀ with the Cholesky factor (S symmetric).
    const MatRC<N, M> K = inn.S_llt.solve(inn.cross.transpose()).transpose();
    x_ = Manifold::plus(x_, K * inn.residual);
    const Cov P = P_ - K * inn.S * K.transpose();
    P_ = 0.5 * (P + P.transpose());
    return true;
  }

 private:
  // Eqs. 8-9 (and 14, 18): X_0 = x, X_i = x ⊞ ±γ L_i, L the lower Cholesky factor of P.
  // A factorisation failure never produces NaN: symmetrise and add jitter, and as a
  // last resort fall back to the reset covariance; each rescue is counted.
  void draw_sigma_points() {
    llt_.compute(P_);
    // Eigen's LLT reports success on a NaN matrix (NaN ≤ 0 is false): check P too.
    if (llt_.info() != Eigen::Success || !P_.allFinite()) {
      ++health_.cholesky_repairs;
      Cov repaired = 0.5 * (P_ + P_.transpose());
      const double scale = std::max(repaired.diagonal().cwiseAbs().maxCoeff(), 1e-12);
      repaired.diagonal().array() += 1e-9 * scale;
      llt_.compute(repaired);
      if (llt_.info() != Eigen::Success || !repaired.allFinite()) {
        ++health_.covariance_resets;
        repaired = reset_cov_;
        llt_.compute(repaired);
      }
      P_ = repaired;
    }
    const Cov L = llt_.matrixL();
    sigma_[0] = x_;
    dev_[0].setZero();
    for (int i = 0; i < N; ++i) {
      const Tangent d = gamma_ * L.col(i);
      sigma_[1 + i] = Manifold::plus(x_, d);
      sigma_[1 + N + i] = Manifold::plus(x_, -d);
      dev_[1 + i] = d;
      dev_[1 + N + i] = -d;
    }
  }

  State x_{};
  Cov P_ = Cov::Identity();
  Cov reset_cov_ = Cov::Identity();
  double gamma_ = 1.0, wm0_ = 0.0, wc0_ = 0.0, wi_ = 0.0;
  State sigma_[kSigma]{};
  Tangent dev_[kSigma];
  Eigen::LLT<Cov> llt_;
  UkfHealth health_;
};

}  // namespace ftimu
