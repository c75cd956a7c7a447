// The `aligning` flag (issue 19, item 4; tilt_check.hpp): a filter that levels itself with
// nothing better to start from is not presented as right until its tilt is shown right.
// Simulated duplex flights through the core as the replay runs it (io::run_simulated_set),
// and single filters started cold in the middle of real quadrotor flights.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "ftimu/core/config/config.hpp"
#include "ftimu/core/estimation/attitude_filter.hpp"
#include "ftimu/io/replay/evaluation.hpp"
#include "ftimu/io/replay/recorded_flight.hpp"
#include "ftimu/io/replay/simulated_set.hpp"

using namespace ftimu;

namespace {

struct Aligning {
  double cleared_s = -1.0;         // s after `from`: the output no longer aligning
  double error_at_clear = -1.0;    // rad: the output's tilt error then
  double worst_aligning = 0.0;     // rad: largest output tilt error while aligning
  double worst_after = 0.0;        // rad: largest in the 5 s after it cleared
  bool ok_while_aligning = false;  // a status ok published with the flag set
  bool degraded_after = false;     // degraded at any time after it cleared (none here)
};

// Both links lost from `lost` to `lost` + 1 s (none if lost < 0): both filters re-level
// in flight on one sample each, nothing to seed them from. Observed from the return (or
// from the start).
Aligning fly(sim::ProfileKind profile, double lost, std::uint64_t seed, double ground = -1.0) {
  sim::Scenario s;
  s.seed = seed;
  s.imus = 2;
  s.duration = 90.0;
  s.profile.kind = profile;
  s.profile.ground_time = ground;
  const Config config;
  Aligning a;
  const double from = lost < 0.0 ? 0.0 : lost + 1.0;
  io::SimulatedRun run;
  run.withhold = [&](int, double t) { return lost >= 0.0 && t >= lost && t < lost + 1.0; };
  run.observe = [&](const AlignedFrames&, const VotedAttitude& v, const FaultTolerantVoter&,
                    const sim::TruthState& truth) {
    const double t = ns_to_seconds(v.t_ns);
    if (v.status == OutputStatus::kNoValidOutput || t < from) return;
    const double e = tilt_between(v.q, truth.q);
    if (v.aligning) {
      a.worst_aligning = std::max(a.worst_aligning, e);
      a.ok_while_aligning = a.ok_while_aligning || v.status == OutputStatus::kOk;
      CHECK(v.aligning_since_ns >= 0);
      return;
    }
    CHECK(v.aligning_since_ns == -1);
    if (a.cleared_s < 0.0) a.cleared_s = t - from, a.error_at_clear = e;
    if (t - from < a.cleared_s + 5.0) a.worst_after = std::max(a.worst_after, e);
    a.degraded_after = a.degraded_after || v.status != OutputStatus::kOk;
  };
  io::run_simulated_set(s, config, run);
  return a;
}

}  // namespace

TEST_CASE("filters re-levelled in flight with nothing to seed them are aligning until shown",
          "[aligning]") {
  // Measured (2026-12-24): levelled on one sample, the output starts 0.14-0.18 rad off
  // in the paper's profile; the flag clears 20-40 s after the return with the output
  // within 0.03 rad of the truth. The aggressive profile's velocity has trends of 2-5
  // m/s² over every 10 s: the test cannot show its tilt, and the flag stays (never early).
  for (const sim::ProfileKind profile :
       {sim::ProfileKind::paper, sim::ProfileKind::hover, sim::ProfileKind::aggressive})
    for (const std::uint64_t seed : {1u, 2u, 3u}) {
      const Aligning a = fly(profile, 20.0, seed);
      INFO(sim::to_string(profile)
           << " seed " << seed << ": cleared after " << a.cleared_s << " s at " << a.error_at_clear
           << " rad, " << a.worst_aligning << " rad while aligning, " << a.worst_after
           << " in the 5 s after");
      CHECK_FALSE(a.ok_while_aligning);
      if (profile != sim::ProfileKind::aggressive) {
        CHECK(a.cleared_s > 10.0);  // two windows of the test at least
        CHECK(a.cleared_s < 60.0);
      }
      if (a.cleared_s >= 0.0) {
        CHECK(a.error_at_clear < 0.05);
        CHECK(a.worst_after < 0.05);
      }
      if (profile == sim::ProfileKind::paper) CHECK(a.worst_aligning > 0.1);  // the case
    }
}

TEST_CASE("a start on the ground is aligned at the first still window", "[aligning]") {
  const Aligning a = fly(sim::ProfileKind::paper, -1.0, 7, 5.0);
  INFO("cleared after " << a.cleared_s << " s at " << a.error_at_clear << " rad");
  CHECK_FALSE(a.ok_while_aligning);
  REQUIRE(a.cleared_s >= 0.0);
  CHECK(a.cleared_s < 1.5);  // the voter's start-up, then one rest window (0.5 s)
  CHECK(a.error_at_clear < 0.01);
}

TEST_CASE("a seeded restart is aligned: another IMU's output vouches for it", "[aligning]") {
  sim::Scenario s;
  s.seed = 4444;
  s.imus = 2;
  s.duration = 40.0;
  s.profile.kind = sim::ProfileKind::aggressive;
  const Config config;
  bool aligning_after = false, seeded_aligned = false;
  io::SimulatedRun run;
  run.withhold = [](int imu, double t) { return imu == 0 && t >= 30.0 && t < 31.0; };
  run.observe = [&](const AlignedFrames& set, const VotedAttitude& v, const FaultTolerantVoter&,
                    const sim::TruthState&) {
    const double t = ns_to_seconds(v.t_ns);
    if (t > 5.0) aligning_after = aligning_after || v.aligning;
    if (t > 31.2 && set.frame[0]) seeded_aligned = set.frame[0]->estimate.aligned;
  };
  io::run_simulated_set(s, config, run);
  CHECK_FALSE(aligning_after);
  CHECK(seeded_aligned);
}

namespace {

// IMU 1 of a real flight: one filter from the start of the log, one started cold at
// `cold_s` into it. Returns the tilt between them when the cold one's tilt is shown, and
// the largest while it is not.
struct ColdStart {
  double cleared_s = -1.0;
  double at_clear = -1.0;
  double worst_aligning = 0.0;
};

ColdStart cold_start(const std::string& name, double cold_s) {
  const io::RecordedFlight f =
      io::load_recorded_flight(io::default_data_dir() + "/ansfl-mimu/" + name, name);
  REQUIRE(!f.imus.empty());
  const Config config;
  AttitudeFilter whole(config.filter), cold(config.filter);
  const std::int64_t start = f.imus[0].front().t_ns + seconds_to_ns(cold_s);
  ColdStart r;
  for (const ImuSample& s : f.imus[0]) {
    whole.step(s);
    if (s.t_ns < start) continue;
    cold.step(s);
    const double d = tilt_between(whole.estimate().q, cold.estimate().q);
    if (!cold.estimate().aligned) {
      r.worst_aligning = std::max(r.worst_aligning, d);
    } else if (r.cleared_s < 0.0) {
      r.cleared_s = ns_to_seconds(s.t_ns - start);
      r.at_clear = d;
    }
  }
  return r;
}

}  // namespace

TEST_CASE("real flight: a filter started cold in the air is aligning until it agrees",
          "[aligning][real flight]") {
  // The reference is the same DOT's filter run from the log's start: the cold filter's
  // tilt against it. Levelled in the slalom of path_1 it starts 0.67 rad off and is never
  // shown in the 15 s left; on the straight flight it clears after 30 s, 0.01 rad off.
  const ColdStart slalom = cold_start("horizontal/path_1", 5.0);
  INFO("path_1: cleared after " << slalom.cleared_s << " s, " << slalom.at_clear << " rad; "
                                << slalom.worst_aligning << " rad while aligning");
  CHECK(slalom.worst_aligning > 0.3);
  if (slalom.cleared_s >= 0.0) CHECK(slalom.at_clear < 0.05);
  const ColdStart straight = cold_start("straight-1111", 5.0);
  INFO("straight-1111: cleared after " << straight.cleared_s << " s, " << straight.at_clear
                                       << " rad; " << straight.worst_aligning
                                       << " rad while aligning");
  CHECK(straight.worst_aligning > 0.1);
  REQUIRE(straight.cleared_s > 0.0);
  CHECK(straight.at_clear < 0.05);
}
