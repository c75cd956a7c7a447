#include "ftimu/core/attitude_filter.hpp"

#include <algorithm>
#include <cmath>

namespace ftimu {
namespace {

// Below this fraction of g the accelerometer carries no usable direction (free fall,
// or a sensor reading zero): the step is gyro-only.
constexpr double kMinAccelFraction = 0.2;

Vec3 gravity_specific_force(double g) {
  return Vec3(0.0, 0.0, -g);
}

double heading_of(const Vec3& v_earth) {
  return std::atan2(v_earth.y(), v_earth.x());
}

double dip_of(const Vec3& v_earth) {
  return std::asin(std::clamp(v_earth.z() / v_earth.norm(), -1.0, 1.0));
}

// χ²-gate: inflate the noise so that an outlier's NIS sits on the gate.
double gate_factor(double nis, double gate) {
  return nis > gate ? nis / gate : 1.0;
}

// exp(−x) for x ≥ 0. Per-sample ratios dt/τ are ~1e-2 to 1e-6, where six series
// terms are exact to double precision (first omitted term x⁶/720 < 1.4e-15) and a
// libm call would cost more than the arithmetic around it.
double exp_neg(double x) {
  if (x >= 1e-2) return std::exp(-x);
  return 1.0 - x * (1.0 - x / 2.0 * (1.0 - x / 3.0 * (1.0 - x / 4.0 * (1.0 - x / 5.0))));
}

}  // namespace

AttitudeFilter::AttitudeFilter(const FilterConfig& config) : ukf_(config.unscented) {
  set_config(config);
}

void AttitudeFilter::set_config(const FilterConfig& config) {
  config_ = config;
  ukf_.set_config(config.unscented);
}

const AttitudeFilterCounters& AttitudeFilter::counters() const {
  counters_.ukf = ukf_.health();
  return counters_;
}

void AttitudeFilter::reset(std::int64_t t_ns, const Quat& q, const Vec3& bias,
                           const Vec3& mag_reference) {
  AttitudeState x;
  x.q = q.normalized();
  x.b = bias;
  AttitudeUkf::Cov P = AttitudeUkf::Cov::Zero();
  P.topLeftCorner<3, 3>().diagonal().setConstant(config_.initial_tilt_sigma *
                                                 config_.initial_tilt_sigma);
  P.bottomRightCorner<3, 3>().diagonal().setConstant(config_.initial_bias_sigma *
                                                     config_.initial_bias_sigma);
  ukf_.reset(x, P);
  rest_.reset();
  rest_pending_ = false;
  est_ = AttitudeEstimate{};
  est_.initialized = true;
  est_.t_ns = t_ns;
  set_mag_reference(mag_reference);
  mag_learned_ = mag_reference.squaredNorm() > 0.0;
  last_t_ns_ = t_ns;
  last_gyro_.setZero();
  est_.q = x.q;
  est_.bias = bias;
}

void AttitudeFilter::initialise(const ImuSample& s, bool keep_bias) {
  const double g = config_.gravity;
  if (!s.accel.allFinite() || s.accel.norm() < kMinAccelFraction * g)
    return;  // wait for a usable sample
  const bool use_mag = s.mag_valid && s.mag.allFinite() && s.mag.norm() > 0.0 &&
                       s.accel.normalized().cross(s.mag.normalized()).norm() > 0.1;
  AttitudeState x;
  x.q = use_mag ? attitude_from_accel_mag(s.accel, s.mag, config_.declination)
                : attitude_from_accel(s.accel);
  x.b = keep_bias && est_.initialized ? ukf_.state().b : Vec3::Zero();
  // Initial uncertainty is tilt vs heading in the earth frame; P is body-frame.
  const Mat3 R = body_to_earth(x.q);
  Mat3 P_earth = Mat3::Zero();
  const double heading_sigma = use_mag ? config_.initial_heading_sigma : kPi;
  P_earth.diagonal() << config_.initial_tilt_sigma * config_.initial_tilt_sigma,
      config_.initial_tilt_sigma * config_.initial_tilt_sigma, heading_sigma * heading_sigma;
  AttitudeUkf::Cov P = AttitudeUkf::Cov::Zero();
  P.topLeftCorner<3, 3>() = R.transpose() * P_earth * R;
  const double bias_sigma =
      keep_bias && est_.initialized
          ? std::sqrt(ukf_.covariance().bottomRightCorner<3, 3>().trace() / 3.0)
          : config_.initial_bias_sigma;
  P.bottomRightCorner<3, 3>().diagonal().setConstant(bias_sigma * bias_sigma);
  ukf_.reset(x, P);
  ++counters_.initialisations;
  est_.initialized = true;
  mag_learned_ = use_mag;
  mag_disturbed_s_ = 0.0;
  set_mag_reference(use_mag ? Vec3(R * s.mag) : Vec3::Zero());
  est_.mag_use = use_mag ? MagUse::kLearned : MagUse::kAbsent;
  prior_to_body_ = R.transpose();
  est_.accel_predicted = prior_to_body_ * gravity_specific_force(g);
  strapdown_ = x.q;
  accel_lp1_ = accel_lp2_ = R * s.accel;
  est_.mag_predicted = use_mag ? s.mag : Vec3::Zero();
  est_.accel_nis = est_.heading_nis = est_.heading_residual = 0.0;
  last_t_ns_ = s.t_ns;
  last_gyro_ = s.gyro;
  rest_.reset();
  rest_pending_ = false;
  est_.at_rest = false;
  finish();
}

void AttitudeFilter::set_mag_reference(const Vec3& m_earth) {
  est_.mag_reference = m_earth;
  mag_ref_norm_ = m_earth.norm();
  if (mag_ref_norm_ > 0.0) {
    mag_ref_dip_ = dip_of(m_earth);
    mag_ref_cos_dip_ = std::max(std::cos(mag_ref_dip_), 0.05);  // no blow-up near a magnetic pole
  }
}

// First magnetometer sample after an accelerometer-only start: turn the heading so
// that the tilt-compensated field points to magnetic north (+ declination), then
// take that field as M_E.
void AttitudeFilter::learn_mag_reference(const ImuSample& s) {
  AttitudeState x = ukf_.state();
  const Vec3 m_earth = body_to_earth(x.q) * s.mag;
  const double turn = wrap_pi(config_.declination - heading_of(m_earth));
  x.q = (Quat(Eigen::AngleAxisd(turn, Vec3::UnitZ())) * x.q).normalized();
  ukf_.set_state(x);
  set_mag_reference(body_to_earth(x.q) * s.mag);
  mag_learned_ = true;
  mag_disturbed_s_ = 0.0;
}

bool AttitudeFilter::predict(const ImuSample& s) {
  pending_ = 0;
  if (!est_.initialized) {
    initialise(s, false);
    return false;
  }
  if (!s.gyro.allFinite()) {  // a corrupted sample must not poison the state
    ++counters_.bad_samples;
    return false;
  }
  const double dt = ns_to_seconds(s.t_ns - last_t_ns_);
  if (dt <= 0.0) {
    ++counters_.out_of_order;
    return false;
  }
  if (dt > config_.max_sample_gap) {
    ++counters_.gaps;
    initialise(s, true);
    return false;
  }
  dt_ = dt;
  const Vec3 omega = s.gyro;
  const GyroProcess process(ukf_.state(), omega, dt, exp_neg(dt / config_.gyro_bias_time_constant));
  AttitudeUkf::Cov Q = AttitudeUkf::Cov::Zero();
  Q.topLeftCorner<3, 3>().diagonal().setConstant(config_.gyro_noise_density *
                                                 config_.gyro_noise_density * dt);
  Q.bottomRightCorner<3, 3>().diagonal().setConstant(config_.gyro_bias_random_walk *
                                                     config_.gyro_bias_random_walk * dt);
  ukf_.predict_local(process.centre(), process, Q);
  {
    AttitudeState x = ukf_.state();  // keep |q| = 1 against rounding drift over hours
    x.q = unit(x.q);
    ukf_.set_state(x);
  }
  strapdown_ = unit(strapdown_ * quat_exp((omega - ukf_.state().b) * dt));
  last_t_ns_ = s.t_ns;
  last_gyro_ = s.gyro;
  prior_to_body_ = earth_to_body(ukf_.state().q);
  est_.accel_predicted = prior_to_body_ * gravity_specific_force(config_.gravity);
  est_.mag_predicted = prior_to_body_ * est_.mag_reference;
  const RestVerdict rest = rest_.add(s, config_, rest_window_);
  if (rest != RestVerdict::kOpen) est_.at_rest = rest == RestVerdict::kStill;
  rest_pending_ = rest == RestVerdict::kStill;
  return true;
}

void AttitudeFilter::innovation(const ImuSample& s) {
  pending_ = 0;
  est_.mag_use = MagUse::kAbsent;
  est_.accel_nis = est_.heading_nis = est_.heading_residual = 0.0;
  est_.accel_noise_scale = est_.mag_noise_scale = 1.0;
  const double g = config_.gravity;
  const double accel_norm = s.accel.norm();
  if (!s.accel.allFinite() || accel_norm < kMinAccelFraction * g) return;  // gyro-only step

  const Mat3 R_prior = prior_to_body_.transpose();  // R(x⁻), from predict()
  const Vec3& accel_prior = est_.accel_predicted;   // C_BE(x⁻)·g
  const double rate = 1.0 / dt_;

  // Accelerometer: direction of the specific force (see header), trust falling with
  // |‖a‖ − g|.
  Vec3 accel_used = s.accel;
  if (config_.accel_filter_time_constant > 0.0) {
    const double k = 1.0 - exp_neg(dt_ / config_.accel_filter_time_constant);
    const Mat3 to_strapdown = body_to_earth(strapdown_);
    accel_lp1_ += k * (to_strapdown * s.accel - accel_lp1_);
    accel_lp2_ += k * (accel_lp1_ - accel_lp2_);
    accel_used = to_strapdown.transpose() * accel_lp2_;
  }
  const double accel_dev = std::abs(accel_norm - g) / g;
  const double accel_scale =
      1.0 + (accel_dev / config_.accel_norm_tolerance) * (accel_dev / config_.accel_norm_tolerance);
  const double accel_var =
      config_.accel_noise_density * config_.accel_noise_density * rate * accel_scale;
  const double used_norm = accel_used.norm();
  if (used_norm < kMinAccelFraction * g) return;
  const Vec3 accel_dir = accel_used * (g / used_norm);

  // Magnetometer: decide whether this sample may be fused.
  double mag_var = 0.0;
  double heading_error = 0.0;
  if (s.mag_valid && s.mag.allFinite() && s.mag.norm() > 0.0) {
    if (!mag_learned_) {
      learn_mag_reference(s);
      est_.mag_use = MagUse::kLearned;
    } else {
      const Vec3 m_earth = R_prior * s.mag;
      const double m_norm = s.mag.norm();
      double norm_dev = std::abs(m_norm - mag_ref_norm_) / mag_ref_norm_;
      double dip_dev =
          std::abs(std::asin(std::clamp(m_earth.z() / m_norm, -1.0, 1.0)) - mag_ref_dip_);
      const bool disturbed = norm_dev > config_.mag_reject_norm || dip_dev > config_.mag_reject_dip;
      if (disturbed) {
        mag_disturbed_s_ += dt_;
        est_.mag_use = MagUse::kRejected;
        ++counters_.mag_rejected;
        if (config_.mag_relearn_after > 0.0 && mag_disturbed_s_ >= config_.mag_relearn_after) {
          // A field that has stayed away from M_E this long is the new normal
          // (another site, a changed airframe): adopt it at the current heading.
          set_mag_reference(m_earth);
          norm_dev = dip_dev = 0.0;
          mag_disturbed_s_ = 0.0;
          est_.mag_use = MagUse::kRelearned;
          ++counters_.mag_relearned;
        }
      } else {
        mag_disturbed_s_ = 0.0;
        est_.mag_use = MagUse::kFused;
      }
      if (est_.mag_use == MagUse::kFused || est_.mag_use == MagUse::kRelearned) {
        const double kn = norm_dev / config_.mag_norm_tolerance,
                     kd = dip_dev / config_.mag_dip_tolerance;
        const double mag_scale = 1.0 + kn * kn + kd * kd;
        // Heading σ from a field error of σ_m·|M_E|: only the horizontal part turns heading.
        mag_var = config_.mag_noise_density * config_.mag_noise_density * rate * mag_scale /
                  (mag_ref_cos_dip_ * mag_ref_cos_dip_);
        // ψ_ref − ψ_m as the signed angle from the measured to the reference horizontal field.
        const Vec3& ref = est_.mag_reference;
        heading_error = std::atan2(m_earth.x() * ref.y() - m_earth.y() * ref.x(),
                                   m_earth.x() * ref.x() + m_earth.y() * ref.y());
        est_.mag_noise_scale = mag_scale;
      }
    }
  }

  if (mag_var > 0.0) {
    // Joint accelerometer-direction + heading update from one sigma-point set.
    const Vec3 up_in_body = R_prior.row(2).transpose();  // earth z in body axes
    auto h = [&](const VecM<6>& d) {
      VecM<4> y;
      y.head<3>() = seen_from_offset(accel_prior, d.head<3>());
      // Earth-frame yaw of X_i relative to x⁻: z of R(x⁻)·(X_i ⊟ x⁻), in the filter's chart.
      y(3) = up_in_body.dot(d.head<3>());
      return y;
    };
    auto residual = [](const VecM<4>& a, const VecM<4>& b) {
      VecM<4> d = a - b;
      d(3) = wrap_pi(d(3));
      return d;
    };
    VecM<4> y;
    y << accel_dir, heading_error;
    MatRC<4, 4> R = MatRC<4, 4>::Zero();
    R.diagonal() << accel_var, accel_var, accel_var, mag_var;
    inn4_ = ukf_.innovation_local<4>(h, y, R, residual);
    // The accelerometer's own NIS: S's leading 3×3 block has the leading block of S's
    // factor as its factor, so the first three components of L⁻¹ν are that block's
    // whitened residual; only when S failed to factorise is the block factorised alone.
    Mat3 Sa;
    if (inn4_.valid)
      est_.accel_nis = inn4_.whitened.head<3>().squaredNorm();
    else if (cholesky<3>(inn4_.S.topLeftCorner<3, 3>(), Sa))
      est_.accel_nis = forward_substitute<3, 1>(Sa, inn4_.residual.head<3>()).squaredNorm();
    else
      est_.accel_nis = 0.0;
    est_.heading_residual = inn4_.residual(3);
    est_.heading_nis = inn4_.residual(3) * inn4_.residual(3) / inn4_.S(3, 3);
    const double fa = gate_factor(est_.accel_nis, config_.accel_gate);
    const double fm = gate_factor(est_.heading_nis, config_.mag_gate);
    if (fa > 1.0 || fm > 1.0) {
      if (fa > 1.0) ++counters_.accel_gated;
      R.diagonal() << fa * accel_var, fa * accel_var, fa * accel_var, fm * mag_var;
      inn4_.set_noise(R);
    }
    est_.accel_noise_scale = accel_scale * fa;
    est_.mag_noise_scale *= fm;
    pending_ = 4;
  } else {
    auto h = [&](const VecM<6>& d) { return seen_from_offset(accel_prior, d.head<3>()); };
    const Mat3 R = Mat3::Identity() * accel_var;
    inn3_ = ukf_.innovation_local<3>(h, accel_dir, R);
    est_.accel_nis = inn3_.nis;
    const double fa = gate_factor(est_.accel_nis, config_.accel_gate);
    if (fa > 1.0) {
      ++counters_.accel_gated;
      inn3_.set_noise(R * fa);
    }
    est_.accel_noise_scale = accel_scale * fa;
    pending_ = 3;
  }
}

void AttitudeFilter::update() {
  if (pending_ == 4) ukf_.update(inn4_);
  if (pending_ == 3) ukf_.update(inn3_);
  pending_ = 0;
  if (rest_pending_) zero_rate_update();
  finish();
}

// y = b + v: the bias is the state's linear tail, so this is the exact Kalman update,
// and its cross-covariance also corrects the attitude the wrong bias has turned. v is
// the sampling noise of the window's mean plus a rotation slower than rest_max_rate that
// the test cannot see. Windows are taken as independent, so the bias σ at rest falls as
// rest_max_rate/√n: a slow turn that lasted over many windows would be learned as bias,
// at most rest_max_rate of it, and the magnetometer's heading then pulls it out again.
void AttitudeFilter::zero_rate_update() {
  rest_pending_ = false;
  const Vec3 b = ukf_.state().b;
  auto h = [&](const VecM<6>& d) { return Vec3(b + d.tail<3>()); };
  Mat3 R = Mat3::Zero();
  R.diagonal() = rest_window_.gyro_mean_var.array() + config_.rest_max_rate * config_.rest_max_rate;
  inn3_ = ukf_.innovation_local<3>(h, rest_window_.gyro_mean, R);
  if (!ukf_.update(inn3_)) return;
  ++counters_.rest_updates;
  // At rest the specific force is gravity: a prefilter left behind by more than a still
  // window allows (the lag 2τ·δb of a wrong bias, at start-up) restarts from the window's
  // mean; one that agrees keeps its state, which a slow start of motion late in the window
  // would otherwise corrupt.
  if (config_.accel_filter_time_constant > 0.0) {
    const Mat3 to_strapdown = body_to_earth(strapdown_);
    const Vec3 filtered = to_strapdown.transpose() * accel_lp2_;
    const Vec3& mean = rest_window_.accel_mean;
    if (angle_between(filtered, mean) > rest_window_.accel_turn)
      accel_lp1_ = accel_lp2_ = to_strapdown * mean;
  }
}

void AttitudeFilter::finish() {
  const AttitudeState& x = ukf_.state();
  est_.t_ns = last_t_ns_;
  est_.q = canonical(x.q);
  est_.bias = x.b;
  est_.rate = last_gyro_ - x.b;
  est_.attitude_sigma = std::sqrt(ukf_.covariance().topLeftCorner<3, 3>().trace());
}

const AttitudeEstimate& AttitudeFilter::step(const ImuSample& s) {
  if (predict(s)) {
    innovation(s);
    update();
  }
  return est_;
}

}  // namespace ftimu
