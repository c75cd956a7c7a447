// Sensor-level reconfiguration (voter_feeds.cpp, sensor_feed.hpp; issue 19): two faults
// on different sensors of different IMUs cost those two sensors, not the attitude.
// Simulated duplex flights through the filters, pairer and voter as the replay runs them
// (io::run_simulated_set), with fdir.reconfiguration on and, to show what it changes, off.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "ftimu/core/config/config.hpp"
#include "ftimu/io/replay/simulated_set.hpp"

using namespace ftimu;

namespace {

struct Run {
  long sets = 0;           // sets voted from the first fault on
  long valid = 0;          // of them, with a valid output
  double tilt_max = 0.0;   // rad, largest tilt error of a valid output against the truth
  double angle_max = 0.0;  // rad, the same for the whole attitude
  VotedAttitude last;      // the output at the end of the flight
};

// `faults` in the CLI's --fault syntax; IMU 1's samples are withheld from `lose_imu1` on
// (its link lost).
Run fly(const std::vector<std::string>& faults, bool reconfigure, double lose_imu1 = 1e9) {
  sim::Scenario s;
  s.seed = 4242;
  s.imus = 2;
  s.duration = 60.0;
  for (const std::string& f : faults) s.faults.push_back(sim::parse_fault(f));
  const double t_first = s.faults.empty() ? 0.0 : s.faults.front().t_start;
  Config config;
  config.fdir.reconfiguration.enabled = reconfigure;
  Run r;
  io::SimulatedRun run;
  run.withhold = [&](int imu, double t) { return imu == 0 && t >= lose_imu1; };
  run.observe = [&](const AlignedFrames&, const VotedAttitude& v, const FaultTolerantVoter&,
                    const sim::TruthState& truth) {
    r.last = v;
    if (ns_to_seconds(v.t_ns) < t_first) return;
    ++r.sets;
    if (v.status == OutputStatus::kNoValidOutput) return;
    ++r.valid;
    r.tilt_max = std::max(r.tilt_max, tilt_between(v.q, truth.q));
    r.angle_max = std::max(r.angle_max, angle_between(v.q, truth.q));
  };
  io::run_simulated_set(s, config, run);
  return r;
}

const std::string kAccel1 = "imu=1,sensor=accel,axis=x,type=bias,t=20,value=0.2";
const std::string kMag2 = "imu=2,sensor=mag,axis=x,type=bias,t=35,value=0.2";
const std::string kGyro2 = "imu=2,sensor=gyro,axis=x,type=bias,t=35,value=1.74";

}  // namespace

TEST_CASE(
    "an accelerometer fault on one IMU and a magnetometer fault on the other leave a "
    "valid output",
    "[reconfiguration]") {
  const Run before = fly({kAccel1, kMag2}, false);
  CHECK(before.valid < before.sets);  // both IMUs out: no valid output
  const Run r = fly({kAccel1, kMag2}, true);
  CHECK(r.valid == r.sets);
  CHECK(r.tilt_max < 0.10);
  CHECK(r.angle_max < 0.25);
  // Filter 1 takes IMU 2's accelerometer, filter 2 IMU 1's magnetometer; both make the output.
  CHECK(r.last.feeds[0].accel.from == 1);
  CHECK(r.last.feeds[0].mag.own());
  CHECK(r.last.feeds[1].accel.own());
  CHECK(r.last.feeds[1].mag.from == 0);
  CHECK(r.last.status == OutputStatus::kDegraded);
  CHECK(r.last.source == OutputSource::kBlend);
  CHECK(r.last.heading_aided);
  CHECK(r.last.faulty == ImuSet::first(2));  // both IMUs have an isolated sensor
}

TEST_CASE(
    "after an accelerometer fault on one IMU, a gyro fault on the other: the first "
    "IMU's filter carries the output on the other's accelerometer",
    "[reconfiguration]") {
  const Run before = fly({kAccel1, kGyro2}, false);
  CHECK(before.valid < before.sets);
  const Run r = fly({kAccel1, kGyro2}, true);
  CHECK(r.valid == r.sets);
  CHECK(r.tilt_max < 0.10);
  CHECK(r.last.feeds[0].accel.from == 1);  // IMU 2's accelerometer is healthy, its gyro not
  CHECK(r.last.source == OutputSource::kImu1);
  CHECK(r.last.status == OutputStatus::kDegraded);
}

TEST_CASE(
    "with no healthy magnetometer left the heading runs on the gyros, flagged, and the "
    "output stays valid",
    "[reconfiguration]") {
  // IMU 2's magnetometer isolated at 35 s, IMU 1 lost at 45 s: filter 2 goes on with its
  // own gyro and accelerometer and no magnetometer.
  const Run r = fly({kMag2}, true, 45.0);
  CHECK(r.valid == r.sets);
  CHECK(r.last.source == OutputSource::kImu2);
  CHECK(r.last.feeds[1].mag.from == SensorFeed::kNone);
  CHECK_FALSE(r.last.heading_aided);
  CHECK(r.last.heading_unaided_since_ns >= seconds_to_ns(45.0));
  CHECK(r.last.heading_unaided_since_ns < seconds_to_ns(45.2));
  CHECK(r.tilt_max < 0.05);
}

TEST_CASE("a fault-free flight feeds every filter from its own sensors, heading aided",
          "[reconfiguration]") {
  const Run r = fly({}, true);
  CHECK(r.valid == r.sets);
  for (const FilterFeeds& f : r.last.feeds) {
    CHECK(f.accel.own());
    CHECK(f.mag.own());
  }
  CHECK(r.last.heading_aided);
  CHECK(r.last.heading_unaided_since_ns == -1);
  CHECK(r.last.no_output_since_ns == -1);
}

TEST_CASE(
    "a field anomaly both magnetometers see isolates nobody, and the heading runs on the "
    "gyros, flagged, while it lasts",
    "[reconfiguration]") {
  // Flying past steel (issue 18, item 6): the same 0.5 |M_E| on every axis of both
  // magnetometers for 3 s. The comparison of the two sees nothing; each filter rejects
  // the field (its norm and dip off the learned one), so neither heading follows it.
  sim::Scenario s;
  s.seed = 4242;
  s.imus = 2;
  s.duration = 40.0;
  for (const char* f : {"imu=1,sensor=mag,axis=all,type=bias,t=20,value=0.5,t_end=23",
                        "imu=2,sensor=mag,axis=all,type=bias,t=20,value=0.5,t_end=23"})
    s.faults.push_back(sim::parse_fault(f));
  Config config;
  int events = 0;
  long during = 0, disturbed = 0, unaided = 0, after = 0, flagged_after = 0;
  double heading_err = 0.0;
  io::SimulatedRun run;
  run.observe = [&](const AlignedFrames&, const VotedAttitude& v, const FaultTolerantVoter& voter,
                    const sim::TruthState& truth) {
    events += static_cast<int>(voter.events().size());
    const double t = ns_to_seconds(v.t_ns);
    if (t >= 20.2 && t < 23.0) {
      ++during;
      disturbed += v.mag_disturbed;
      unaided += !v.heading_aided;
      heading_err = std::max(heading_err, angle_between(v.q, truth.q));
    }
    if (t >= 24.0) {
      ++after;
      flagged_after += v.mag_disturbed || !v.heading_aided;
    }
  };
  io::run_simulated_set(s, config, run);
  CHECK(events == 0);
  REQUIRE(during > 0);
  CHECK(disturbed == during);
  CHECK(unaided == during);
  CHECK(flagged_after == 0);
  CHECK(after > 0);
  CHECK(heading_err < 0.1);
}
