// The attitude UKF's state, its manifold, and its process and output models
// (the paper's eqs. 3-4), written so that the filter can work in the tangent space
// at the estimate: every sigma point is x ⊞ δ, and both models take δ directly.
#pragma once

#include "ftimu/core/estimation/plain_matrix.hpp"
#include "ftimu/core/estimation/rotation.hpp"
#include "ftimu/core/estimation/ukf.hpp"

namespace ftimu {

struct AttitudeState {
  Quat q = Quat::Identity();  // body to NED
  Vec3 b = Vec3::Zero();      // gyro bias, rad/s (measured = true + b)
};

// The same as the UKF keeps it between steps: plain numbers, so that the filter's state
// is trivially copyable (plain_matrix.hpp).
struct StoredAttitudeState {
  PlainQuat q;
  PlainVec3 b;
};

// ⊞ and ⊟ use the Gibbs (Rodrigues-parameter) chart δθ = 2·vec(r)/w(r): an exact
// inverse pair, equal to the rotation vector to first order (2·tan(θ/2) = θ +
// θ³/12), and free of transcendental functions — the UKF evaluates them 50 times
// a step. The chart covers every rotation but π, far beyond any sigma spread.
// Physics (the gyro integration) keeps the exact exponential map.
struct AttitudeManifold {
  using State = AttitudeState;
  using Stored = StoredAttitudeState;
  static constexpr int kDim = 6;
  static State load(const Stored& s) { return {Quat(s.q.view()), Vec3(s.b.view())}; }
  // In place: the UKF stores every estimate it computes, and a temporary Stored would be
  // filled twice (its defaults, then the numbers).
  static void store(const State& x, Stored& out) {
    out.q.view() = x.q;
    out.b.view() = x.b;
  }
  static Quat chart_exp(const Vec3& d) {
    const double k = 1.0 / std::sqrt(1.0 + 0.25 * d.squaredNorm());
    return Quat(k, 0.5 * k * d.x(), 0.5 * k * d.y(), 0.5 * k * d.z());
  }
  // Sign-free and scale-free: any positive multiple of r gives the same δθ, so a
  // product of unnormalised chart quaternions may be read without normalising it.
  static Vec3 chart_log(const Quat& r) { return (2.0 / r.w()) * r.vec(); }
  static State plus(const State& x, const VecM<6>& d) {
    State out;
    out.q = x.q * chart_exp(d.head<3>());
    out.b = x.b + d.tail<3>();
    return out;
  }
  static VecM<6> minus(const State& a, const State& b) {
    VecM<6> d;
    d.head<3>() = chart_log(b.q.conjugate() * a.q);
    d.tail<3>() = a.b - b.b;
    return d;
  }
};

// Eq. 3 over one sample interval: q ← q ⊗ exp((ω − b) dt), b ← b·e^(−dt/τ_b). A
// sampled gyro reports the rate averaged over the interval that ends at its
// timestamp, so the rate is held over the interval and the exponential map
// integrates it exactly.
class GyroProcess {
 public:
  // x: the state before the step; decay = e^(−dt/τ_b).
  GyroProcess(const AttitudeState& x, const Vec3& omega, double dt, double decay)
      : x_(x), rate_(omega - x.b), dt_(dt), decay_(decay), turn_(quat_exp(rate_ * dt)) {}

  // f(x): the propagated centre.
  AttitudeState centre() const { return {x_.q * turn_, x_.b * decay_}; }

  // The bias evolves on its own and linearly (b ← a·b): the UKF sums its covariance
  // block in closed form, and operator() returns only the attitude part.
  static constexpr int kLinearTail = 3;
  double tail_gain() const { return decay_; }

  // The attitude part of f(x ⊞ δ) ⊟ f(x) (the bias part is decay·δb). The sigma
  // point's attitude x.q ⊗ δq propagates to x.q ⊗ δq ⊗ exp((ω − b − δb) dt), so seen
  // from the propagated centre x.q ⊗ exp((ω − b) dt) it is
  // exp((ω − b) dt)⁻¹ ⊗ δq ⊗ exp((ω − b − δb) dt): x.q cancels, and δq may stay the
  // unnormalised (1, δθ/2) since the chart is scale-free.
  Vec3 operator()(const VecM<6>& d) const {
    const Vec3 dtheta = d.head<3>();
    const Quat own_turn = quat_exp((rate_ - d.tail<3>()) * dt_);
    Quat seen = turn_.conjugate();
    // P's bias columns carry no rotation (three comparisons: Eigen's != is a reduction)
    if (dtheta.x() != 0.0 || dtheta.y() != 0.0 || dtheta.z() != 0.0)
      seen = seen * Quat(1.0, 0.5 * dtheta.x(), 0.5 * dtheta.y(), 0.5 * dtheta.z());
    return AttitudeManifold::chart_log(seen * own_turn);
  }

 private:
  AttitudeState x_;
  Vec3 rate_;  // ω − b, the same for every sigma point
  double dt_;
  double decay_;
  Quat turn_;  // exp((ω − b) dt)
};

// C_BE(q)·v_E (eq. 4's output map) for the sigma point q = q̂ ⊗ δq(δθ), given
// v = C_BE(q̂)·v_E: C_BE(q̂ ⊗ δq) = R(δq)ᵀ·C_BE(q̂). With δq ∝ (1, u), u = δθ/2,
// R(δq)ᵀ v = v + 2·(u × (u × v) − u × v)/(1 + |u|²): one division and no
// quaternion product per sigma point.
inline Vec3 seen_from_offset(const Vec3& v, const Vec3& dtheta) {
  const Vec3 u = 0.5 * dtheta;
  const Vec3 uv = u.cross(v);
  return v + (2.0 / (1.0 + u.squaredNorm())) * (u.cross(uv) - uv);
}

}  // namespace ftimu
