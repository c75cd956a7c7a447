// IMUs at different rates and with clock offsets (issue 18, item 4): simulated flights
// whose units sample on their own clocks (sim ClockParams), through the same core as
// ftimu-replay and ftimud. Each link is judged against its own rate, so none flaps;
// the automata compare the units and isolate a faulty one as at one rate.
#include <catch2/catch.hpp>

#include <cstdio>

#include "ftimu/core/config/config.hpp"
#include "ftimu/io/replay/simulated_set.hpp"
#include "ftimu/sim/rng.hpp"

using namespace ftimu;

namespace {

struct Clocks {
  double base = 1000.0;  // Hz: the flight's steps
  Vec3 rate, phase, offset, jitter = Vec3::Zero();
};

struct Outcome {
  int link_events = 0;            // transitions of the link automata
  std::array<double, 2> lag{};    // s, each unit's learned clock lag at the end
  int alerts = 0;                 // Normal → Alert of A, G, M
  std::uint8_t first_faulty = 0;  // faulty mask at the first declaration
  double t_declared = -1.0;
  double max_error = 0.0;  // rad, published attitude against the truth, after `settle`
  int sets = 0;
  int no_output = 0;
};

// The simulator's aggressive profile with the units 0.15 m apart (lever arm): where
// a high rate meets the per-unit scale factors.
struct Airframe {
  sim::ProfileKind profile = sim::ProfileKind::paper;
  std::array<Vec3, 2> position{Vec3::Zero(), Vec3::Zero()};
};

// The aggressive profile with ftimu-bench-fdir's layout of its fault-free flight `seed`
// (tools/ftimu-bench-fdir: each unit within ±0.12 m per axis).
Airframe benchmark_airframe(std::uint64_t seed) {
  Airframe frame{sim::ProfileKind::aggressive, {}};
  sim::Rng rng(sim::mix_seed(seed, 0x300));
  for (Vec3& r : frame.position)
    for (int a = 0; a < 3; ++a) r[a] = rng.uniform(-0.12, 0.12);
  return frame;
}

Outcome fly(std::uint64_t seed, const Clocks& c, const std::string& fault = "",
            double duration = 30.0, double settle = 8.0, const Airframe& frame = {},
            const Config& config = {}) {
  sim::Scenario s;
  s.seed = seed;
  s.imus = 2;
  s.profile.kind = frame.profile;
  s.layout.position[0] = frame.position[0];
  s.layout.position[1] = frame.position[1];
  s.rate = c.base;
  s.duration = duration;
  s.clock.rate = c.rate;
  s.clock.phase = c.phase;
  s.clock.offset = c.offset;
  s.clock.jitter = c.jitter;
  if (!fault.empty()) s.faults.push_back(sim::parse_fault(fault));
  Outcome o;
  io::SimulatedRun run;
  run.observe = [&](const AlignedFrames&, const VotedAttitude& v, const FaultTolerantVoter& voter,
                    const sim::TruthState& truth) {
    ++o.sets;
    o.lag = {voter.clock_lag(0), voter.clock_lag(1)};
    for (const MonitorEvent& e : voter.events()) {
      if (e.sensor == Sensor::kLink) ++o.link_events;
      if (e.sensor != Sensor::kLink && e.to == MonitorState::kAlert) ++o.alerts;
    }
    if (v.faulty.bits() && o.t_declared < 0.0) {
      o.first_faulty = v.faulty.bits();
      o.t_declared = ns_to_seconds(v.t_ns);
    }
    if (v.status == OutputStatus::kNoValidOutput) ++o.no_output;
    if (ns_to_seconds(truth.t_ns) >= settle && v.status != OutputStatus::kNoValidOutput)
      o.max_error = std::max(o.max_error, angle_between(v.q, truth.q));
  };
  io::run_simulated_set(s, config, run);
  return o;
}

void report(const char* what, const Outcome& o) {
  std::printf(
      "%-34s sets %6d  link events %3d  alerts %3d  faulty %u at %.3f s  max error %.4f rad\n",
      what, o.sets, o.link_events, o.alerts, o.first_faulty, o.t_declared, o.max_error);
}

const Clocks k200and250{1000.0, Vec3(200, 250, 0), Vec3(0, 0.001, 0), Vec3::Zero()};
const Clocks k200and1000{1000.0, Vec3(200, 1000, 0), Vec3(0.002, 0, 0), Vec3::Zero()};
// Stamps 10 ms apart: the second unit's driver delivers later (relative offset +10 ms
// and, below, -10 ms), with 0.2 ms rms of USB jitter on both.
const Clocks k200plus10ms{1000.0, Vec3(200, 200, 0), Vec3::Zero(), Vec3(0, 0.010, 0),
                          Vec3(0.0002, 0.0002, 0)};
const Clocks k200minus10ms{1000.0, Vec3(200, 200, 0), Vec3::Zero(), Vec3(0.010, 0, 0),
                           Vec3(0.0002, 0.0002, 0)};

}  // namespace

TEST_CASE("mixed rates: healthy units at their own rates raise nothing", "[mixed_rates]") {
  struct Case {
    const char* name;
    Clocks clocks;
  } cases[] = {{"200 Hz + 250 Hz", k200and250},
               {"200 Hz + 1 kHz", k200and1000},
               {"200 Hz, stamps +10 ms", k200plus10ms},
               {"200 Hz, stamps -10 ms", k200minus10ms}};
  for (std::uint64_t seed : {4101u, 4102u}) {
    // The same flight with both units at 200 Hz, in phase, exact stamps.
    const Outcome one = fly(seed, Clocks{1000.0, Vec3(200, 200, 0), Vec3::Zero(), Vec3::Zero()});
    report("200 Hz, one clock", one);
    for (const Case& c : cases) {
      INFO(c.name << ", seed " << seed);
      const Outcome o = fly(seed, c.clocks);
      report(c.name, o);
      CHECK(o.link_events == 0);
      CHECK(o.alerts == 0);
      CHECK(o.first_faulty == 0);
      CHECK(o.no_output == 0);
      CHECK(o.max_error < one.max_error + 0.01);
    }
  }
}

TEST_CASE("mixed rates: a 1 kHz unit beside a 200 Hz one in aggressive flight raises nothing",
          "[mixed_rates]") {
  // The sets of the 1 kHz unit alone and of both alternate; a body rate taken over the
  // present gyros stepped between them by half the units' scale-factor difference, and its
  // ω̇ in the lever-arm terms alerted the accelerometer automaton at 0.6 m/s² (14 of 90
  // fault-free flight·modes of ftimu-bench-fdir --rates 200,1000,200 before the terms
  // held between the instants of both).
  for (std::uint64_t seed : {101000u, 101004u, 101025u}) {
    INFO("seed " << seed);
    const Airframe frame = benchmark_airframe(seed);
    const Outcome o = fly(seed, k200and1000, "", -1.0, 8.0, frame);
    report("200 Hz + 1 kHz, aggressive", o);
    CHECK(o.link_events == 0);
    CHECK(o.alerts == 0);
    CHECK(o.first_faulty == 0);
  }
}

TEST_CASE("mixed rates: a unit stamped 10 ms late in aggressive flight raises nothing",
          "[mixed_rates]") {
  // The airframe's vibration is common to boards mounted together; read 10 ms apart the
  // two units differed by what 10 ms of it makes, and its aliases near 0 Hz alerted the
  // accelerometer automaton and isolated a healthy unit (ftimu-bench-fdir --offsets
  // 0,0.01,0: 21 false alarms in 900 fault-free flight·modes; these two seeds are two of
  // them). The lag is learned from the gyros and each unit compared at its own sample of
  // the common instant (clock_lag.hpp, reading_history.hpp).
  Config without;
  without.fdir.clock_lag.time_constant = 0.0;
  for (std::uint64_t seed : {101025u, 101040u}) {
    INFO("seed " << seed);
    const Airframe frame = benchmark_airframe(seed);
    const Outcome o = fly(seed, k200plus10ms, "", -1.0, 8.0, frame);
    report("200 Hz, +10 ms, aggressive", o);
    CHECK(o.alerts == 0);
    CHECK(o.first_faulty == 0);
    CHECK(o.lag[1] - o.lag[0] == Approx(0.010).margin(0.001));
    const Outcome before = fly(seed, k200plus10ms, "", -1.0, 8.0, frame, without);
    report("the same, lag not removed", before);
    CHECK(before.alerts > 0);
  }
}

TEST_CASE("mixed rates: a gyro bias on one unit is isolated on it", "[mixed_rates]") {
  // The case: a 1.74 rad/s gyro bias followed to a 3.1 rad error at 200 + 250 Hz.
  struct Case {
    const char* name;
    Clocks clocks;
  } cases[] = {{"200 Hz + 250 Hz", k200and250},
               {"200 Hz + 1 kHz", k200and1000},
               {"200 Hz, stamps +10 ms", k200plus10ms}};
  for (const Case& c : cases) {
    for (const char* fault : {"imu=2,sensor=gyro,axis=x,type=bias,t=15,value=1.74",
                              "imu=1,sensor=gyro,axis=z,type=bias,t=15,value=1.74",
                              "imu=2,sensor=accel,axis=y,type=bias,t=15,value=0.2"}) {
      INFO(c.name << ": " << fault);
      const Outcome o = fly(4103, c.clocks, fault);
      report(fault, o);
      const std::uint8_t faulty = fault[4] == '1' ? 1 : 2;
      CHECK(o.link_events == 0);
      CHECK(o.first_faulty == faulty);
      CHECK(o.t_declared >= 15.0);
      CHECK(o.t_declared <= 15.5);
      CHECK(o.max_error < 0.1);
    }
  }
}
