// A generic unscented Kalman filter on a manifold, fixed-size, allocation-free.
//
// The state lives on a manifold (here: unit quaternion × R³); its uncertainty is
// an N-dimensional Gaussian in the tangent space at the estimate, and the
// manifold supplies ⊞ (retract) and ⊟ (local difference). This keeps the
// quaternion a rotation at every step (docs/PAPER-NOTES.md: no averaging of four free
// numbers, no additive Kalman correction of a quaternion).
//
// Sigma points and weights: the scaled unscented transform of the paper's
// eqs. 7-12 with λ = α²(n+κ) − n; its weights sum to one (eq. 16 does not).
// Predict (eqs. 14-17), innovation (eqs. 18-21) and update (eqs. 22-23) are
// separate calls so that a fault monitor can read each innovation, its
// covariance and NIS before the correction is applied.
//
// What evolves (estimate, covariance, rescue counts) is a UkfState the caller owns and
// passes to each call; the filter object holds only what follows from its configuration
// (the weights) and per-call scratch. So an owner can save and restore its whole state,
// the UKF's part included, as one plain struct (attitude_filter_state.hpp).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <type_traits>

#include "ftimu/core/estimation/filter_config.hpp"
#include "ftimu/core/estimation/plain_matrix.hpp"

namespace ftimu {

template <int M>
using VecM = Eigen::Matrix<double, M, 1>;
template <int R, int C>
using MatRC = Eigen::Matrix<double, R, C>;

// Cholesky factor L (A = L Lᵀ, lower) of a small fixed-size symmetric matrix.
// Hand-rolled because at n ≤ 6 Eigen's LLT spends more on its norm estimate and
// blocking than on the factorisation. False when A is not positive definite or
// not finite (NaN fails every comparison, so it is caught here too). Every loop is
// unrolled completely (the sizes are compile-time constants): the rows of a column are
// then independent chains the CPU runs side by side, where a loop would run them one
// after the other, and the arithmetic and its order stay exactly those of the loops.
template <int N, class Derived>
bool cholesky(const Eigen::MatrixBase<Derived>& A, MatRC<N, N>& L) {
  L.setZero();
#pragma GCC unroll 8
  for (int j = 0; j < N; ++j) {
    double d = A(j, j);
#pragma GCC unroll 8
    for (int k = 0; k < j; ++k) d -= L(j, k) * L(j, k);
    if (!(d > 0.0) || !std::isfinite(d)) return false;
    const double ljj = std::sqrt(d);
    L(j, j) = ljj;
    const double inv = 1.0 / ljj;
#pragma GCC unroll 8
    for (int i = j + 1; i < N; ++i) {
      double s = A(i, j);
#pragma GCC unroll 8
      for (int k = 0; k < j; ++k) s -= L(i, k) * L(j, k);
      L(i, j) = s * inv;
    }
  }
  return true;
}

// y = L⁻¹ b for each column of b (forward substitution, L lower): one division per
// row, since at this size the divisions' latency, not the multiply-adds, sets the time.
// Unrolled completely, as cholesky() is, so that the columns run side by side.
template <int N, int C>
MatRC<N, C> forward_substitute(const MatRC<N, N>& L, const MatRC<N, C>& b) {
  VecM<N> inv;
  for (int i = 0; i < N; ++i) inv(i) = 1.0 / L(i, i);
  MatRC<N, C> y = b;
#pragma GCC unroll 8
  for (int c = 0; c < C; ++c) {
#pragma GCC unroll 8
    for (int i = 0; i < N; ++i) {
      double s = y(i, c);
#pragma GCC unroll 8
      for (int k = 0; k < i; ++k) s -= L(i, k) * y(k, c);
      y(i, c) = s * inv(i);
    }
  }
  return y;
}

// Σ_i w_i e_i e_iᵀ over the columns e_i of E with the unscented weights: w0 for the
// central column, one w for all the others (eq. 11), so w0 e_0 e_0ᵀ + w Σ_{i>0} e_i e_iᵀ
// (one product per term fewer). The lower triangle only, mirrored, so the result is
// exactly symmetric and costs (R+1)/2R of the full product. Unrolled completely: each
// entry is a chain of C − 1 dependent additions, and the R(R+1)/2 chains then overlap.
template <int R, int C>
MatRC<R, R> weighted_gram(const MatRC<R, C>& E, double w0, double w) {
  MatRC<R, R> G;
#pragma GCC unroll 8
  for (int j = 0; j < R; ++j) {
#pragma GCC unroll 8
    for (int i = j; i < R; ++i) {
      double s = 0.0;
#pragma GCC unroll 16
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
  double nis = 0.0;    // νᵀ S⁻¹ ν = ‖L⁻¹ν‖² (normalised innovation squared)
  bool valid = false;  // S positive definite and ν finite
  MatRC<M, M> S_chol = MatRC<M, M>::Zero();  // L, the lower Cholesky factor of S
  VecM<M> whitened = VecM<M>::Zero();        // L⁻¹ν

  // Replace R (adaptive trust), keeping the sigma-point statistics.
  void set_noise(const MatRC<M, M>& R) {
    noise = R;
    S = spread + R;
    valid = cholesky<M>(S, S_chol) && residual.allFinite();
    whitened = valid ? forward_substitute<M, 1>(S_chol, residual) : VecM<M>::Zero();
    nis = whitened.squaredNorm();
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
// and optionally, when State is not trivially copyable (Eigen members), a plain form
// that UkfState keeps instead:
//   using Stored = ...;  static State load(const Stored&);  static void store(const State&,
//   Stored&);

// How a UkfState keeps the manifold's state: as the State itself, or as its Stored form.
template <class Manifold>
struct StateStorage {
  using State = typename Manifold::State;
  using Type = State;
  static const State& load(const Type& s) { return s; }
  static void store(const State& x, Type& out) { out = x; }
};
template <class Manifold>
requires requires {
  typename Manifold::Stored;
}
struct StateStorage<Manifold> {
  using State = typename Manifold::State;
  using Type = typename Manifold::Stored;
  static State load(const Type& s) { return Manifold::load(s); }
  static void store(const State& x, Type& out) { Manifold::store(x, out); }
};

// What of a UKF evolves from one call to the next. Trivially copyable when the
// manifold's stored state is.
template <class Manifold>
struct UkfState {
  static constexpr int N = Manifold::kDim;
  using Storage = StateStorage<Manifold>;
  using State = typename Manifold::State;
  using Cov = MatRC<N, N>;

  typename Storage::Type x{};  // the estimate
  PlainMatrix<N, N> P = PlainMatrix<N, N>::identity();
  PlainMatrix<N, N> reset_cov = PlainMatrix<N, N>::identity();  // P's fallback, see below
  UkfHealth health;

  // Eq. 13. `reset_cov` is what P falls back to if it can no longer be factorised.
  void reset(const State& x0, const Cov& P0) {
    Storage::store(x0, x);
    P.view() = P0;
    reset_cov.view() = P0;
  }
  decltype(auto) estimate() const { return Storage::load(x); }
  // Replace the estimate, keeping P (e.g. a heading alignment about earth z).
  void set_estimate(const State& x1) { Storage::store(x1, x); }
  Eigen::Map<const Cov> covariance() const { return P.view(); }
};

template <class Manifold>
class UnscentedKalmanFilter {
 public:
  static constexpr int N = Manifold::kDim;
  static constexpr int kSigma = 2 * N + 1;
  using State = typename Manifold::State;
  using Memory = UkfState<Manifold>;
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

  // Eqs. 14-17: x⁻ = E[f(X_i)], P⁻ = Σ W_c (X_i ⊟ x⁻)(X_i ⊟ x⁻)ᵀ + Q.
  // f: State(const State&), the process model for this step.
  template <class Process>
  void predict(Memory& s, Process&& f, const Cov& Q) {
    const State x = s.estimate();
    const State centre = f(x);
    predict_local(
        s, centre,
        [&](const Tangent& d) { return Manifold::minus(f(Manifold::plus(x, d)), centre); }, Q);
  }

  // The same prediction in the tangent space, the error-state form of USQUE (Crassidis &
  // Markley 2003): centre = f(x), and deviation(δ) = f(x ⊞ δ) ⊟ f(x) for each sigma
  // offset δ = ±γ L_i. For a process that is a group product, like the attitude's
  // q ⊗ exp(ω dt), x cancels from that difference in closed form, so the sigma points
  // need never be formed on the manifold (two quaternion products a point fewer).
  //
  // A process whose last T components evolve on their own and linearly, δ_t ← a·δ_t
  // (a gyro bias as a first-order Markov process), may say so with
  //   static constexpr int kLinearTail = T;  double tail_gain() const;  // a
  // and deviation(δ) then returns only the first N − T components. That block's
  // unscented sums are known in closed form, since the ± offsets cancel in the mean and
  // 2·W·γ² = 1 (eq. 11): P⁻_tt = a² P_tt and P⁻_ht = a·W·γ Σ_i (d_{+i} − d_{−i}) L_t,iᵀ,
  // so only the head block is summed over the points (half the products of P⁻).
  template <class Deviation>
  void predict_local(Memory& s, const State& centre, Deviation&& deviation, const Cov& Q) {
    draw_sigma_points<false>(s);
    using Process = std::remove_cvref_t<Deviation>;
    constexpr int T = linear_tail<Process>();
    constexpr int H = N - T;
    static_assert(T >= 0 && T < N, "a linear tail is a proper part of the state");
    MatRC<H, kSigma> head;  // deviations of the non-linear part; the centre's is zero
    head.col(0).setZero();
    for (int i = 1; i < kSigma; ++i) head.col(i) = deviation(Tangent(dev_.col(i)));
    // Mean on the manifold: average the tangent vectors about the propagated
    // central point; one step is exact to second order for the small spreads here.
    const VecM<H> mean = head.lazyProduct(wm_);
    Tangent step = Tangent::Zero();
    step.template head<H>() = mean;
    for (int i = 0; i < kSigma; ++i)
      head.col(i) -= mean;  // colwise() -= is an out-of-line loop here
    Cov P;
    P.template topLeftCorner<H, H>() = weighted_gram<H, kSigma>(head, wc_(0), wc_(1));
    if constexpr (T > 0) {
      const double a = deviation.tail_gain();
      MatRC<H, T> cross = MatRC<H, T>::Zero();
      for (int i = 0; i < N; ++i)  // dev_'s tail rows still hold the offsets γ L_t,i
        cross += (head.col(1 + i) - head.col(1 + N + i)) *
                 dev_.col(1 + i).template tail<T>().transpose();
      cross *= a * wc_(1);
      P.template topRightCorner<H, T>() = cross;
      P.template bottomLeftCorner<T, H>() = cross.transpose();
      P.template bottomRightCorner<T, T>() =
          (a * a) * s.P.view().template bottomRightCorner<T, T>();
    }
    s.P.view() = P + Q;  // exactly symmetric: the blocks mirror each other, P and Q are symmetric
    // Last: a store through `s` may, for all the compiler knows, alias this filter's own
    // arrays, which would then be reloaded.
    s.set_estimate(Manifold::plus(centre, step));
  }

  // Eqs. 18-21 for a measurement y = h(x) + v, v ~ N(0, R). Sigma points are
  // redrawn from P⁻ (eq. 18). `residual(y, y_i)` is y ⊟ y_i for the measurement
  // space (plain subtraction for vectors, wrapped difference for angles).
  template <int M, class Measure, class Residual>
  Innovation<N, M> innovation(Memory& s, Measure&& h, const VecM<M>& y, const MatRC<M, M>& R,
                              Residual&& residual) {
    draw_sigma_points<true>(s);
    Innovation<N, M> inn;
    innovation_at<N>(
        inn, [&](int i) -> VecM<M> { return h(sigma_[i]); }, y, R, residual);
    return inn;
  }

  template <int M, class Measure>
  Innovation<N, M> innovation(Memory& s, Measure&& h, const VecM<M>& y, const MatRC<M, M>& R) {
    return innovation<M>(s, h, y, R, minus_vector<M>);
  }

  // The same with the measurement written as a function of the sigma offset,
  // h_local(δ) = h(x⁻ ⊞ δ): a caller that has h(x⁻)'s parts at hand (a rotation of a
  // predicted vector, the yaw of δ itself) then never forms the points on the manifold.
  template <int M, class Measure, class Residual>
  Innovation<N, M> innovation_local(Memory& s, Measure&& h_local, const VecM<M>& y,
                                    const MatRC<M, M>& R, Residual&& residual) {
    Innovation<N, M> inn;
    innovation_head<N>(inn, s, h_local, y, R, residual);
    return inn;
  }

  template <int M, class Measure>
  Innovation<N, M> innovation_local(Memory& s, Measure&& h_local, const VecM<M>& y,
                                    const MatRC<M, M>& R) {
    return innovation_local<M>(s, h_local, y, R, minus_vector<M>);
  }

  // innovation_local for a measurement of the first H components of the state alone
  // (the attitude, H = 3, of an accelerometer or a heading): h_head(δ_h) takes the head
  // δ_h of the offset, and the points whose head is zero are not evaluated
  // (innovation_at). Fills `inn` in place, as the step's hot path wants.
  template <int H, int M, class Measure, class Residual>
  void innovation_head(Innovation<N, M>& inn, Memory& s, Measure&& h_head, const VecM<M>& y,
                       const MatRC<M, M>& R, Residual&& residual) {
    draw_sigma_points<false>(s);
    innovation_at<H>(
        inn, [&](int i) -> VecM<M> { return h_head(VecM<H>(dev_.col(i).template head<H>())); }, y,
        R, residual);
  }

  template <int H, int M, class Measure>
  void innovation_head(Innovation<N, M>& inn, Memory& s, Measure&& h_head, const VecM<M>& y,
                       const MatRC<M, M>& R) {
    innovation_head<H>(inn, s, h_head, y, R, minus_vector<M>);
  }

  // Eqs. 22-23: K = P_xy S⁻¹, x⁺ = x⁻ ⊞ Kν, P⁺ = P⁻ − K S Kᵀ. With S = L Lᵀ and
  // Y = L⁻¹ P_xyᵀ, K = Yᵀ L⁻¹, so Kν = Yᵀ (L⁻¹ν) and K S Kᵀ = Yᵀ Y: one forward
  // substitution, no gain matrix, and P⁺ symmetric by construction (its lower
  // triangle, mirrored). Returns false (and changes nothing) for an invalid innovation.
  template <int M>
  static bool update(Memory& s, const Innovation<N, M>& inn) {
    if (!inn.valid) {
      ++s.health.rejected_updates;
      return false;
    }
    const MatRC<M, N> Y = forward_substitute<M, N>(inn.S_chol, inn.cross.transpose());
    s.set_estimate(Manifold::plus(s.estimate(), Y.transpose() * inn.whitened));
    auto P = s.P.view();
#pragma GCC unroll 8
    for (int j = 0; j < N; ++j) {  // unrolled: the N(N+1)/2 dot products overlap
#pragma GCC unroll 8
      for (int i = j; i < N; ++i) {
        const double p = P(i, j) - Y.col(i).dot(Y.col(j));
        P(i, j) = p;
        P(j, i) = p;
      }
    }
    return true;
  }

 private:
  // T of a process that declares a linear tail (see predict_local), else 0.
  template <class Process>
  static constexpr int linear_tail() {
    if constexpr (requires { Process::kLinearTail; })
      return Process::kLinearTail;
    else
      return 0;
  }

  template <int M>
  static VecM<M> minus_vector(const VecM<M>& a, const VecM<M>& b) {
    return a - b;
  }

  // Eqs. 19-21 from the measurements y_i = h_at(i) of the sigma points just drawn, into
  // `inn` (every field is written, so a caller's own Innovation is filled in place rather
  // than zeroed, built and copied). With H < N, h reads only the first H components of
  // the offset: since L is lower triangular, the points ±γ L_i with i ≥ H have a zero
  // head and measure exactly h(x⁻), so they are not evaluated, their deviations are set
  // to zero, and their ± differences (zero) are left out of P_xy.
  template <int H, int M, class AtPoint, class Residual>
  void innovation_at(Innovation<N, M>& inn, AtPoint&& h_at, const VecM<M>& y, const MatRC<M, M>& R,
                     Residual&& residual) {
    static_assert(H >= 1 && H <= N, "h reads a leading part of the offset");
    const VecM<M> y0 = h_at(0);
    // Deviations about the central point, so that wrapped measurements average correctly.
    MatRC<M, kSigma> ey;
    ey.col(0).setZero();
    for (int i = 1; i < kSigma; ++i) {
      if ((i - 1) % N < H)
        ey.col(i) = residual(h_at(i), y0);
      else
        ey.col(i).setZero();
    }
    const VecM<M> mean_dev = ey.lazyProduct(wm_);
    for (int i = 0; i < kSigma; ++i) ey.col(i) -= mean_dev;
    inn.predicted = y0 + mean_dev;
    inn.residual = residual(y, y0) - mean_dev;
    inn.spread = weighted_gram<M, kSigma>(ey, wc_(0), wc_(1));
    // P_xy = Σ W_c (X_i ⊟ x⁻)(y_i − ŷ)ᵀ, where X_i ⊟ x⁻ is exactly ±γ L_i by construction
    // (no ⊟ needed) and zero for the central point: each ± pair contributes
    // W γ L_i (y_{+i} − y_{−i})ᵀ, in which the mean ŷ cancels; half the products.
    MatRC<M, H> apart;
    for (int i = 0; i < H; ++i) apart.col(i) = ey.col(1 + i) - ey.col(1 + N + i);
    inn.cross = wc_(1) * dev_.template middleCols<H>(1).lazyProduct(apart.transpose());
    inn.set_noise(R);
  }

  // Eqs. 8-9 (and 14, 18): the offsets δ_0 = 0, δ_i = ±γ L_i into dev_ (L the lower
  // Cholesky factor of P) and, with kStates, the points X_i = x ⊞ δ_i themselves.
  // A factorisation failure never produces NaN: symmetrise and add jitter, and as a
  // last resort fall back to the reset covariance; each rescue is counted.
  template <bool kStates>
  void draw_sigma_points(Memory& s) {
    Cov L;
    if (!cholesky<N>(s.P.view(), L)) {
      ++s.health.cholesky_repairs;
      Cov repaired = 0.5 * (s.P.view() + s.P.view().transpose());
      const double scale = std::max(repaired.diagonal().cwiseAbs().maxCoeff(), 1e-12);
      repaired.diagonal().array() += 1e-9 * scale;
      if (!repaired.allFinite() || !cholesky<N>(repaired, L)) {
        ++s.health.covariance_resets;
        repaired = s.reset_cov.view();
        cholesky<N>(repaired, L);
      }
      s.P.view() = repaired;
    }
    dev_.col(0).setZero();
    for (int i = 0; i < N; ++i) {
      const Tangent d = gamma_ * L.col(i);
      dev_.col(1 + i) = d;
      dev_.col(1 + N + i) = -d;
    }
    if constexpr (kStates) {
      const State x = s.estimate();
      sigma_[0] = x;
      for (int i = 1; i < kSigma; ++i) sigma_[i] = Manifold::plus(x, Tangent(dev_.col(i)));
    }
  }

  // The weights, from the configuration.
  double gamma_ = 1.0;
  VecM<kSigma> wm_ = VecM<kSigma>::Zero();  // mean weights W_m
  VecM<kSigma> wc_ = VecM<kSigma>::Zero();  // covariance weights W_c
  // Scratch of one call: each call that reads the sigma points draws them first.
  State sigma_[kSigma]{};  // X_i, drawn only for a measurement of the state itself
  MatRC<N, kSigma> dev_ = MatRC<N, kSigma>::Zero();  // δ_i = X_i ⊟ x (after predict: centred on x⁻)
};

}  // namespace ftimu
