#include "ftimu/core/fdir/clock_lag.hpp"

#include <algorithm>
#include <cmath>

#include "ftimu/core/fdir/fdir_config.hpp"

namespace ftimu::detail {
namespace {

// The floor of the learned rms of what the fit leaves (rad/s, per axis): a quiet pair's
// weight against the prior is bounded, as the lever arm's is.
constexpr double kResidualFloor = 0.002;

// Beyond this many σ of the unexplained part a sample weighs less (Huber).
constexpr double kHuber = 3.0;

// The learning's low-pass (s): the lever arm's at its default (lever_arm.cpp), so that
// both fits see the band of the manoeuvres, not the rotors'.
constexpr double kSmoothing = 0.1;

// Prior σ of a unit's scale and cross-axis terms against the others' (MEMS gyros: ±1-3 %
// scale, a degree or two of mounting).
constexpr double kScaleSigma = 0.1;

// The sums are solved this often (s), not at every set: a lag does not change faster,
// and solving at every set cost 0.12 µs of a 3.5 µs duplex pair (ftimu-bench-replay).
// The memory's decay is applied to them as often.
constexpr double kSolveInterval = 0.05;

double lp_gain(double dt, double tau) {
  return dt / (tau + dt);
}

}  // namespace

void ClockLagEstimator::forget(int i) {
  Unit& u = unit_[static_cast<std::size_t>(i)];
  if (!u.primed) return;
  u.primed = false;
  learned_ = ImuSet{};  // the mean is of another set from now on
}

void ClockLagEstimator::reset() {
  for (Unit& u : unit_) u = Unit{};
  learned_ = ImuSet{};
}

void ClockLagEstimator::learn(const std::array<Vec3, kMaxImus>& gyro, ImuSet imus, double dt,
                              const ClockLagConfig& cfg) {
  if (!(cfg.time_constant > 0.0) || !(dt > 0.0) || imus.size() < 2) return;
  // Both sides band-passed alike (lever_arm.cpp): the low-pass, then the running mean of
  // time_constant / 10 removed (a gyro's bias, its slow drift).
  const double fast = lp_gain(dt, kSmoothing);
  const double hp = 0.1 * cfg.time_constant;
  const auto running = [&](double age) { return dt / std::min(age, hp); };
  const double settle = 10.0 * kSmoothing;
  bool restarted = false;
  Vec3 mean_lp = Vec3::Zero();
  Vec3 mean_bp = Vec3::Zero();
  for (int i = 0; i < kMaxImus; ++i) {
    if (!imus.contains(i)) continue;
    Unit& u = unit_[static_cast<std::size_t>(i)];
    const Vec3& g = gyro[static_cast<std::size_t>(i)];
    if (!u.primed) {
      u.gyro_lp = g;
      u.gyro_mean = g;
      u.primed = true;
      u.primed_age = 0.0;
      restarted = true;
    }
    u.gyro_lp += fast * (g - u.gyro_lp);
    u.primed_age += dt;
    u.gyro_mean += running(u.primed_age) * (u.gyro_lp - u.gyro_mean);
    mean_lp += u.gyro_lp;
    mean_bp += u.gyro_lp - u.gyro_mean;
  }
  const double n = imus.size();
  mean_lp /= n;
  mean_bp /= n;
  // dω̄/dt is taken within one set of IMUs only (a member more or less steps the mean).
  if (restarted || imus != learned_) {
    learned_ = imus;
    mean_lp_ = mean_lp;
    mean_dot_mean_.setZero();
    mean_age_ = 0.0;
    return;
  }
  const Vec3 dot = (mean_lp - mean_lp_) / dt;
  mean_lp_ = mean_lp;
  mean_age_ += dt;
  mean_dot_mean_ += running(mean_age_) * (dot - mean_dot_mean_);
  if (mean_age_ < settle) return;
  const Vec3 x = -(dot - mean_dot_mean_);
  const double scale_prior = 1.0 / (kScaleSigma * kScaleSigma);
  const double lag_prior = 1.0 / (cfg.max_lag * cfg.max_lag);
  for (int i = 0; i < kMaxImus; ++i) {
    Unit& u = unit_[static_cast<std::size_t>(i)];
    if (!imus.contains(i) || u.primed_age < settle) continue;
    const Vec3 e = (u.gyro_lp - u.gyro_mean) - mean_bp;
    // The unexplained variance: a running mean of the fit's residual from the first
    // sample, then a low-pass of time_constant / 10. Not from an assumed large value, as
    // the lever arm's is: a gyro's residual is a few mrad/s, and from (1 rad/s)² the
    // weights took 30-50 s to outgrow the prior, so a 10 ms lag was still unlearned when
    // the first manoeuvre came. Once learned, a sample beyond kHuber σ weighs less, so a
    // fault below the automaton's threshold neither turns the fit nor widens it.
    const double var = std::max(u.residual_var, kResidualFloor * kResidualFloor);
    const double sq = (e - u.cross.transpose() * mean_bp - x * u.lag).squaredNorm() / 3.0;
    const bool learned = u.residual_age >= settle;
    const double huber = learned && sq > kHuber * kHuber * var ? kHuber * std::sqrt(var / sq) : 1.0;
    u.residual_age += dt;
    u.residual_var += running(u.residual_age) *
                      ((learned ? std::min(sq, kHuber * kHuber * var) : sq) - u.residual_var);
    const double w = huber * dt / var;
    Sums& b = u.batch;
    const Vec3 w_omega = w * mean_bp;
    b.omega_omega += w_omega * mean_bp.transpose();
    b.omega_x += w_omega * x.transpose();
    b.x_x += w * x.squaredNorm();
    b.omega_e += w_omega * e.transpose();
    b.x_e += w * x.dot(e);
    u.unsolved += dt;
    if (u.unsolved < kSolveInterval) continue;
    Sums& m = u.memory;
    const double keep = std::exp(-u.unsolved / cfg.time_constant);
    m.omega_omega = keep * m.omega_omega + b.omega_omega;
    m.omega_x = keep * m.omega_x + b.omega_x;
    m.x_x = keep * m.x_x + b.x_x;
    m.omega_e = keep * m.omega_e + b.omega_e;
    m.x_e = keep * m.x_e + b.x_e;
    b = Sums{};
    u.unsolved = 0.0;
    // The normal equations with the ridge prior, the matrix eliminated: with
    // A = Σ w ω̄ω̄ᵀ + I/σ_s², row r of the matrix is A⁻¹(b_r − c_r lag), and the lag
    // solves (x_x + 1/σ_lag² − Σ c_rᵀA⁻¹c_r) lag = x_e − Σ c_rᵀA⁻¹b_r.
    Mat3 a = m.omega_omega;
    a.diagonal().array() += scale_prior;
    const Eigen::LLT<Mat3> llt(a);
    if (llt.info() != Eigen::Success) continue;
    const Mat3 y = llt.solve(m.omega_x);
    const Mat3 z = llt.solve(m.omega_e);
    const double schur = m.x_x + lag_prior - m.omega_x.cwiseProduct(y).sum();
    const double lag = (m.x_e - m.omega_x.cwiseProduct(z).sum()) / schur;
    if (!(schur > 0.0) || !std::isfinite(lag)) continue;
    u.lag = std::clamp(lag, -cfg.max_lag, cfg.max_lag);
    u.cross = z - y * u.lag;
    // The lag's σ from the normal equations, the samples' correlation over the
    // low-pass counted (about 2 kSmoothing of them are one).
    u.lag_sigma = std::sqrt(2.0 * kSmoothing / schur);
  }
}

}  // namespace ftimu::detail
