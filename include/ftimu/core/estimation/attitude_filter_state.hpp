// Everything of the attitude filter that evolves from sample to sample, as one plain
// struct (the split of VQF, Laidig & Seel 2023: params / coefficients / state).
//
// Why a struct of its own: a warm restart of the daemon (issue 19) saves the state to a
// small file and restores it after the restart, so it must be complete (a filter given
// it steps on bit for bit as the one it was taken from) and trivially copyable (written
// and read back as bytes; plain_matrix.hpp). What the filter derives from its
// configuration (attitude_filter_coefficients.hpp) or uses within one step is not here.
#pragma once

#include <cstdint>
#include <type_traits>

#include "ftimu/core/estimation/accel_prefilter.hpp"
#include "ftimu/core/estimation/attitude_model.hpp"
#include "ftimu/core/estimation/plain_matrix.hpp"
#include "ftimu/core/estimation/rest_detector.hpp"
#include "ftimu/core/estimation/spike_guard.hpp"
#include "ftimu/core/estimation/tilt_check.hpp"
#include "ftimu/core/estimation/ukf.hpp"

namespace ftimu {

// Why the magnetometer sample of a step was or was not fused.
enum class MagUse : std::uint8_t {
  kAbsent,     // no new magnetometer sample in this row
  kFused,      // fused (possibly with reduced trust)
  kRejected,   // norm or dip too far from M_E: not fused
  kRelearned,  // the reference M_E was replaced by the current field, then fused
  kLearned,    // first magnetometer sample: heading aligned and M_E learned
};

// The filter's own counts over its life (cumulative, never reset by re-initialisation).
struct AttitudeFilterEvents {
  std::uint32_t initialisations = 0;  // first start and every re-initialisation
  std::uint32_t gaps = 0;             // sample gaps longer than max_sample_gap
  std::uint32_t out_of_order = 0;     // samples with t ≤ previous t (dropped)
  std::uint32_t bad_samples = 0;      // non-finite gyro (dropped)
  std::uint32_t mag_rejected = 0;
  std::uint32_t mag_relearned = 0;
  std::uint32_t accel_gated = 0;   // accelerometer innovations beyond the gate
  std::uint32_t rest_updates = 0;  // zero-rate updates of the gyro bias (still windows)
  std::uint32_t gyro_spikes = 0;   // gyro samples the spike guard dropped (spike_guard.hpp)
};

// What AttitudeFilter::counters() reports: its counts and the UKF's rescues.
struct AttitudeFilterCounters : AttitudeFilterEvents {
  UkfHealth ukf;
};

struct AttitudeFilterState {
  bool initialized = false;
  UkfState<AttitudeManifold> ukf;  // q, b, their covariance, its fallback and rescue counts
  std::int64_t last_t_ns = 0;      // time of the last sample consumed
  PlainVec3 last_gyro;             // its gyro reading (the published rate is this − b)

  // The accelerometer prefilter (accel_prefilter.hpp): the gyro-only attitude q_g and the
  // low-pass in its frame.
  PlainQuat strapdown;
  AccelPrefilterState prefilter;

  bool mag_learned = false;
  PlainVec3 mag_reference;       // M_E in NED, magnetometer units (zero until learned)
  double mag_disturbed_s = 0.0;  // how long the field has been rejected without a break

  bool at_rest = false;  // the last closed stillness window was still
  RestDetector rest;     // the open window

  SpikeGuardState spike;  // what the spike guard has learned
  TiltCheckState tilt;    // whether the tilt is shown right since the last levelling

  AttitudeFilterEvents events;

  // The last step's innovation figures as its estimate published them: a filter
  // restored from this state publishes the same estimate until its next step.
  struct Published {
    PlainVec3 accel_predicted;
    PlainVec3 mag_predicted;
    double accel_nis = 0.0;
    double heading_residual = 0.0;
    double heading_nis = 0.0;
    double accel_noise_scale = 1.0;
    double mag_noise_scale = 1.0;
    MagUse mag_use = MagUse::kAbsent;
  } published;
};

static_assert(std::is_trivially_copyable_v<AttitudeFilterState>,
              "saved and restored as bytes (issue 19)");

// Whether a state may be restored: every number finite, both quaternions unit, the
// covariance and its fallback symmetric and positive definite, counts and flags in range.
bool is_valid(const AttitudeFilterState& s);

}  // namespace ftimu
