// The interface between the per-IMU attitude filters and the fault monitor /
// voter (paper section IV). Pure core types: the replay and the daemon's voter
// thread exchange exactly these, so both run the same decisions.
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "ftimu/core/estimation/attitude_filter.hpp"
#include "ftimu/core/estimation/sample_gate.hpp"
#include "ftimu/core/fdir/imu_set.hpp"
#include "ftimu/core/fdir/monitor_state.hpp"
#include "ftimu/core/fdir/sensor.hpp"
#include "ftimu/core/fdir/sensor_feed.hpp"

namespace ftimu {

// What one IMU contributes for one sample: the raw sample and its own UKF's view
// (a-priori predicted outputs, innovations, a-posteriori attitude and bias).
// The daemon's reader thread builds it and pushes it through its SPSC ring.
struct ImuFrame {
  std::uint8_t imu = 0;             // 0-based index
  ImuSample sample;                 // t_ns is this IMU's own receive time
  AttitudeEstimate estimate;        // after the filter's step on `sample`
  std::uint32_t filter_resets = 0;  // AttitudeFilterCounters::initialisations
  bool gyro_step = false;  // the gate took a gyro step no vehicle makes (SampleGate::took_step)
  FedFrom fed;             // whose accelerometer and magnetometer fed the filter (sensor_feed.hpp)
};

// The voter's feeds for one filter as its caller applies them (sensor_feed.hpp): the
// plan, every IMU's newest readings, the filter's feeder and the age limit of a source.
struct FeedInput {
  const FilterFeeds* feeds = nullptr;
  std::span<const SourceSample> latest;
  SensorFeeder* feeder = nullptr;
  double max_source_age_s = 0.05;
};

// One sample through its IMU's ingress checks (sample_gate.hpp) and filter into
// the frame the pairer takes (`imu` is left as it is): what the daemon's reader
// thread does per sample, and what the replay and the benchmarks do, so that all of
// them run the same step. False: the gate refused the sample, no frame is made, and
// the filter predicts through the gap at its next sample, as for a missed one.
// With `feed`, the filter steps on the sample its feeds make of this one, while the
// frame carries this IMU's own sample: the fault monitor goes on judging its own
// sensors, the isolated one included (re-admission), against the filter's prediction.
inline bool step_frame(SampleGate& gate, AttitudeFilter& filter, const ImuSample& sample,
                       ImuFrame& frame, const FeedInput* feed = nullptr) {
  ImuSample s = sample;
  if (gate.check(s) != SampleVerdict::kAccepted) return false;
  frame.sample = s;
  frame.fed = {};
  if (feed && feed->feeds && feed->feeder)
    s = feed->feeder->feed(s, *feed->feeds, feed->latest, feed->max_source_age_s, frame.fed);
  // A step the gate took after refusing it is real to the gate: not the guard's to hold.
  frame.estimate = filter.step(s, !gate.took_step());
  // A gyro sample the spike guard holds back is not shown to the fault monitor either:
  // the frame carries the reading the filter used in its place (spike_guard.hpp). One
  // sample that the next takes back must not switch the output.
  if (frame.estimate.gyro_held) frame.sample.gyro = frame.estimate.rate + frame.estimate.bias;
  frame.filter_resets = filter.counters().initialisations;
  frame.gyro_step = gate.took_step();
  return true;
}

// One transition of one automaton (the `--events` JSON Lines of CONVENTIONS.md).
// What made a transition, where the automata's comparison was not all of it: the
// preflight check at rest (preflight_check.hpp). `--events` says "cause": "preflight".
enum class EventCause : std::uint8_t { kMonitor = 0, kPreflight = 1 };

struct MonitorEvent {
  std::int64_t t_ns = 0;
  Sensor sensor = Sensor::kAccel;
  MonitorState from = MonitorState::kNormal;
  MonitorState to = MonitorState::kNormal;
  std::uint8_t imu = 0;   // 1-based IMU that the transition names, 0 where it names none
  std::uint8_t unit = 0;  // link automaton only: 1-based IMU whose link it watches (0 for A, G, M)
  ImuSet faulty;          // the IMUs the automaton has isolated after the transition
  EventCause cause = EventCause::kMonitor;
};

enum class OutputStatus : std::uint8_t {
  kOk = 0,
  kDegraded = 1,
  kNoValidOutput = 2
};  // = Datagram::SystemStatus
enum class OutputSource : std::uint8_t {
  kNone = 0,
  kImu1 = 1,
  kImu2 = 2,
  kImu3 = 3,
  kBlend = 4
};  // = Datagram::Source

// The voted output for one time-aligned set of frames.
struct VotedAttitude {
  std::int64_t t_ns = 0;               // sample time of the set
  Quat q = Quat::Identity();           // body to NED, bumpless across source switches
  Vec3 euler = Vec3::Zero();           // roll, pitch, yaw of q
  Vec3 rate = Vec3::Zero();            // voted bias-corrected body rates, rad/s
  Vec3 specific_force = Vec3::Zero();  // voted accelerometer, m/s²
  ImuSet faulty;                       // IMUs declared faulty by any automaton
  ImuSet suspected;  // healthy IMUs left out of the output meanwhile (an automaton's suspect)
  ImuSet rejoining;  // of them, those come back and waiting to agree (voter_rejoin.cpp)
  OutputStatus status = OutputStatus::kOk;
  OutputSource source = OutputSource::kNone;
  std::array<AutomatonReport, kSensorCount> automata{};  // accel, gyro, mag, link
  std::uint32_t reset_counter = 0;  // incremented whenever q steps (as PX4's quat_reset_counter)
  Quat delta_q_reset = Quat::Identity();  // q_after ⊗ q_before⁻¹ of the last step

  // Sensor-level reconfiguration (sensor_feed.hpp): what feeds each IMU's filter from
  // its next sample on. The filters' callers apply it (step_frame's FeedInput).
  std::array<FilterFeeds, kMaxImus> feeds{};
  // Whether a filter of the output fuses a healthy magnetometer; else the heading runs
  // on the gyros alone (tilt still aided), since the sample time below (-1 while aided).
  bool heading_aided = false;
  std::int64_t heading_unaided_since_ns = -1;
  // Every filter of the output that is fed a healthy magnetometer rejects its field as
  // disturbed (its norm or dip off the field it learned: flying past steel, a common
  // anomaly that no comparison of the magnetometers shows): the heading runs on the
  // gyros meanwhile, heading_aided false.
  bool mag_disturbed = false;
  std::int64_t no_output_since_ns = -1;  // status kNoValidOutput since this sample time
  // A filter of the output has not shown its tilt right since it levelled itself on one
  // sample (tilt_check.hpp: started in flight with no healthy IMU to seed it and no saved
  // state): the status is at best degraded, since the sample time below (-1: aligned).
  bool aligning = false;
  std::int64_t aligning_since_ns = -1;
};

}  // namespace ftimu
