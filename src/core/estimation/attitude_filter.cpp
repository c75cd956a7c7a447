#include "ftimu/core/estimation/attitude_filter.hpp"

#include <algorithm>
#include <cmath>

namespace ftimu {
namespace {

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

// The accelerometer's own NIS from the joint innovation: S's leading 3×3 block has the
// leading block of S's factor as its factor, so the first three components of L⁻¹ν are
// that block's whitened residual; only when S failed to factorise is the block
// factorised alone.
double leading_nis(const Innovation<6, 4>& inn) {
  if (inn.valid) return inn.whitened.head<3>().squaredNorm();
  Mat3 Sa;
  if (cholesky<3>(inn.S.topLeftCorner<3, 3>(), Sa))
    return forward_substitute<3, 1>(Sa, inn.residual.head<3>()).squaredNorm();
  return 0.0;
}

void assign(Vec3& to, const PlainVec3& from) {
  to = from.view();
}
void assign(PlainVec3& to, const Vec3& from) {
  to.view() = from;
}

// The innovation figures of the last step, between the estimate and the state's record
// of it (AttitudeFilterState::Published), in either direction.
template <class From, class To>
void copy_published(const From& from, To& to) {
  assign(to.accel_predicted, from.accel_predicted);
  assign(to.mag_predicted, from.mag_predicted);
  to.accel_nis = from.accel_nis;
  to.heading_residual = from.heading_residual;
  to.heading_nis = from.heading_nis;
  to.accel_noise_scale = from.accel_noise_scale;
  to.mag_noise_scale = from.mag_noise_scale;
  to.mag_use = from.mag_use;
}

}  // namespace

AttitudeFilter::AttitudeFilter(const FilterConfig& config)
    : config_(config), coeffs_(config), ukf_(config.unscented) {}

void AttitudeFilter::set_config(const FilterConfig& config) {
  config_ = config;
  coeffs_ = AttitudeFilterCoefficients(config);
  ukf_.set_config(config.unscented);
}

bool AttitudeFilter::set_state(const State& s) {
  if (!is_valid(s)) return false;
  st_ = s;
  pending_ = 0;
  rest_pending_ = false;
  held_count_ = 0;  // a hold belongs to the state it was taken from
  set_mag_reference(st_.mag_reference.view());
  // The estimate as the filter the state was taken from published it: its a-posteriori
  // fields follow from the state, the innovation figures are recorded in it. (A state
  // taken right after reset(), whose estimate holds only q and bias, publishes the full
  // a-posteriori estimate.)
  est_ = AttitudeEstimate{};
  est_.initialized = st_.initialized;
  est_.mag_reference = st_.mag_reference.view();
  est_.at_rest = st_.at_rest;
  copy_published(st_.published, est_);
  if (st_.initialized) finish();
  return true;
}

bool AttitudeFilter::resume(const State& saved, std::int64_t t_ns) {
  if (!saved.initialized || saved.last_t_ns > t_ns || !set_state(saved)) return false;
  st_.last_t_ns = t_ns;
  st_.rest.reset();
  est_.at_rest = st_.at_rest = false;
  // The prefilter low-passed gravity in the strapdown frame of before the gap: restarted
  // in the saved attitude's frame, from gravity, as a seed restarts it.
  st_.strapdown = st_.ukf.x.q;
  restart_prefilter(st_.prefilter, coeffs_.gravity_force, 1.0, coeffs_.accel_spread_prior);
  finish();
  return true;
}

void AttitudeFilter::reset(std::int64_t t_ns, const Quat& q, const Vec3& bias,
                           const Vec3& mag_reference) {
  restart(t_ns, q, bias, mag_reference, coeffs_.initial_bias_var, coeffs_.initial_tilt_var);
}

// The bias the filter has, with the uncertainty it has (as a re-initialisation after a
// gap keeps them): started with the initial bias uncertainty, a seeded filter in an
// aggressive manoeuvre took the accelerometer's disagreement for bias and drifted 0.27
// rad from the output in 5 s.
void AttitudeFilter::seed(std::int64_t t_ns, const Quat& q, double sigma) {
  const Vec3 b = st_.ukf.estimate().b;
  const double bias_var = st_.ukf.covariance().bottomRightCorner<3, 3>().trace() / 3.0;
  const double tilt_var = sigma > 0.0 && std::isfinite(sigma)
                              ? std::min(sigma * sigma, coeffs_.initial_tilt_var)
                              : coeffs_.initial_tilt_var;
  restart(t_ns, q, b, Vec3::Zero(), bias_var, tilt_var);
}

void AttitudeFilter::restart(std::int64_t t_ns, const Quat& q, const Vec3& bias,
                             const Vec3& mag_reference, double bias_var, double tilt_var) {
  AttitudeState x;
  x.q = q.normalized();
  x.b = bias;
  AttitudeUkf::Cov P = AttitudeUkf::Cov::Zero();
  P.topLeftCorner<3, 3>().diagonal().setConstant(tilt_var);
  P.bottomRightCorner<3, 3>().diagonal().setConstant(bias_var);
  st_.ukf.reset(x, P);
  st_.rest.reset();
  // The accelerometer prefilter restarts in the new attitude's frame, from gravity: kept,
  // it would hold the direction of the sample the filter last levelled on and pull the
  // new attitude back to that tilt (a seeded restart in flight: 0.02 rad off at the
  // seed, 0.18 rad 50 ms later).
  st_.strapdown = PlainQuat::of(x.q);
  restart_prefilter(st_.prefilter, coeffs_.gravity_force, 1.0, coeffs_.accel_spread_prior);
  rest_pending_ = false;
  held_count_ = 0;
  est_ = AttitudeEstimate{};
  est_.initialized = st_.initialized = true;
  est_.t_ns = t_ns;
  set_mag_reference(mag_reference);
  st_.mag_learned = mag_reference.squaredNorm() > 0.0;
  st_.last_t_ns = t_ns;
  st_.last_gyro = PlainVec3{};
  est_.q = x.q;
  est_.bias = bias;
  st_.at_rest = est_.at_rest;
  st_.published = State::Published{};
  start_tilt_check(st_.tilt, t_ns, true, coeffs_.tilt);  // a known attitude
  est_.aligned = true;
}

void AttitudeFilter::initialise(const ImuSample& s, bool keep_bias) {
  if (!s.accel.allFinite() || s.accel.norm() < coeffs_.min_accel)
    return;  // wait for a usable sample
  const bool use_mag = s.mag_valid && s.mag.allFinite() && s.mag.norm() > 0.0 &&
                       s.accel.normalized().cross(s.mag.normalized()).norm() > 0.1;
  AttitudeState x;
  x.q = use_mag ? attitude_from_accel_mag(s.accel, s.mag, config_.declination)
                : attitude_from_accel(s.accel);
  x.b = keep_bias && st_.initialized ? st_.ukf.estimate().b : Vec3::Zero();
  // Initial uncertainty is tilt vs heading in the earth frame; P is body-frame.
  const Mat3 R = body_to_earth(x.q);
  Mat3 P_earth = Mat3::Zero();
  const double heading_var = use_mag ? coeffs_.initial_heading_var : kPi * kPi;
  P_earth.diagonal() << coeffs_.initial_tilt_var, coeffs_.initial_tilt_var, heading_var;
  AttitudeUkf::Cov P = AttitudeUkf::Cov::Zero();
  const Mat3 P_body = R.transpose() * P_earth * R;
  P.topLeftCorner<3, 3>() = 0.5 * (P_body + P_body.transpose());  // symmetric, not to rounding
  double bias_var = coeffs_.initial_bias_var;
  if (keep_bias && st_.initialized) {
    const double bias_sigma =
        std::sqrt(st_.ukf.covariance().bottomRightCorner<3, 3>().trace() / 3.0);
    bias_var = bias_sigma * bias_sigma;
  }
  P.bottomRightCorner<3, 3>().diagonal().setConstant(bias_var);
  st_.ukf.reset(x, P);
  ++st_.events.initialisations;
  est_.initialized = st_.initialized = true;
  st_.mag_learned = use_mag;
  st_.mag_disturbed_s = 0.0;
  set_mag_reference(use_mag ? Vec3(R * s.mag) : Vec3::Zero());
  est_.mag_use = use_mag ? MagUse::kLearned : MagUse::kAbsent;
  prior_to_body_ = R.transpose();
  est_.accel_predicted = prior_to_body_ * coeffs_.gravity_force;
  st_.strapdown = PlainQuat::of(x.q);
  // Empty: one raw sample is no gravity reference in flight (accel_prefilter.hpp).
  restart_prefilter(st_.prefilter, R * s.accel, 0.0, coeffs_.accel_spread_prior);
  est_.mag_predicted = use_mag ? s.mag : Vec3::Zero();
  est_.accel_nis = est_.heading_nis = est_.heading_residual = 0.0;
  st_.last_t_ns = s.t_ns;
  st_.last_gyro = PlainVec3::of(s.gyro);
  st_.rest.reset();
  rest_pending_ = false;
  est_.at_rest = st_.at_rest = false;
  start_tilt_check(st_.tilt, s.t_ns, false, coeffs_.tilt);  // levelled: to be shown
  finish();
}

void AttitudeFilter::set_mag_reference(const Vec3& m_earth) {
  est_.mag_reference = m_earth;
  st_.mag_reference = PlainVec3::of(m_earth);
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
  AttitudeState x = st_.ukf.estimate();
  const Vec3 m_earth = body_to_earth(x.q) * s.mag;
  const double turn = wrap_pi(config_.declination - heading_of(m_earth));
  x.q = (Quat(Eigen::AngleAxisd(turn, Vec3::UnitZ())) * x.q).normalized();
  st_.ukf.set_estimate(x);
  set_mag_reference(body_to_earth(x.q) * s.mag);
  st_.mag_learned = true;
  st_.mag_disturbed_s = 0.0;
}

bool AttitudeFilter::predict(const ImuSample& s) {
  pending_ = 0;
  if (!st_.initialized) {
    initialise(s, false);
    return false;
  }
  if (!s.gyro.allFinite()) {  // a corrupted sample must not poison the state
    ++st_.events.bad_samples;
    return false;
  }
  const double dt = ns_to_seconds(s.t_ns - st_.last_t_ns);
  if (dt <= 0.0) {
    ++st_.events.out_of_order;
    return false;
  }
  if (dt > config_.max_sample_gap) {
    ++st_.events.gaps;
    initialise(s, true);
    return false;
  }
  dt_ = dt;
  const Vec3 omega = s.gyro;
  const GyroProcess process(st_.ukf.estimate(), omega, dt,
                            exp_neg(dt / config_.gyro_bias_time_constant));
  AttitudeUkf::Cov Q = AttitudeUkf::Cov::Zero();
  Q.topLeftCorner<3, 3>().diagonal().setConstant(coeffs_.gyro_noise_var * dt);
  Q.bottomRightCorner<3, 3>().diagonal().setConstant(coeffs_.bias_walk_var * dt);
  ukf_.predict_local(st_.ukf, process.centre(), process, Q);
  // In place, on the stored numbers: the step's hot path, where a copy of the state out
  // and back costs more than this renormalisation.
  auto q = st_.ukf.x.q.view();
  q = unit(q);  // keep |q| = 1 against rounding drift over hours
  const auto b = st_.ukf.x.b.view();
  auto strapdown = st_.strapdown.view();
  strapdown = unit(strapdown * quat_exp((omega - b) * dt));
  st_.last_t_ns = s.t_ns;
  st_.last_gyro.view() = s.gyro;
  prior_to_body_ = earth_to_body(q);
  est_.accel_predicted = prior_to_body_ * coeffs_.gravity_force;
  est_.mag_predicted = prior_to_body_ * est_.mag_reference;
  const RestVerdict rest = st_.rest.add(s, coeffs_.rest, rest_window_);
  if (rest != RestVerdict::kOpen) est_.at_rest = st_.at_rest = rest == RestVerdict::kStill;
  rest_pending_ = rest == RestVerdict::kStill;
  return true;
}

// Eqs. 18-21 for this sample's outputs (eq. 4): the accelerometer direction alone, or
// with the magnetometer's heading as one joint 4-D innovation. The steps below run in
// this order, which is also the order of their side effects on the state (the
// accelerometer prefilter, then the magnetometer's reference and counters).
void AttitudeFilter::innovation(const ImuSample& s) {
  pending_ = 0;
  est_.mag_use = MagUse::kAbsent;
  est_.accel_nis = est_.heading_nis = est_.heading_residual = 0.0;
  est_.accel_noise_scale = est_.mag_noise_scale = 1.0;
  const double accel_norm = s.accel.norm();
  if (!s.accel.allFinite() || accel_norm < coeffs_.min_accel) return;  // gyro-only step
  if (!st_.tilt.aligned)
    add_tilt_step(st_.tilt, coeffs_.tilt, s.t_ns, dt_, st_.ukf.x.q.view(),
                  s.gyro - st_.ukf.x.b.view(), s.accel);
  AccelInput accel;
  if (!accel_input(s, accel_norm, accel)) return;
  const HeadingInput heading = heading_input(s);
  if (heading.var > 0.0)
    fuse_accel_heading(accel, heading);
  else
    fuse_accel(accel);
}

// Accelerometer: the direction of the prefiltered specific force (accel_prefilter.hpp)
// scaled to g (see header), its trust falling with the departure of its norm from g
// (linear acceleration the low-pass has not averaged out). False when the force is too
// short to have a direction.
bool AttitudeFilter::accel_input(const ImuSample& s, double accel_norm, AccelInput& out) {
  const double g = config_.gravity;
  Vec3 accel_used = s.accel;
  double used_norm = accel_norm;
  out.var = 0.0;
  lag_per_bias_.setZero();
  lag_.setZero();
  if (config_.accel_filter_time_constant > 0.0) {
    const PrefilteredAccel p =
        step_prefilter(st_.prefilter, body_to_earth(st_.strapdown.view()), s.accel,
                       st_.ukf.x.b.view(), dt_, config_.accel_filter_time_constant);
    accel_used = p.force;
    used_norm = accel_used.norm();
    out.var = p.var;
    lag_per_bias_ = p.lag_per_bias;
    lag_ = p.lag;
  }
  const double accel_dev = std::abs(used_norm - g) / g;
  const double tolerance = config_.accel_norm_tolerance;
  out.scale = 1.0 + (accel_dev / tolerance) * (accel_dev / tolerance);
  const double rate = 1.0 / dt_;  // white noise of σ² per Hz, sampled at 1/dt
  out.var += coeffs_.accel_noise_var * rate * out.scale;
  if (used_norm < coeffs_.min_accel) return false;
  out.dir = accel_used * (g / used_norm);
  return true;
}

// Magnetometer: whether this sample may be fused, learning or relearning M_E on the
// way; a heading variance of zero when it is not fused.
AttitudeFilter::HeadingInput AttitudeFilter::heading_input(const ImuSample& s) {
  if (!(s.mag_valid && s.mag.allFinite() && s.mag.norm() > 0.0)) return {};
  if (!st_.mag_learned) {
    learn_mag_reference(s);
    est_.mag_use = MagUse::kLearned;
    return {};
  }
  const Vec3 m_earth = prior_to_body_.transpose() * s.mag;  // R(x⁻)·m, tilt-compensated
  const double m_norm = s.mag.norm();
  const double norm_dev = std::abs(m_norm - mag_ref_norm_) / mag_ref_norm_;
  const double dip_dev =
      std::abs(std::asin(std::clamp(m_earth.z() / m_norm, -1.0, 1.0)) - mag_ref_dip_);
  const bool disturbed = norm_dev > config_.mag_reject_norm || dip_dev > config_.mag_reject_dip;
  if (!disturbed) {
    st_.mag_disturbed_s = 0.0;
    est_.mag_use = MagUse::kFused;
    return heading_from(m_earth, norm_dev, dip_dev);
  }
  st_.mag_disturbed_s += dt_;
  est_.mag_use = MagUse::kRejected;
  ++st_.events.mag_rejected;
  if (!(config_.mag_relearn_after > 0.0 && st_.mag_disturbed_s >= config_.mag_relearn_after))
    return {};
  // A field that has stayed away from M_E this long is the new normal (another site, a
  // changed airframe): adopt it at the current heading.
  set_mag_reference(m_earth);
  st_.mag_disturbed_s = 0.0;
  est_.mag_use = MagUse::kRelearned;
  ++st_.events.mag_relearned;
  return heading_from(m_earth, 0.0, 0.0);
}

// The heading measurement of a field m_earth (earth frame) that is fused, its trust
// falling with the field's norm and dip departing from M_E.
AttitudeFilter::HeadingInput AttitudeFilter::heading_from(const Vec3& m_earth, double norm_dev,
                                                          double dip_dev) {
  const double kn = norm_dev / config_.mag_norm_tolerance, kd = dip_dev / config_.mag_dip_tolerance;
  const double mag_scale = 1.0 + kn * kn + kd * kd;
  const double rate = 1.0 / dt_;
  HeadingInput out;
  // Heading σ from a field error of σ_m·|M_E|: only the horizontal part turns heading.
  out.var = coeffs_.mag_noise_var * rate * mag_scale / (mag_ref_cos_dip_ * mag_ref_cos_dip_);
  // ψ_ref − ψ_m as the signed angle from the measured to the reference horizontal field.
  const Vec3& ref = est_.mag_reference;
  out.error = std::atan2(m_earth.x() * ref.y() - m_earth.y() * ref.x(),
                         m_earth.x() * ref.x() + m_earth.y() * ref.y());
  est_.mag_noise_scale = mag_scale;
  return out;
}

// Joint accelerometer-direction + heading innovation from one sigma-point set (header:
// the same as two sequential updates for a linear-Gaussian model, at half the cost).
void AttitudeFilter::fuse_accel_heading(const AccelInput& a, const HeadingInput& m) {
  const Vec3& accel_prior = est_.accel_predicted;  // C_BE(x⁻)·g, from predict()
  const Vec3 up_in_body = prior_to_body_.col(2);   // earth z in body axes
  auto h = [&](const VecM<6>& d) {
    VecM<4> y;
    y.head<3>() = seen_from_offset(accel_prior, prefilter_offset(d));
    // Earth-frame yaw of X_i relative to x⁻: z of R(x⁻)·(X_i ⊟ x⁻), in the filter's chart.
    y(3) = up_in_body.dot(d.head<3>());
    return y;
  };
  auto residual = [](const VecM<4>& u, const VecM<4>& v) {
    VecM<4> d = u - v;
    d(3) = wrap_pi(d(3));
    return d;
  };
  VecM<4> y;
  y << a.dir, m.error;
  MatRC<4, 4> R = MatRC<4, 4>::Zero();
  R.diagonal() << a.var, a.var, a.var, m.var;
  ukf_.innovation_head<6>(inn4_, st_.ukf, h, y, R, residual);
  est_.accel_nis = leading_nis(inn4_);
  est_.heading_residual = inn4_.residual(3);
  est_.heading_nis = inn4_.residual(3) * inn4_.residual(3) / inn4_.S(3, 3);
  const double fa = gate_factor(est_.accel_nis, config_.accel_gate);
  const double fm = gate_factor(est_.heading_nis, config_.mag_gate);
  if (fa > 1.0 || fm > 1.0) {
    if (fa > 1.0) ++st_.events.accel_gated;
    R.diagonal() << fa * a.var, fa * a.var, fa * a.var, fm * m.var;
    inn4_.set_noise(R);
  }
  est_.accel_noise_scale = a.scale * fa;
  est_.mag_noise_scale *= fm;
  pending_ = 4;
}

// The accelerometer direction alone (no magnetometer sample, or one not fused).
void AttitudeFilter::fuse_accel(const AccelInput& a) {
  const Vec3& accel_prior = est_.accel_predicted;  // C_BE(x⁻)·g, from predict()
  auto h = [&](const VecM<6>& d) { return seen_from_offset(accel_prior, prefilter_offset(d)); };
  const Mat3 R = Mat3::Identity() * a.var;
  ukf_.innovation_head<6>(inn3_, st_.ukf, h, a.dir, R);
  est_.accel_nis = inn3_.nis;
  const double fa = gate_factor(est_.accel_nis, config_.accel_gate);
  if (fa > 1.0) {
    ++st_.events.accel_gated;
    inn3_.set_noise(R * fa);
  }
  est_.accel_noise_scale = a.scale * fa;
  pending_ = 3;
}

void AttitudeFilter::update() {
  if (pending_ == 4) ukf_.update(st_.ukf, inn4_);
  if (pending_ == 3) ukf_.update(st_.ukf, inn3_);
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
  const Vec3 b = st_.ukf.estimate().b;
  auto h = [&](const VecM<6>& d) { return Vec3(b + d.tail<3>()); };
  Mat3 R = Mat3::Zero();
  R.diagonal() = rest_window_.gyro_mean_var.array() + coeffs_.rest_rate_var;
  ukf_.innovation_head<AttitudeUkf::N>(inn3_, st_.ukf, h, rest_window_.gyro_mean, R);
  if (!ukf_.update(st_.ukf, inn3_)) return;
  ++st_.events.rest_updates;
  // Still: the specific force is gravity, a test of the tilt (tilt_check.hpp).
  if (!st_.tilt.aligned)
    add_still_tilt(st_.tilt, coeffs_.tilt,
                   angle_between(earth_to_body(st_.ukf.x.q.view()) * coeffs_.gravity_force,
                                 rest_window_.accel_mean));
  // At rest the specific force is gravity: a prefilter left behind by more than a still
  // window allows (the lag 2τ·δb of a wrong bias, at start-up) restarts from the window's
  // mean; one that agrees keeps its state, which a slow start of motion late in the window
  // would otherwise corrupt.
  if (config_.accel_filter_time_constant > 0.0) {
    const Mat3 to_strapdown = body_to_earth(st_.strapdown.view());
    const Vec3 filtered = to_strapdown.transpose() * prefilter_output(st_.prefilter);
    const Vec3& mean = rest_window_.accel_mean;
    if (!(angle_between(filtered, mean) <= rest_window_.accel_turn))
      restart_prefilter(st_.prefilter, to_strapdown * mean, 1.0, coeffs_.accel_spread_prior);
  }
}

void AttitudeFilter::finish() {
  const auto b = st_.ukf.x.b.view();
  est_.t_ns = st_.last_t_ns;
  est_.q = canonical(st_.ukf.x.q.view());
  est_.bias = b;
  est_.rate = st_.last_gyro.view() - b;
  est_.attitude_sigma = std::sqrt(st_.ukf.covariance().topLeftCorner<3, 3>().trace());
  est_.aligned = st_.tilt.aligned;
  copy_published(est_, st_.published);
}

void AttitudeFilter::step_once(const ImuSample& s) {
  if (predict(s)) {
    innovation(s);
    update();
  }
}

const AttitudeEstimate& AttitudeFilter::step(const ImuSample& s, bool guard) {
  bool spike = false;
  if (!guard) {  // a level the caller knows is real: whatever is held was real too
    if (held_count_ > 0 && continues(s)) replay_held(nullptr);
    step_once(s);
    est_.gyro_held = est_.gyro_spike = false;
    return est_;
  }
  if (held_count_ > 0 && continues(s)) {
    // Over the held samples the filter stepped with the level from before them.
    const Vec3 level = before_hold_.last_gyro.view();
    const double dt = ns_to_seconds(s.t_ns - st_.last_t_ns);
    const double threshold = spike_threshold(config_.ingress, st_.spike, dt);
    const bool gap = dt > config_.max_sample_gap;
    if (!gap && gyro_change(s.gyro, level) <= threshold) {
      // Back at the level: the held samples were spikes, out for good.
      spike = true;
      const int n = held_count_;
      replay_held(&s.gyro);  // restores the state from before them: count after
      st_.events.gyro_spikes += static_cast<std::uint32_t>(n);
    } else if (gap || held_count_ >= config_.ingress.spike_max_samples) {
      // Not back within the run the guard holds: it was real. (≥: a reload may have
      // shortened the run below what is held.)
      replay_held(nullptr);
    } else {
      hold_in_place(s);  // not back yet: one more sample decides
      est_.gyro_held = true;
      est_.gyro_spike = false;
      return est_;
    }
  }
  const bool held = held_count_ == 0 && hold(s);
  if (!held) step_once(s);
  est_.gyro_held = held;
  est_.gyro_spike = spike;
  return est_;
}

bool AttitudeFilter::continues(const ImuSample& s) const {
  return st_.initialized && s.gyro.allFinite() && s.t_ns > st_.last_t_ns;
}

bool AttitudeFilter::hold(const ImuSample& s) {
  if (!continues(s)) return false;
  const double dt = ns_to_seconds(s.t_ns - st_.last_t_ns);
  if (dt > config_.max_sample_gap) return false;  // predict() re-initialises
  const double change = gyro_change(s.gyro, st_.last_gyro.view());
  const double threshold = spike_threshold(config_.ingress, st_.spike, dt);
  learn_change(config_.ingress, st_.spike, change, threshold, dt);
  if (change <= threshold) return false;
  before_hold_ = st_;
  hold_in_place(s);
  return true;
}

void AttitudeFilter::hold_in_place(const ImuSample& s) {
  held_[static_cast<std::size_t>(held_count_++)] = s;
  ImuSample in_its_place = s;
  in_its_place.gyro = before_hold_.last_gyro.view();
  step_once(in_its_place);
}

void AttitudeFilter::replay_held(const Vec3* back_at) {
  st_ = before_hold_;  // valid: it is the state this filter had
  pending_ = 0;
  rest_pending_ = false;
  est_.at_rest = st_.at_rest;
  set_mag_reference(st_.mag_reference.view());  // the held steps may have learned M_E
  const Vec3 level = st_.last_gyro.view();
  const int n = held_count_;
  held_count_ = 0;
  for (int i = 0; i < n; ++i) {
    ImuSample h = held_[static_cast<std::size_t>(i)];
    // Spikes: the gyro of each held sample is the line from the level to the sample that
    // came back, the best guess at what it read under the spike; otherwise as it read.
    if (back_at) h.gyro = level + (*back_at - level) * (static_cast<double>(i + 1) / (n + 1));
    step_once(h);
  }
}
}  // namespace ftimu
