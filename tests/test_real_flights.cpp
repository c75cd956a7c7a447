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
