#include "ftimu/core/fdir/lever_arm.hpp"

#include <algorithm>
#include <cmath>

#include "ftimu/core/estimation/imu_sample.hpp"
#include "ftimu/core/fdir/fdir_config.hpp"

namespace ftimu::detail {
namespace {

Mat3 skew(const Vec3& v) {
  Mat3 m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

// The floor of the learned rms of what the lever arm does not explain (m/s², per
// axis): the data's weight against the prior r = 0 (σ max_offset) is 1/σ², learned
// per unit, so a quiet board converges in one manoeuvre and a vibrating one is not
// over-trusted.
constexpr double kResidualFloor = 0.02;

// Beyond this many σ of the unexplained part a sample weighs less (Huber).
constexpr double kHuber = 3.0;

// The learning's low-pass, in rate time constants (0.1 s at the default).
constexpr double kLearnSmoothing = 5.0;

}  // namespace

void LeverArmEstimator::update_rate(const Vec3& rate, bool valid, std::int64_t t_ns,
                                    const LeverArmConfig& cfg) {
  dt_ = last_ns_ < 0 ? 0.0 : std::clamp(ns_to_seconds(t_ns - last_ns_), 0.0, 0.1);
  last_ns_ = t_ns;
  if (!valid || !rate.allFinite()) {
    dt_ = 0.0;  // nothing learned from this set; the motion terms hold
    return;
  }
  if (!rate_valid_) {
    rate_lp_ = rate;
    rate_dot_.setZero();
    rate_valid_ = true;
    dt_ = 0.0;
    return;
  }
  if (!(dt_ > 0.0)) return;
  const Vec3 previous = rate_lp_;
  rate_lp_ += dt_ / (cfg.rate_time_constant + dt_) * (rate - rate_lp_);
  rate_dot_ = (rate_lp_ - previous) / dt_;
}

Mat3 LeverArmEstimator::motion() const {
  const Mat3 w = skew(rate_lp_);
  return skew(rate_dot_) + w * w;
}

Vec3 LeverArmEstimator::compensate(int i, const Vec3& accel) const {
  const Vec3& r = position(i);
  if (r.isZero()) return accel;
  return accel - rate_dot_.cross(r) - rate_lp_.cross(rate_lp_.cross(r));
}

void LeverArmEstimator::learn(const std::array<Vec3, kMaxImus>& accel, ImuSet imus,
                              const LeverArmConfig& cfg) {
  if (!(cfg.time_constant > 0.0) || !(dt_ > 0.0) || imus.size() < 2) return;
  // The band-pass of both sides: a low-pass of kLearnSmoothing rate time constants
  // (the differentiated rate's noise would bias the fit towards zero and turn it:
  // 0.095 m at 45° instead of 0.10 m along y on an ANSFL pair), then the running mean
  // of time_constant / 10 removed (a part's static offset, gravity's slow turn). That
  // mean starts as a running mean of the samples so far: started from the first
  // sample of a vibrating unit (σ 6 m/s² on a DOT), its error decayed over seconds and
  // put 0.19 m into the first fit of a 0.1 m pair, which the healthy spreads learned.
  const double fast = dt_ / (kLearnSmoothing * cfg.rate_time_constant + dt_);
  const double hp = 0.1 * cfg.time_constant;
  const auto running = [&](double age) { return dt_ / std::min(age, hp); };
  if (motion_age_ == 0.0) motion_lp_ = motion();
  motion_lp_ += fast * (motion() - motion_lp_);
  motion_age_ += dt_;
  motion_mean_ += running(motion_age_) * (motion_lp_ - motion_mean_);
  const Mat3 regressor = motion_lp_ - motion_mean_;
  // Nothing is fitted before the low-pass has settled.
  const double settle = 10.0 * kLearnSmoothing * cfg.rate_time_constant;
  Vec3 mean = Vec3::Zero();
  int primed = 0;
  for (int i = 0; i < kMaxImus; ++i) {
    if (!imus.contains(i)) continue;
    Unit& u = unit_[static_cast<std::size_t>(i)];
    if (!u.primed) {
      u.accel_lp = accel[static_cast<std::size_t>(i)];
      u.primed = true;
      u.primed_age = 0.0;
    }
    u.accel_lp += fast * (accel[static_cast<std::size_t>(i)] - u.accel_lp);
    u.primed_age += dt_;
    u.accel_mean += running(u.primed_age) * (u.accel_lp - u.accel_mean);
    mean += u.accel_lp - u.accel_mean;
    ++primed;
  }
  if (primed < 2) return;
  mean /= primed;
  // Exponential memory of time_constant; the prior keeps its weight (a ridge), so an
  // unexcited axis stays at 0 instead of drifting on noise.
  const double keep = std::exp(-dt_ / cfg.time_constant);
  const double prior = 1.0 / (cfg.max_offset * cfg.max_offset);
  for (int i = 0; i < kMaxImus; ++i) {
    Unit& u = unit_[static_cast<std::size_t>(i)];
    if (!imus.contains(i) || !u.primed || u.primed_age < settle) continue;
    const Vec3 e = (u.accel_lp - u.accel_mean) - mean;
    // The unexplained variance: from an assumed (1 m/s²)² it follows the fit's residual
    // with time_constant / 10, so the first samples of a quiet board cannot claim its
    // floor at once. Once it has, a sample beyond kHuber of its σ counts as kHuber σ and
    // weighs less (Huber): a fault that has not yet crossed the automaton's threshold (a
    // bias hidden in vibration) must neither turn the fit nor teach it a wider noise.
    const double var = std::max(u.residual_var, kResidualFloor * kResidualFloor);
    const double sq = (e - regressor * u.r).squaredNorm() / 3.0;
    const bool learned = u.residual_age >= settle;
    const double huber = learned && sq > kHuber * kHuber * var ? kHuber * std::sqrt(var / sq) : 1.0;
    u.residual_age += dt_;
    u.residual_var += dt_ / (hp + dt_) * (std::min(sq, kHuber * kHuber * var) - u.residual_var);
    const double w = huber * dt_ / var;
    u.info = keep * u.info + w * regressor.transpose() * regressor;
    u.moment = keep * u.moment + w * regressor.transpose() * e;
    Vec3 r = (u.info + prior * Mat3::Identity()).ldlt().solve(u.moment);
    const double n = r.norm();
    if (n > cfg.max_offset) r *= cfg.max_offset / n;
    if (r.allFinite()) u.r = r;
  }
}

}  // namespace ftimu::detail
