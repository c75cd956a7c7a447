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

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <type_traits>

#include "ftimu/core/filter_config.hpp"

namespace ftimu {

template <int M>
using VecM = Eigen::Matrix<double, M, 1>;
template <int R, int C>
using MatRC = Eigen::Matrix<double, R, C>;

// Cholesky factor L (A = L Lᵀ, lower) of a small fixed-size symmetric matrix.
// Hand-rolled because at n ≤ 6 Eigen's LLT spends more on its norm estimate and
// blocking than on the factorisation. False when A is not positive definite or
// not finite (NaN fails every comparison, so it is caught here too).
template <int N>
bool cholesky(const MatRC<N, N>& A, MatRC<N, N>& L) {
  L.setZero();
#pragma GCC unroll 6
  for (int j = 0; j < N; ++j) {
    double d = A(j, j);
    for (int k = 0; k < j; ++k) d -= L(j, k) * L(j, k);
    if (!(d > 0.0) || !std::isfinite(d)) return false;
    const double ljj = std::sqrt(d);
    L(j, j) = ljj;
    const double inv = 1.0 / ljj;
    for (int i = j + 1; i < N; ++i) {
      double s = A(i, j);
      for (int k = 0; k < j; ++k) s -= L(i, k) * L(j, k);
      L(i, j) = s * inv;
    }
  }
  return true;
}

// x = (L Lᵀ)⁻¹ b for each column of b, by forward and back substitution. One
// division per row instead of two per element (the gain's 6 columns): at this size
// the divisions' latency, not the multiply-adds, sets the time.
template <int N, int C>
MatRC<N, C> cholesky_solve(const MatRC<N, N>& L, const MatRC<N, C>& b) {
  VecM<N> inv;
  for (int i = 0; i < N; ++i) inv(i) = 1.0 / L(i, i);
  MatRC<N, C> x = b;
  for (int c = 0; c < C; ++c) {
    for (int i = 0; i < N; ++i) {
      double s = x(i, c);
      for (int k = 0; k < i; ++k) s -= L(i, k) * x(k, c);
      x(i, c) = s * inv(i);
    }
    for (int i = N - 1; i >= 0; --i) {
      double s = x(i, c);
      for (int k = i + 1; k < N; ++k) s -= L(k, i) * x(k, c);
      x(i, c) = s * inv(i);
    }
  }
  return x;
}

// νᵀ (L Lᵀ)⁻¹ ν = ‖L⁻¹ν‖² (one forward substitution).
template <int N>
double cholesky_nis(const MatRC<N, N>& L, const VecM<N>& v) {
  VecM<N> y;
  for (int i = 0; i < N; ++i) {
    double s = v(i);
    for (int k = 0; k < i; ++k) s -= L(i, k) * y(k);
    y(i) = s / L(i, i);
  }
  return y.squaredNorm();
}

// Σ_i w_i e_i e_iᵀ over the columns e_i of E with the unscented weights: w0 for the
// central column, one w for all the others (eq. 11), so w0 e_0 e_0ᵀ + w Σ_{i>0} e_i e_iᵀ
// (one product per term fewer). The lower triangle only, mirrored, so the result is
// exactly symmetric and costs (R+1)/2R of the full product.
template <int R, int C>
MatRC<R, R> weighted_gram(const MatRC<R, C>& E, double w0, double w) {
  MatRC<R, R> G;
  for (int j = 0; j < R; ++j) {
    for (int i = j; i < R; ++i) {
      double s = 0.0;
      for (int k = 1; k < C; ++k) s += E(i, k) * E(j, k);
      s = w0 * E(i, 0) * E(j, 0) + w * s;
      G(i, j) = s;
      G(j, i) = s;
    }
  }
  return G;
}

// What the filter predicts for one measurement, before it is applied.
template <int N, int M>
struct Innovation {
  VecM<M> predicted = VecM<M>::Zero();       // ŷ, eq. 19
  VecM<M> residual = VecM<M>::Zero();        // ν = y − ŷ (the caller's ⊟ for angles)
  MatRC<M, M> spread = MatRC<M, M>::Zero();  // Σ W_c (y_i − ŷ)(y_i − ŷ)ᵀ, eq. 20 without R
  MatRC<M, M> noise = MatRC<M, M>::Zero();   // R
  MatRC<M, M> S = MatRC<M, M>::Zero();       // spread + R, eq. 20
  MatRC<N, M> cross = MatRC<N, M>::Zero();   // P_xy, eq. 21
  double nis = 0.0;                          // νᵀ S⁻¹ ν (normalised innovation squared)
  bool valid = false;                        // S positive definite and ν finite
  MatRC<M, M> S_chol = MatRC<M, M>::Zero();  // lower Cholesky factor of S

  // Replace R (adaptive trust), keeping the sigma-point statistics.
  void set_noise(const MatRC<M, M>& R) {
    noise = R;
    S = spread + R;
    valid = cholesky<M>(S, S_chol) && residual.allFinite();
    nis = valid ? cholesky_nis<M>(S_chol, residual) : 0.0;
  }
};

// Health of the covariance: how often a factorisation had to be rescued.
struct UkfHealth {
  std::uint32_t cholesky_repairs = 0;   // P symmetrised and regularised, then factorised
  std::uint32_t covariance_resets = 0;  // P replaced by the reset covariance
  std::uint32_t rejected_updates = 0;   // update() called with an invalid innovation
};

// Manifold concept:
//   using State = ...;  static constexpr int kDim = N;
//   static State plus(const State&, const VecM<N>&);          // x ⊞ δ
//   static VecM<N> minus(const State& a, const State& b);     // a ⊟ b, so b ⊞ (a ⊟ b) = a
// optionally, when x ⊞ δ and x ⊞ −δ share work (a norm, a square root):
//   static void plus_pair(const State& x, const VecM<N>& d, State& plus_d, State& minus_d);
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
    const double wi = 1.0 / (2.0 * (n + lambda));  // eq. 11; W_m0 + 2n·W_i = 1 exactly
    wm_.setConstant(wi);
    wc_.setConstant(wi);
    wm_(0) = lambda / (n + lambda);                                       // eq. 10
    wc_(0) = wm_(0) + (1.0 - config.alpha * config.alpha + config.beta);  // eq. 10
  }

  // Weights, for tests: mean weights sum to one.
  double mean_weight(int i) const { return wm_(i); }
  double cov_weight(int i) const { return wc_(i); }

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
    dev_.col(0).setZero();
    for (int i = 1; i < kSigma; ++i) dev_.col(i) = Manifold::minus(sigma_[i], centre);
    const Tangent mean = dev_.lazyProduct(wm_);
    x_ = Manifold::plus(centre, mean);
    dev_.colwise() -= mean;
    P_ = weighted_gram<N, kSigma>(dev_, wc_(0), wc_(1)) +
         Q;  // exactly symmetric (Q is a covariance)
  }

  // Eqs. 18-21 for a measurement y = h(x) + v, v ~ N(0, R). Sigma points are
  // redrawn from P⁻ (eq. 18). `residual(y, y_i)` is y ⊟ y_i for the measurement
  // space (plain subtraction for vectors, wrapped difference for angles).
  // h is h(X_i), or h(X_i, δ_i) when it also wants δ_i = X_i ⊟ x⁻, which the sigma
  // points carry exactly (±γ L_i) and which a measurement of the local rotation would
  // otherwise recompute with a ⊟ per point.
  template <int M, class Measure, class Residual>
  Innovation<N, M> innovation(Measure&& h, const VecM<M>& y, const MatRC<M, M>& R,
                              Residual&& residual) {
    draw_sigma_points();
    auto h_at = [&](int i) -> VecM<M> {
      if constexpr (std::is_invocable_v<Measure&, const State&, const Tangent&>)
        return h(sigma_[i], Tangent(dev_.col(i)));
      else
        return h(sigma_[i]);
    };
    const VecM<M> y0 = h_at(0);
    // Deviations about the central point, so that wrapped measurements average correctly.
    MatRC<M, kSigma> ey;
    ey.col(0).setZero();
    for (int i = 1; i < kSigma; ++i) ey.col(i) = residual(h_at(i), y0);
    const VecM<M> mean_dev = ey.lazyProduct(wm_);
    ey.colwise() -= mean_dev;
    Innovation<N, M> inn;
    inn.predicted = y0 + mean_dev;
    inn.residual = residual(y, y0) - mean_dev;
    inn.spread = weighted_gram<M, kSigma>(ey, wc_(0), wc_(1));
    // P_xy = Σ W_c (X_i ⊟ x⁻)(y_i − ŷ)ᵀ, where X_i ⊟ x⁻ is exactly ±γ L_i by construction
    // (no ⊟ needed) and zero for the central point: each ± pair contributes
    // W γ L_i (y_{+i} − y_{−i})ᵀ, in which the mean ŷ cancels; half the products.
    MatRC<M, N> apart;
    for (int i = 0; i < N; ++i) apart.col(i) = ey.col(1 + i) - ey.col(1 + N + i);
    inn.cross = wc_(1) * dev_.template middleCols<N>(1).lazyProduct(apart.transpose());
    inn.set_noise(R);
    return inn;
  }

  template <int M, class Measure>
  Innovation<N, M> innovation(Measure&& h, const VecM<M>& y, const MatRC<M, M>& R) {
    return innovation<M>(h, y, R,
                         [](const VecM<M>& a, const VecM<M>& b) { return VecM<M>(a - b); });
  }

  // Eqs. 22-23: K = P_xy S⁻¹, x⁺ = x⁻ ⊞ Kν, P⁺ = P⁻ − K S Kᵀ = P⁻ − K P_xyᵀ (K S = P_xy,
  // and the second form costs a third less). Returns false (and
  // changes nothing) for an invalid innovation.
  template <int M>
  bool update(const Innovation<N, M>& inn) {
    if (!inn.valid) {
      ++health_.rejected_updates;
      return false;
    }
    // K = P_xy S⁻¹, computed as (S⁻¹ P_xyᵀ)ᵀ with the Cholesky factor (S symmetric).
    const MatRC<N, M> K = cholesky_solve<M, N>(inn.S_chol, inn.cross.transpose()).transpose();
    x_ = Manifold::plus(x_, K * inn.residual);
    const Cov P = P_ - K.lazyProduct(inn.cross.transpose());
    P_ = 0.5 * (P + P.transpose());
    return true;
  }

 private:
  // Eqs. 8-9 (and 14, 18): X_0 = x, X_i = x ⊞ ±γ L_i, L the lower Cholesky factor of P.
  // A factorisation failure never produces NaN: symmetrise and add jitter, and as a
  // last resort fall back to the reset covariance; each rescue is counted.
  void draw_sigma_points() {
    Cov L;
    if (!cholesky<N>(P_, L)) {
      ++health_.cholesky_repairs;
      Cov repaired = 0.5 * (P_ + P_.transpose());
      const double scale = std::max(repaired.diagonal().cwiseAbs().maxCoeff(), 1e-12);
      repaired.diagonal().array() += 1e-9 * scale;
      if (!repaired.allFinite() || !cholesky<N>(repaired, L)) {
        ++health_.covariance_resets;
        repaired = reset_cov_;
        cholesky<N>(repaired, L);
      }
      P_ = repaired;
    }
    sigma_[0] = x_;
    dev_.col(0).setZero();
    for (int i = 0; i < N; ++i) {
      const Tangent d = gamma_ * L.col(i);
      if constexpr (requires(State & out) { Manifold::plus_pair(x_, d, out, out); }) {
        Manifold::plus_pair(x_, d, sigma_[1 + i], sigma_[1 + N + i]);
      } else {
        sigma_[1 + i] = Manifold::plus(x_, d);
        sigma_[1 + N + i] = Manifold::plus(x_, -d);
      }
      dev_.col(1 + i) = d;
      dev_.col(1 + N + i) = -d;
    }
  }

  State x_{};
  Cov P_ = Cov::Identity();
  Cov reset_cov_ = Cov::Identity();
  double gamma_ = 1.0;
  VecM<kSigma> wm_ = VecM<kSigma>::Zero();  // mean weights W_m
  VecM<kSigma> wc_ = VecM<kSigma>::Zero();  // covariance weights W_c
  State sigma_[kSigma]{};
  MatRC<N, kSigma> dev_ = MatRC<N, kSigma>::Zero();  // X_i ⊟ x (after predict: centred on x⁻)
  UkfHealth health_;
};

}  // namespace ftimu
