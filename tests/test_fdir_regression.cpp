// A reduced FDIR benchmark with fixed seeds (tools/ftimu-bench-fdir is the full
// one): simulated paper-profile flights, two IMUs, filters + pairer + duplex
// voter as in the daemon. A few fault rows must be detected and isolated on the
// right IMU, and fault-free flights must raise no alarm.
#include <catch2/catch.hpp>

#include <array>

#include "ftimu/core/config/config.hpp"
#include "ftimu/io/replay/simulated_set.hpp"

using namespace ftimu;

namespace {

struct Outcome {
  std::uint8_t first_faulty = 0;  // faulty mask at the first declaration
  double t_isolated = -1.0;
  bool alarm = false;  // anything declared, or Undecidable
};

// Options beyond the paper's flight: another profile, units off the centre of mass,
// another configuration.
struct Variant {
  sim::ProfileKind profile = sim::ProfileKind::paper;
  std::array<Vec3, 2> position{Vec3::Zero(), Vec3::Zero()};
  Config config;
};

Outcome fly(std::uint64_t seed, const std::string& fault, double duration,
            const Variant& variant = {}) {
  sim::Scenario s;
  s.seed = seed;
  s.imus = 2;
  s.duration = duration;
  s.profile.kind = variant.profile;
  s.layout.position[0] = variant.position[0];
  s.layout.position[1] = variant.position[1];
  if (!fault.empty()) s.faults.push_back(sim::parse_fault(fault));
  Outcome o;
  io::SimulatedRun run;
  run.observe = [&](const AlignedFrames&, const VotedAttitude& v, const FaultTolerantVoter&,
                    const sim::TruthState&) {
    bool und = false;
    for (const AutomatonReport& a : v.automata) und = und || a.state == MonitorState::kUndecidable;
    if ((v.faulty.bits() || und) && !o.alarm) {
      o.alarm = true;
      o.first_faulty = v.faulty.bits();
      o.t_isolated = ns_to_seconds(v.t_ns);
    }
  };
  io::run_simulated_set(s, variant.config, run);
  return o;
}

}  // namespace

TEST_CASE("fdir regression: fault rows are isolated on the right IMU", "[fdir_regression]") {
  struct Case {
    const char* fault;
    std::uint8_t mask;
    double t_f, max_td;
  };
  // Seeds 901-906 were not used for tuning (docs/FDIR.md).
  const Case cases[] = {
      {"imu=1,sensor=accel,axis=x,type=bias,t=8,value=0.2", 1, 8.0, 0.2},
      {"imu=2,sensor=gyro,axis=y,type=drift,t=16,value=0.2", 2, 16.0, 1.5},
      {"imu=2,sensor=mag,axis=z,type=zero,t=9", 2, 9.0, 0.3},
      {"imu=1,sensor=gyro,axis=z,type=frozen,t=12", 1, 12.0, 0.3},
  };
  std::uint64_t seed = 901;
  for (const Case& c : cases) {
    INFO(c.fault);
    const Outcome o = fly(seed++, c.fault, 20.0);
    CHECK(o.alarm);
    CHECK(o.first_faulty == c.mask);
    CHECK(o.t_isolated - c.t_f >= 0.0);
    CHECK(o.t_isolated - c.t_f <= c.max_td);
  }
}

TEST_CASE("fdir regression: fault-free flights raise no alarm", "[fdir_regression]") {
  for (std::uint64_t seed : {911u, 912u, 913u}) {
    INFO(seed);
    CHECK_FALSE(fly(seed, "", 20.0).alarm);
  }
}

TEST_CASE("fdir regression: IMUs at different points of a manoeuvring airframe raise no alarm",
          "[fdir_regression]") {
  // Two units 0.2 m apart (lever arm): in the aggressive profile's manoeuvres their
  // accelerometers part by the rotation's terms. Learned and removed (fdir.lever_arm),
  // no alarm; with the compensation off the same flights alarm.
  Variant v;
  v.profile = sim::ProfileKind::aggressive;
  v.position = {Vec3(0.06, -0.08, 0.02), Vec3(-0.05, 0.09, -0.03)};
  Variant off = v;
  off.config.fdir.lever_arm.time_constant = 0.0;
  int alarms = 0, alarms_off = 0;
  for (std::uint64_t seed : {921u, 922u, 923u, 924u}) {
    INFO(seed);
    const bool with = fly(seed, "", 60.0, v).alarm;
    CHECK_FALSE(with);
    alarms += with;
    alarms_off += fly(seed, "", 60.0, off).alarm;
  }
  CHECK(alarms == 0);
  CHECK(alarms_off >= 1);
}
