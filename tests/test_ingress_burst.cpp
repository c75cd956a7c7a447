// Bursts of bad samples on one IMU (issue 23), through the gate, the filters, the pairer
// and the duplex voter as the daemon runs them (step_frame). A single bad sample is the
// gate's (test_sample_gate.cpp, test_daemon_faults.cpp); a burst is where the gate and
// the fault monitor meet: absurd values are refused one by one and leave a gap, which the
// link automaton judges; values in range that stay are taken after max_step_rejects, and
// then they are the fault monitor's to isolate. Either way the controller never sees them.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "ftimu/core/config/config.hpp"
#include "ftimu/io/replay/simulated_set.hpp"

using namespace ftimu;

namespace {

struct BurstRun {
  std::uint64_t rejected = 0;     // by IMU 2's gate
  bool no_output = false;         // any "no valid output" after the first voted sample
  double largest_step_deg = 0.0;  // between consecutive voted attitudes, after start-up
  double worst_error_deg = 0.0;   // voted against the truth, after start-up
  ImuSet isolated_by_gyro;        // IMUs the gyro automaton ever isolated
  ImuSet isolated_by_link;        // IMUs a link automaton ever faulted
  ImuSet faulty_at_end;
};

double angle_deg(const Quat& a, const Quat& b) {
  return 2.0 * std::acos(std::min(1.0, std::abs(a.dot(b)))) * 180.0 / 3.141592653589793;
}

// A 14 s hover-and-manoeuvre flight (seed 5), IMU 2's gyro y replaced by `fault`.
BurstRun fly(const std::string& fault) {
  sim::Scenario s;
  s.seed = 5;
  s.imus = 2;
  s.duration = 14.0;
  s.faults.push_back(sim::parse_fault(fault));
  BurstRun r;
  bool started = false;
  Quat last = Quat::Identity();
  io::SimulatedRun run;
  run.observe = [&](const AlignedFrames&, const VotedAttitude& v, const FaultTolerantVoter& voter,
                    const sim::TruthState& truth) {
    for (const MonitorEvent& e : voter.events()) {
      if (e.to != MonitorState::kFault) continue;
      if (e.sensor == Sensor::kGyro) r.isolated_by_gyro |= e.faulty;
      if (e.sensor == Sensor::kLink) r.isolated_by_link |= e.faulty;
    }
    if (v.status != OutputStatus::kNoValidOutput && v.t_ns > seconds_to_ns(3.0)) {
      if (started) r.largest_step_deg = std::max(r.largest_step_deg, angle_deg(last, v.q));
      r.worst_error_deg = std::max(r.worst_error_deg, angle_deg(v.q, truth.q));
      started = true;
      last = v.q;
    }
    r.no_output = r.no_output || (started && v.status == OutputStatus::kNoValidOutput);
    r.faulty_at_end = v.faulty;
  };
  r.rejected = io::run_simulated_set(s, Config{}, run).ingress[1].rejected();
  return r;
}

}  // namespace

TEST_CASE("ingress burst: absurd samples are refused one by one and cost the link, not the IMU",
          "[ingress_burst]") {
  // 0.5 s of gyro y = 1e30 on IMU 2 at 200 Hz: 100 samples, each refused.
  const BurstRun r = fly("imu=2,sensor=gyro,axis=y,type=bias,t=6,t_end=6.5,value=1e30");
  CHECK(r.rejected == 100);
  // The gap is a lost link for its length, never a gyro fault: nothing reached a filter.
  CHECK(r.isolated_by_link == ImuSet::of(1));
  CHECK(r.isolated_by_gyro.empty());
  // Re-admitted once good samples are back (link probation), the output on IMU 1 alone
  // meanwhile, without a step and never "no valid output".
  CHECK(r.faulty_at_end.empty());
  CHECK_FALSE(r.no_output);
  CHECK(r.largest_step_deg < 1.0);
  CHECK(r.worst_error_deg < 3.0);
}

TEST_CASE("ingress burst: an in-range spike that stays is taken and isolated by the monitor",
          "[ingress_burst]") {
  // 0.1 s of gyro y + 30 rad/s on IMU 2: the first max_step_rejects samples of the step
  // up and of the step back are refused, then each level is taken (a step that stays is
  // not the gate's to judge). The taken step leaves IMU 2 out of the output at once
  // (stepped_gyros), and the gyro automaton isolates it. Before: the step was compared
  // over the refused samples' time, passed as plausible, went into the blend for the
  // alert window, and the published attitude was 13° off.
  const BurstRun r = fly("imu=2,sensor=gyro,axis=y,type=bias,t=6,t_end=6.1,value=30");
  CHECK(r.rejected == 4);
  CHECK(r.isolated_by_gyro.contains(1));
  CHECK_FALSE(r.isolated_by_gyro.contains(0));
  CHECK_FALSE(r.no_output);
  CHECK(r.largest_step_deg < 1.0);
  CHECK(r.worst_error_deg < 3.0);
}
