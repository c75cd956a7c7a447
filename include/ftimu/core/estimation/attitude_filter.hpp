// The per-IMU attitude UKF of the paper (section III, eqs. 3-4): state = attitude
// quaternion q (body to NED) and gyro bias b; gyro as the process input;
// accelerometer C_BE(q)·g and magnetometer C_BE(q)·M_E as outputs.
//
// Choices the paper leaves open (docs/PAPER-NOTES.md), and why:
// - Error-state on the manifold: P is the covariance of [δθ, δb], δθ a body-frame
//   rotation (q_true = q̂ ⊗ δq(δθ), see AttitudeManifold); the quaternion is never
//   averaged or corrected additively, so it stays unit at every step.
// - The accelerometer output is compared as a direction: the measured specific
//   force is scaled to |g| before fusion, so its magnitude (which says nothing
//   about attitude, eq. 4 holding only without acceleration) cannot inflate the
//   innovation; instead the departure of ‖a‖ from g lowers the trust (raises R).
// - The magnetometer is fused for heading only: the measurement is the heading
//   error of the tilt-compensated field against M_E, h(X_i) the earth-frame yaw
//   of X_i relative to the mean. A disturbed field can then turn the heading but
//   never tilt roll and pitch. Trust falls with the field's norm and dip departing
//   from M_E; beyond a limit the sample is not fused at all.
// - The accelerometer is low-passed in a quasi-inertial frame before fusion: the
//   filter carries a gyro-only strapdown attitude q_g; each specific force is
//   rotated into q_g's frame, low-passed there (two cascaded first-order stages,
//   time constant accel_filter_time_constant), and rotated back into the current
//   body frame. Gravity is constant in that frame and passes with no lag, while
//   linear acceleration, which averages out over a manoeuvre in an inertial frame
//   but not in the body frame, is attenuated at 40 dB/decade (the idea of VQF,
//   Laidig & Seel 2023, expressed as a measurement prefilter for the UKF).
// - Both outputs share one sigma-point set (one joint 4-D update), which is the
//   same as two sequential updates for a linear-Gaussian model at half the cost.
// - Outlier-robust: when an innovation's NIS exceeds its χ² gate the noise is
//   inflated until it sits on the gate, so a shock bends the estimate, not breaks it.
// - Zero-rate update: in every still window (rest_detector.hpp) the mean gyro reading is
//   fused as a measurement of the bias, σ² = its sampling variance + rest_max_rate², and
//   the accelerometer prefilter restarts from the window's mean (at rest the specific
//   force is gravity, so the lag a wrong bias put into it is dropped, not waited out).
//
// Parameters, coefficients and state are kept apart (as VQF does): the configuration;
// what follows from it alone (attitude_filter_coefficients.hpp, and the UKF's weights);
// and everything that evolves (attitude_filter_state.hpp), which can be taken out and
// restored whole, so that a restarted daemon goes on where it stopped.
#pragma once

#include <array>
#include <cstdint>

#include "ftimu/core/estimation/attitude_filter_coefficients.hpp"
#include "ftimu/core/estimation/attitude_filter_state.hpp"
#include "ftimu/core/estimation/attitude_model.hpp"
#include "ftimu/core/estimation/filter_config.hpp"
#include "ftimu/core/estimation/imu_sample.hpp"
#include "ftimu/core/estimation/rest_detector.hpp"
#include "ftimu/core/estimation/ukf.hpp"

namespace ftimu {

using AttitudeUkf = UnscentedKalmanFilter<AttitudeManifold>;

// Everything one step yields. The predicted outputs and innovations are those
// of the a-priori state: what a fault monitor compares against (eqs. 30-35).
struct AttitudeEstimate {
  std::int64_t t_ns = 0;
  bool initialized = false;
  Quat q = Quat::Identity();  // a-posteriori attitude, body to NED
  Vec3 bias = Vec3::Zero();   // a-posteriori gyro bias, rad/s
  Vec3 rate = Vec3::Zero();   // measured gyro − bias, rad/s

  Vec3 accel_predicted = Vec3::Zero();  // C_BE(q⁻)·g, m/s² (specific force, reads −g down)
  Vec3 mag_predicted = Vec3::Zero();    // C_BE(q⁻)·M_E, magnetometer units
  Vec3 mag_reference = Vec3::Zero();    // M_E in NED, magnetometer units (zero until learned)
  double accel_nis = 0.0;               // NIS of the accelerometer direction (3 dof)
  double heading_residual = 0.0;        // rad, magnetometer heading innovation
  double heading_nis = 0.0;             // NIS of the heading (1 dof)
  double accel_noise_scale = 1.0;       // R / R_nominal actually used (1: full trust)
  double mag_noise_scale = 1.0;
  MagUse mag_use = MagUse::kAbsent;
  double attitude_sigma = 0.0;  // rad, √trace of the attitude covariance
  bool at_rest = false;         // the last stillness window was still (rest_detector.hpp)
  // The tilt is shown right since the filter last levelled itself on one sample
  // (tilt_check.hpp); false: the attitude is `aligning`, not to be trusted yet.
  bool aligned = true;
  bool gyro_held = false;   // this sample's gyro is held back as a suspected spike: the
                            // step used the last reading (spike_guard.hpp)
  bool gyro_spike = false;  // the sample held back before this one was a spike: dropped

  // Roll, pitch, yaw of q, rad: on demand, since the step itself and the voter never
  // need them (three libm calls a step).
  Vec3 euler() const { return euler_zyx(q); }
};

class AttitudeFilter {
 public:
  using State = AttitudeFilterState;

  explicit AttitudeFilter(const FilterConfig& config = {});

  // New tunings take effect from the next step; the state is kept.
  void set_config(const FilterConfig& config);
  const FilterConfig& config() const { return config_; }

  // The whole evolving state, complete between steps (not between predict() and
  // update()). set_state() takes one over, from this filter or another with the same
  // configuration, and the filter then steps on exactly as the one it was taken from;
  // a state that is_valid() refuses changes nothing and returns false.
  const State& state() const { return st_; }
  bool set_state(const State& s);

  // One sample: predict to its time with the gyro, then fuse accelerometer and
  // magnetometer. Initialises on the first sample and after a long gap. A gyro change
  // beyond the spike guard's threshold is held back (spike_guard.hpp) unless `guard`
  // is false: the caller knows the new level is real (the ingress gate took a step).
  const AttitudeEstimate& step(const ImuSample& sample, bool guard = true);

  // The same step in its three parts, for callers that inspect the innovation
  // before it is applied: predict() → innovation() → update(). Without the spike guard.
  // predict() returns false when the sample was consumed otherwise (first sample,
  // re-initialisation after a gap, or out of order): then skip the other two.
  bool predict(const ImuSample& sample);
  void innovation(const ImuSample& sample);  // fills the innovation fields of estimate()
  void update();

  const AttitudeEstimate& estimate() const { return est_; }
  AttitudeFilterCounters counters() const { return {st_.events, st_.ukf.health}; }
  bool initialized() const { return st_.initialized; }

  // Start from a known state (tests, hot restarts).
  void reset(std::int64_t t_ns, const Quat& q, const Vec3& bias, const Vec3& mag_reference);
  // Start from attitude q at t_ns keeping the bias estimate and its uncertainty; M_E is
  // learned again from the next field sample (a seeded restart, fdir/sensor_feed.hpp).
  // `sigma` (rad, per axis: √trace of the seeding filters' attitude covariance, an upper
  // bound of each axis's σ) is the attitude's uncertainty; 0: initial_tilt_sigma.
  void seed(std::int64_t t_ns, const Quat& q, double sigma = 0.0);
  // Go on from a state saved by a filter that stopped (the daemon's warm restart,
  // core/protocol/warm_state.hpp) as if its last sample were at t_ns: attitude, bias,
  // covariance, M_E and the tilt check as saved; the open stillness window and the
  // accelerometer prefilter, which span the gap, start afresh. The attitude is as old as
  // the gap. False (nothing changed) for a state set_state() refuses, one not initialised
  // or one later than t_ns.
  bool resume(const State& saved, std::int64_t t_ns);

 private:
  void initialise(const ImuSample& s, bool keep_bias);
  void restart(std::int64_t t_ns, const Quat& q, const Vec3& bias, const Vec3& mag_reference,
               double bias_var, double tilt_var);
  void learn_mag_reference(const ImuSample& s);
  void set_mag_reference(const Vec3& m_earth);  // M_E and the figures derived from it
  void finish();  // fills the a-posteriori fields of est_ and records est_ in st_.published
  void zero_rate_update();             // fuses rest_window_: true rate = 0
  void step_once(const ImuSample& s);  // predict → innovation → update
  // The spike guard (spike_guard.hpp): whether `s` continues the stream (the guard
  // judges it); whether it starts a hold; stepping a held sample with the level in its
  // place; and ending a hold: back to the state from before it, then the held samples
  // stepped again, on the line to `back_at` (spikes) or as they read (null).
  bool continues(const ImuSample& s) const;
  bool hold(const ImuSample& s);
  void hold_in_place(const ImuSample& s);
  void replay_held(const Vec3* back_at);

  // The steps of innovation(), in the order it runs them (attitude_filter.cpp).
  struct AccelInput {
    Vec3 dir = Vec3::Zero();  // the specific force's direction, scaled to g
    double var = 0.0;         // its σ² per axis
    double scale = 1.0;       // R / R_nominal
  };
  struct HeadingInput {
    double var = 0.0;    // heading σ², rad² (0: the magnetometer is not fused)
    double error = 0.0;  // ψ_ref − ψ_m, rad
  };
  bool accel_input(const ImuSample& s, double accel_norm, AccelInput& out);
  // The rotation at which a sigma offset d = [δθ, δb] sees the prefiltered force: its
  // attitude's, and the lag a bias of b̂ + δb leaves in the low-pass (accel_prefilter.hpp).
  Vec3 prefilter_offset(const VecM<6>& d) const {
    return d.head<3>() + lag_ + lag_per_bias_ * d.tail<3>();
  }
  HeadingInput heading_input(const ImuSample& s);
  HeadingInput heading_from(const Vec3& m_earth, double norm_dev, double dip_dev);
  void fuse_accel_heading(const AccelInput& a, const HeadingInput& m);
  void fuse_accel(const AccelInput& a);

  FilterConfig config_;                // parameters
  AttitudeFilterCoefficients coeffs_;  // derived from config_
  AttitudeUkf ukf_;                    // the UKF's weights (from config_) and scratch
  State st_;
  AttitudeEstimate est_;  // the last step's output

  // Figures of st_.mag_reference, kept with it (set_mag_reference) and rebuilt from it by
  // set_state(); only read while a reference is learned.
  double mag_ref_norm_ = 1.0;  // |M_E|
  double mag_ref_dip_ = 0.0;   // dip of M_E, rad
  double mag_ref_cos_dip_ = 1.0;

  // Within one step, from predict() to update().
  double dt_ = 0.0;
  Mat3 prior_to_body_ = Mat3::Identity();  // C_BE(x⁻) of predict(), for innovation()
  Mat3 lag_per_bias_ = Mat3::Zero();       // this step's prefilter lag per rad/s of bias, s
  Vec3 lag_ = Vec3::Zero();                // and the lag the bias estimate leaves, rad
  Innovation<6, 4> inn4_;
  Innovation<6, 3> inn3_;
  int pending_ = 0;         // innovation pending: 0 none, 3 accelerometer, 4 + heading
  RestWindow rest_window_;  // the still window closed by predict()
  bool rest_pending_ = false;

  // The spike guard's held samples and the state from before the first was stepped in
  // its place (fixed size: no allocation on the step path).
  int held_count_ = 0;
  std::array<ImuSample, kMaxSpikeSamples> held_{};
  State before_hold_;
};

}  // namespace ftimu
