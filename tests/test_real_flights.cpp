// The fault monitor on real multi-IMU flights (four Xsens DOTs on a DJI Phantom 4,
// Hurwitz and Klein, arXiv:2310.13452, CC BY 4.0; tests/data/README.md), through the
// same core as ftimu-replay (io::run_recorded_set): healthy units that vibrate, sit
// at different points of the airframe and differ far more than simulated ones must
// not be isolated, and a unit whose axis freezes or reads zero must be.
// The whole dataset is run by ftimu-bench-flights (docs/FDIR.md, "Real flights").
#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "ftimu/io/replay/evaluation.hpp"
#include "ftimu/io/replay/recorded_flight.hpp"

using namespace ftimu;

namespace {

io::RecordedFlight flight(const std::string& name) {
  return io::load_recorded_flight(io::default_data_dir() + "/ansfl-mimu/" + name, name);
}

// A gyro bias of `value` rad/s on `axis` of member `imu` (1-based) from t_start on.
sim::FaultSpec gyro_bias(int imu, sim::FaultAxis axis, double value, double t_start) {
  sim::FaultSpec spec;
  spec.imu = imu;
  spec.sensor = Sensor::kGyro;
  spec.type = sim::FaultType::bias;
  spec.axis = axis;
  spec.value = value;
  spec.t_start = t_start;
  return spec;
}

}  // namespace

TEST_CASE("real flight: no healthy DOT of a periodic flight is isolated, in any pair or triple",
          "[fdir][data][real]") {
  const io::RecordedFlight f = flight("horizontal/path_1");
  REQUIRE(f.imus.size() == 4);
  const Config config;  // the shipped defaults (config/ftimu.yaml holds the same)
  for (int size : {2, 3}) {
    for (const auto& members : io::imu_sets(4, size)) {
      io::SetRun run;
      run.members = members;
      const io::SetOutcome o = io::run_recorded_set(f, run, config);
      INFO("set of " << size << " from IMU " << members.front() + 1);
      CHECK(o.false_faults == 0);
      CHECK(o.undecidable == 0);
      CHECK(o.no_output == 0);
      CHECK(o.samples > 2000);
    }
  }
}

TEST_CASE("real flight: a frozen gyro axis or a zeroed accelerometer axis is isolated at once",
          "[fdir][data][real]") {
  const Config config;
  for (const char* name : {"horizontal/path_1", "straight-1111"}) {
    const io::RecordedFlight f = flight(name);
    const double t_fault = 0.5 * (f.t0 + f.t1);
    for (sim::FaultType type : {sim::FaultType::frozen, sim::FaultType::zero}) {
      for (int faulty = 1; faulty <= 2; ++faulty) {
        io::SetRun run;
        run.members = {0, 1};
        sim::FaultSpec spec;
        spec.imu = faulty;
        spec.sensor = type == sim::FaultType::frozen ? Sensor::kGyro : Sensor::kAccel;
        spec.type = type;
        spec.axis = sim::FaultAxis::y;
        spec.t_start = t_fault;
        run.faults = {spec};
        run.t_fault = t_fault;
        const io::SetOutcome o = io::run_recorded_set(f, run, config);
        INFO(name << ": " << sim::to_string(type) << " on IMU " << faulty);
        CHECK(o.t_isolated >= 0.0);
        CHECK(o.t_isolated <= 0.2);
        // Isolated first and alone: no healthy IMU declared before or with it.
        CHECK((o.t_wrong < 0.0 || o.t_wrong > o.t_isolated));
      }
    }
  }
}

TEST_CASE("real flight without magnetometers: a gyro bias never gets the healthy DOT isolated",
          "[fdir][data][real]") {
  // path_1's DOTs carry no magnetometer, and the Phantom slaloms banked ±25°, its
  // accelerometers reading along the thrust axis. Judged on the accelerometer residual,
  // a filter that a biased gyro drifted towards level looked better than the healthy
  // one (velocity_witness.hpp). With a 0.5 rad/s bias on one DOT's copy, 1d0386f
  // isolated the healthy DOT in 17 of these 72 runs and the faulty one in 44; 15 of the
  // 36 triples had it out of the output within 0.2 s, 24 isolated it.
  const io::RecordedFlight f = flight("horizontal/path_1");
  const Config config;
  const double t_fault = 0.5 * (f.t0 + f.t1);
  int runs = 0, wrong = 0, isolated = 0, triples_out_at_once = 0, triples_isolated = 0,
      triple_runs = 0;
  for (int size : {2, 3}) {
    for (const auto& members : io::imu_sets(4, size)) {
      for (int faulty = 1; faulty <= size; ++faulty) {
        for (sim::FaultAxis axis : {sim::FaultAxis::x, sim::FaultAxis::y, sim::FaultAxis::z}) {
          io::SetRun run;
          run.members = members;
          run.faults = {gyro_bias(faulty, axis, 0.5, t_fault)};
          run.t_fault = t_fault;
          // A triple leaves the outvoted gyro out of the output at once, before any
          // verdict (the velocity witness takes seconds).
          double t_out = -1.0;
          const ImuSet faulty_imu = ImuSet::of(faulty - 1);
          run.observe = [&](const AlignedFrames&, const VotedAttitude& v,
                            const FaultTolerantVoter&) {
            const double t = ns_to_seconds(v.t_ns) - t_fault;
            if (t >= 0.0 && t_out < 0.0 && !((v.suspected | v.faulty) & faulty_imu).empty())
              t_out = t;
          };
          const io::SetOutcome o = io::run_recorded_set(f, run, config);
          ++runs;
          wrong += o.wrong;
          isolated += o.t_isolated >= 0.0;
          if (size == 3) {
            ++triple_runs;
            triples_out_at_once += t_out >= 0.0 && t_out <= 0.2;
            triples_isolated += o.t_isolated >= 0.0;
          }
        }
      }
    }
  }
  INFO(runs << " runs: healthy isolated in " << wrong << ", faulty isolated in " << isolated
            << "; of " << triple_runs << " triples, out of the output within 0.2 s in "
            << triples_out_at_once << ", isolated in " << triples_isolated);
  CHECK(wrong == 0);
  CHECK(triples_out_at_once == triple_runs);
  CHECK(triples_isolated == triple_runs);
  CHECK(isolated >= runs * 3 / 4);
}

TEST_CASE(
    "real flight without magnetometers: two gyros failing alike never outvote the healthy third",
    "[fdir][data][real]") {
  // The same 0.5 rad/s bias on two DOTs of a triple at the same instant: at the onset
  // their vote looks like one faulty unit, the healthy third; the verdict waits for the
  // velocity witness, which shows the two drift (voter_output.cpp, update_outvoted_gyros).
  // 1d0386f isolated the healthy third in 30 of these 36 runs; a vote that convicted at
  // once, as for a single fault, in 40 of 72 (these, and the same at 0.1 rad/s).
  const io::RecordedFlight f = flight("horizontal/path_1");
  const Config config;
  const double t_fault = 0.5 * (f.t0 + f.t1);
  int runs = 0, wrong = 0, isolated = 0;
  for (const auto& members : io::imu_sets(4, 3)) {
    for (int healthy = 1; healthy <= 3; ++healthy) {
      for (sim::FaultAxis axis : {sim::FaultAxis::x, sim::FaultAxis::y, sim::FaultAxis::z}) {
        io::SetRun run;
        run.members = members;
        for (int k = 1; k <= 3; ++k)
          if (k != healthy) run.faults.push_back(gyro_bias(k, axis, 0.5, t_fault));
        run.t_fault = t_fault;
        const io::SetOutcome o = io::run_recorded_set(f, run, config);
        ++runs;
        wrong += o.wrong;
        isolated += o.t_isolated >= 0.0;
      }
    }
  }
  INFO(runs << " runs: the healthy third isolated in " << wrong << ", a faulty one in "
            << isolated);
  CHECK(wrong == 0);
  CHECK(isolated >= runs * 3 / 4);
}

TEST_CASE("real flight: magnetometers whose hard iron differs are compared in one unit",
          "[fdir][data][real]") {
  // straight-1111's DOTs 1 and 2 read field norms of 1.25 and 0.78 while a pitch
  // manoeuvre at 36 s changes their raw readings alike: over their own norms the
  // changes part by 0.3 |M_E| and, before the learned scales (fdir.mag_scale), the
  // magnetometer automaton isolated a healthy unit of pairs 1-2 and 2-4.
  const io::RecordedFlight f = flight("straight-1111");
  Config off;
  off.fdir.mag_scale.time_constant = 0.0;
  int faults_off = 0;
  for (const std::vector<int>& members : {std::vector<int>{0, 1}, std::vector<int>{1, 3}}) {
    io::SetRun run;
    run.members = members;
    INFO("IMUs " << members[0] + 1 << " and " << members[1] + 1);
    CHECK(io::run_recorded_set(f, run, Config{}).false_faults == 0);
    faults_off += io::run_recorded_set(f, run, off).false_faults;
  }
  CHECK(faults_off >= 1);
}

TEST_CASE("real flight: a biased accelerometer never gets a healthy one of its triple isolated",
          "[fdir][data][real]") {
  // In a bank every unit's accelerometer residual changes alike (the gravity model fails
  // on a multirotor), here by up to −10 m/s². A 2 m/s² bias of the opposite sign made
  // the faulty unit's change the smallest: before the two rules of vouched() (the one
  // outvoted vouches against the two that agree only while its own residual is within
  // δ_A3; a unit that agrees with an explained one is cleared), the two healthy DOTs
  // of path_1's triple 123 were isolated on its word (bias on DOT 1's y axis), and on
  // all 13 ANSFL flights 51 of 468 triple runs declared a healthy unit (1 after).
  const Config config;
  int runs = 0, wrong = 0, isolated = 0;
  for (const char* name : {"horizontal/path_1", "straight-1111"}) {
    const io::RecordedFlight f = flight(name);
    const double t_fault = 0.5 * (f.t0 + f.t1);
    for (const auto& members : io::imu_sets(static_cast<int>(f.imus.size()), 3))
      for (int faulty = 1; faulty <= 3; ++faulty)
        for (sim::FaultAxis axis : {sim::FaultAxis::x, sim::FaultAxis::y, sim::FaultAxis::z}) {
          io::SetRun run;
          run.members = members;
          sim::FaultSpec spec;
          spec.imu = faulty;
          spec.sensor = Sensor::kAccel;
          spec.type = sim::FaultType::bias;
          spec.axis = axis;
          spec.value = 2.0 / kStandardGravity;  // in g (CONVENTIONS.md)
          spec.t_start = t_fault;
          run.faults = {spec};
          run.t_fault = t_fault;
          const io::SetOutcome o = io::run_recorded_set(f, run, config);
          ++runs;
          wrong += o.wrong;
          isolated += o.t_isolated >= 0.0;
        }
  }
  INFO(runs << " triple runs: a healthy unit declared in " << wrong
            << ", the biased one isolated in " << isolated);
  CHECK(runs == 24 * 3);
  CHECK(wrong == 0);
  CHECK(isolated >= runs / 2);
}
