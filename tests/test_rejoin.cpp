// A filter that comes back waits out of the output until it agrees with it
// (voter_rejoin.cpp; issue 19, item 5). Simulated duplex flights through the core as the
// replay runs it (io::run_simulated_set).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "ftimu/core/config/config.hpp"
#include "ftimu/io/replay/simulated_set.hpp"

using namespace ftimu;

namespace {

struct Run {
  double t_readmitted = -1.0;        // s: the gyro automaton re-admitted IMU 2
  double t_rejoined = -1.0;          // s: IMU 2 back in the output after that
  double filter_tilt = 0.0;          // rad: IMU 2's filter against the truth, largest from
                                     // its re-admission until it rejoined
  double output_tilt = 0.0;          // rad: RMS output tilt error over 10 s after re-admission
  bool suspected_meanwhile = false;  // IMU 2 reported as left out while it waited
};

// A gyro bias of 0.5 rad/s on IMU 2's y axis from 20 to 21 s: isolated, then re-admitted
// once the bias is gone, its filter still off by what it integrated meanwhile (and by
// the bias it learned while the accelerometer pulled it back: 0.17 rad at 60 s, 0.01
// rad at 110 s).
Run fly(double rejoin_attitude) {
  sim::Scenario s;
  s.seed = 4343;
  s.imus = 2;
  s.duration = 120.0;
  s.faults.push_back(
      sim::parse_fault("imu=2,sensor=gyro,axis=y,type=bias,t=20,t_end=21,value=0.5"));
  Config config;
  config.fdir.output.rejoin_attitude = rejoin_attitude;
  Run r;
  double sq = 0.0;
  int n = 0;
  io::SimulatedRun run;
  run.observe = [&](const AlignedFrames& set, const VotedAttitude& v,
                    const FaultTolerantVoter& voter, const sim::TruthState& truth) {
    const double t = ns_to_seconds(v.t_ns);
    for (const MonitorEvent& e : voter.events())
      if (e.sensor == Sensor::kGyro && e.from == MonitorState::kFault && !e.faulty.contains(1) &&
          r.t_readmitted < 0.0) {
        r.t_readmitted = t;
      }
    if (r.t_readmitted < 0.0 || v.status == OutputStatus::kNoValidOutput) return;
    if (r.t_rejoined < 0.0 && set.frame[1])
      r.filter_tilt = std::max(r.filter_tilt, tilt_between(set.frame[1]->estimate.q, truth.q));
    if (t < r.t_readmitted + 10.0) {
      const double e = tilt_between(v.q, truth.q);
      sq += e * e;
      ++n;
    }
    if (v.suspected.contains(1)) r.suspected_meanwhile = true;
    if (r.t_rejoined < 0.0 && v.source == OutputSource::kBlend) r.t_rejoined = t;
  };
  io::run_simulated_set(s, config, run);
  r.output_tilt = n ? std::sqrt(sq / n) : 0.0;
  return r;
}

}  // namespace

TEST_CASE("a filter re-admitted after a gyro fault waits out of the output until it agrees",
          "[rejoin]") {
  const Run before = fly(kPi);  // any tilt rejoins: what the monitor did before
  const Run r = fly(Config{}.fdir.output.rejoin_attitude);
  INFO("readmitted " << r.t_readmitted << " s, filter tilt " << r.filter_tilt << " rad, rejoined "
                     << r.t_rejoined << " s; output tilt " << r.output_tilt << " (before "
                     << before.output_tilt << ")");
  REQUIRE(r.t_readmitted > 21.0);
  CHECK(r.filter_tilt > 0.03);  // the filter came back off
  CHECK(before.t_rejoined == Approx(before.t_readmitted).margin(0.05));
  CHECK(r.suspected_meanwhile);
  CHECK(r.t_rejoined > r.t_readmitted + 1.0);
  // Meanwhile the output is IMU 1's alone, not a blend with a filter 4° off.
  CHECK(r.output_tilt < 0.7 * before.output_tilt);
}

namespace {

struct Restart {
  double filter_tilt = -1.0;  // rad: IMU 1's filter against the output, 0.5 s after it returns
  double output_tilt = 0.0;   // rad: the output against the truth then
  double truth_tilt = 0.0;    // rad: IMU 1's filter against the truth then
  double t_rejoined = -1.0;   // s: IMU 1 back in the output
  double rejoin_tilt = -1.0;  // rad: its filter against the output at that moment
};

// IMU 1's link lost from 30 to 31 s (its filter re-initialises on the gap), in flight.
Restart lose_and_return(bool seeded, sim::ProfileKind profile) {
  sim::Scenario s;
  s.seed = 4444;
  s.imus = 2;
  s.duration = 45.0;
  s.profile.kind = profile;
  Config config;
  config.fdir.reconfiguration.enabled = seeded;
  Restart r;
  io::SimulatedRun run;
  run.withhold = [](int imu, double t) { return imu == 0 && t >= 30.0 && t < 31.0; };
  run.observe = [&](const AlignedFrames& set, const VotedAttitude& v, const FaultTolerantVoter&,
                    const sim::TruthState& truth) {
    const double t = ns_to_seconds(v.t_ns);
    if (set.frame[0] && t >= 31.5 && r.filter_tilt < 0.0) {
      r.filter_tilt = tilt_between(set.frame[0]->estimate.q, v.q);
      r.output_tilt = tilt_between(v.q, truth.q);
      r.truth_tilt = tilt_between(set.frame[0]->estimate.q, truth.q);
    }
    if (t > 31.0 && r.t_rejoined < 0.0 && v.source == OutputSource::kBlend && set.frame[0]) {
      r.t_rejoined = t;
      r.rejoin_tilt = tilt_between(set.frame[0]->estimate.q, v.q);
    }
  };
  io::run_simulated_set(s, config, run);
  return r;
}

}  // namespace

TEST_CASE("a filter restarted in flight starts from the voted attitude and rejoins aligned",
          "[rejoin]") {
  // In the aggressive profile, levelled on one sample of its own accelerometer, the filter
  // starts 0.5 rad off; seeded, within its healthy spread of the output.
  const Restart before = lose_and_return(false, sim::ProfileKind::aggressive);
  const Restart r = lose_and_return(true, sim::ProfileKind::aggressive);
  INFO("aggressive, 0.5 s after the return: filter " << r.filter_tilt << " rad from the output "
                                                     << "(levelled: " << before.filter_tilt
                                                     << "), the output " << r.output_tilt
                                                     << " from the truth");
  CHECK(before.filter_tilt > 0.1);
  CHECK(r.filter_tilt < 0.03);
  CHECK(r.truth_tilt < r.output_tilt + 0.03);  // it inherits the output's error, no more
  // In the paper's profile it rejoins as soon as its link is re-admitted (1 s of
  // probation), within rejoin_attitude of the output.
  const Restart calm = lose_and_return(true, sim::ProfileKind::paper);
  INFO("paper: rejoined at " << calm.t_rejoined << " s, " << calm.rejoin_tilt
                             << " rad from the output");
  REQUIRE(calm.t_rejoined > 31.0);
  CHECK(calm.t_rejoined < 32.5);
  CHECK(calm.rejoin_tilt < 0.03);  // the learned alignment of the two IMUs, ≈ 0.02 rad
}

TEST_CASE("a missed frame is not a return: the filter stays in the output", "[rejoin]") {
  sim::Scenario s;
  s.seed = 4545;
  s.imus = 2;
  s.duration = 25.0;
  bool ever_rejoining = false, blend_after = false;
  io::SimulatedRun run;
  // One sample of IMU 1 missing at 20 s (a late frame the pairer left out).
  run.withhold = [](int imu, double t) { return imu == 0 && t >= 20.0 && t < 20.004; };
  run.observe = [&](const AlignedFrames&, const VotedAttitude& v, const FaultTolerantVoter&,
                    const sim::TruthState&) {
    const double t = ns_to_seconds(v.t_ns);
    if (t < 19.0) return;
    ever_rejoining = ever_rejoining || !v.rejoining.empty();
    if (t > 20.02 && t < 20.1) blend_after = v.source == OutputSource::kBlend;
  };
  // Any return would wait here: no two filters agree this closely (on the DOT flights a
  // healthy pair's aligned tilts differ by degrees, so one missed frame kept an IMU out).
  Config config;
  config.fdir.output.rejoin_attitude = 1e-9;
  io::run_simulated_set(s, config, run);
  CHECK_FALSE(ever_rejoining);
  CHECK(blend_after);
}

TEST_CASE("an IMU unplugged and replugged ten times in flight rejoins aligned every time",
          "[rejoin]") {
  // IMU 1's link lost for 0.5 s every 5 s from 8 s on (in the air from 5 s): each time its
  // filter re-initialises on the gap, is seeded from the others' attitude, and rejoins the
  // output once its link's probation (1 s) is over and its tilt, mapped by its learned
  // alignment, agrees with the output's filters within rejoin_attitude (0.02 rad). Two
  // healthy filters' mapped tilts wander apart by a few hundredths of a radian in the
  // paper's manoeuvres, so that moment may come later (measured 2026-12-24: each return
  // rejoined at the end of its probation, 0.001-0.015 rad from the published output).
  sim::Scenario s;
  s.seed = 7171;
  s.imus = 2;
  s.duration = 60.0;
  const Config config;
  struct Return {
    double back_s = 0.0;
    double rejoined_s = -1.0;
    double tilt = -1.0;
  };
  std::vector<Return> returns;
  bool out = false;
  io::SimulatedRun run;
  run.withhold = [](int imu, double t) {
    if (imu != 0 || t < 8.0 || t >= 58.0) return false;
    return std::fmod(t - 8.0, 5.0) < 0.5;
  };
  run.observe = [&](const AlignedFrames& set, const VotedAttitude& v,
                    const FaultTolerantVoter& voter, const sim::TruthState&) {
    const double t = ns_to_seconds(v.t_ns);
    const bool in = set.frame[0] != nullptr && v.source == OutputSource::kBlend;
    if (set.frame[0] == nullptr && !out && t >= 8.0) out = true;
    if (out && set.frame[0] != nullptr && (returns.empty() || returns.back().rejoined_s >= 0.0))
      if (returns.empty() || returns.back().back_s < t - 1.0) returns.push_back({t});
    if (out && in && !returns.empty() && returns.back().rejoined_s < 0.0) {
      Quat a0, a1;
      REQUIRE(voter.alignment(0, a0));
      REQUIRE(voter.alignment(1, a1));
      returns.back().rejoined_s = t;
      returns.back().tilt = tilt_between((set.frame[0]->estimate.q * a0).normalized(), v.q);
      out = false;
    }
  };
  io::run_simulated_set(s, config, run);
  CHECK(returns.size() == 10);
  for (const Return& r : returns) {
    INFO("back at " << r.back_s << " s, rejoined at " << r.rejoined_s << " s, " << r.tilt
                    << " rad from the output");
    CHECK(r.rejoined_s >= r.back_s);
    CHECK(r.rejoined_s >= r.back_s + 1.0);  // the link's probation
    CHECK(r.rejoined_s < r.back_s + 4.0);
    CHECK(r.tilt >= 0.0);
    CHECK(r.tilt <= 0.02);
  }
}
