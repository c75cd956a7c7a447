// Sensor-level reconfiguration (issue 19): which IMU's accelerometer and magnetometer
// feed each IMU's filter. A fault isolated on IMU i's accelerometer or magnetometer
// costs filter i that sensor, not the filter: its gyro still drives the prediction
// (eq. 3), and the output of eq. 4 it is missing is taken from another IMU's healthy
// sensor, turned into IMU i's body frame.
//
// Why the other IMU's reading and not a gyro-only filter (what PX4 and ArduPilot do
// with a faulty magnetometer): gyro-only tilt drifts with the bias left in the gyro
// (0.3°/min for a good part, several °/min for the boards of BROAD and the DOTs),
// while a healthy accelerometer or magnetometer on the same airframe measures the
// same gravity and the same field. With no healthy magnetometer left anywhere the
// filter goes on without one (heading on the gyros, reported as not aided).
//
// What the feed does to the other IMU's reading, and why:
// - rotation: the relative mounting of the two IMUs, from the voter's learned
//   alignment of each filter to the blend (voter_output.cpp): with
//   q_i ⊗ align_i = q_j ⊗ align_j, a vector v_j of IMU j's body frame reads
//   (align_i ⊗ align_j⁻¹) · v_j in IMU i's. Identity until both alignments are learned.
// - magnetometer gain: the two parts' units and scales differ (mag_scale.hpp); the
//   feed brings IMU j's field to IMU i's units, so IMU i's filter keeps its own |M_E|.
// - no lever-arm term: the filter low-passes its accelerometer at 0.1 s (attitude
//   filter header) and fuses its direction only; the rotation terms between two IMUs
//   0.1 m apart are 0.1 m/s² at 1 rad/s of turn (0.6°), and average out over a
//   manoeuvre.
// - timing: the newest sample of the other IMU no older than max_source_age; its
//   magnetometer only when it has a new sample (a filter fusing one field sample at
//   every gyro step would take it for independent measurements).
//
// Pure core: the replay runs the filters and the feeds in one thread; the daemon's
// reader threads exchange their newest samples through a lock-free slot each
// (io/daemon/source_slots.hpp) and take the voter's feeds from it.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <span>

#include "ftimu/core/estimation/imu_sample.hpp"
#include "ftimu/core/fdir/imu_set.hpp"

namespace ftimu {

// Where one sensor's reading of a filter comes from.
struct SensorFeed {
  static constexpr std::int8_t kOwn = -1;   // its own IMU's sensor (the usual case)
  static constexpr std::int8_t kNone = -2;  // none: the filter goes on without it
  std::int8_t from = kOwn;                  // else the 0-based IMU whose sensor it is
  Quat rotation = Quat::Identity();         // from that IMU's body frame to this one's
  double gain = 1.0;                        // its units to this IMU's (magnetometer)
  bool operator==(const SensorFeed&) const = default;
  bool own() const { return from == kOwn; }
};

// Where a filter that (re)initialised in flight starts from while other filters make the
// output (issue 19, item 4): the voted attitude mapped into its frame by its learned
// alignment (q_i = q_out ⊗ align_i⁻¹), at the output's time; the filter keeps the bias
// it kept through its re-initialisation. Levelled on one vibrating sample instead, a
// filter restarted in flight read 0.23 rad wrong in roll 9 s later. A new seed has a new
// generation; the caller applies each once (AttitudeFilter::seed), the magnetometer's
// reference left to be learned again from the next field sample.
struct FilterSeed {
  std::uint32_t generation = 0;  // 0: none yet
  std::int64_t t_ns = 0;
  Quat q = Quat::Identity();
  // rad: the attitude σ the seeded filter starts with, that of the filters the output is
  // made of; 0: the filter's initial_tilt_sigma. Started with the σ of a levelling (0.5
  // rad) instead, a seeded filter took the accelerometer for gravity in flight and drifted
  // 0.03 rad from the output within the second its link was on probation.
  double sigma = 0.0;
  bool operator==(const FilterSeed&) const = default;
};

// The feeds of one filter: what the voter decides (VotedAttitude::feeds) and what the
// filter's caller applies to its next samples.
struct FilterFeeds {
  SensorFeed accel;
  SensorFeed mag;
  FilterSeed seed;
  bool operator==(const FilterFeeds&) const = default;
};

// The newest accepted readings of one IMU, as another IMU's feed takes them.
struct SourceSample {
  static constexpr std::int64_t kNever = std::numeric_limits<std::int64_t>::min();
  std::int64_t accel_t_ns = kNever;  // time of the newest accepted sample
  Vec3 accel = Vec3::Zero();
  std::int64_t mag_t_ns = kNever;  // time of the newest one with a magnetometer reading
  Vec3 mag = Vec3::Zero();
};

// Records IMU `s`'s accepted sample as its newest readings.
void note_source(SourceSample& slot, const ImuSample& s);

// Which sensors actually fed one step (ImuFrame::fed): a feed whose source sample was
// too old falls back to none for that step.
struct FedFrom {
  std::int8_t accel = SensorFeed::kOwn;
  std::int8_t mag = SensorFeed::kOwn;
};

// Applies the feeds of one filter to its IMU's samples. Keeps the time of the last
// magnetometer sample it fed, so each of the source's samples is fed once.
class SensorFeeder {
 public:
  // `own`: this IMU's sample, as the ingress gate accepted it; `latest[j]`: IMU j's
  // newest readings. Returns the sample the filter steps on, and in `fed` what fed it.
  ImuSample feed(const ImuSample& own, const FilterFeeds& feeds,
                 std::span<const SourceSample> latest, double max_source_age_s, FedFrom& fed);

 private:
  std::int64_t last_mag_t_ns_ = SourceSample::kNever;
};

}  // namespace ftimu
