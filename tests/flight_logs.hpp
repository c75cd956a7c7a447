// A short simulated flight written as IMU logs (one per IMU) for the replay tests,
// in process (test_replay_modes.cpp) and through the executable (test_replay_tool.cpp).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "ftimu/io/formats/csv.hpp"
#include "ftimu/sim/flight.hpp"
#include "temp_dir.hpp"

namespace ftimu::test {

// imu1.csv … imuN.csv in `dir`: a hover of `duration` s (seed 77) with `faults`, the
// units on `clock` (sim ClockParams; the flight steps at `rate`).
inline std::vector<std::string> write_flight(const TempDir& dir, int imus,
                                             const std::vector<sim::FaultSpec>& faults,
                                             double duration = 8.0, double rate = 200.0,
                                             const sim::ClockParams& clock = {}) {
  sim::Scenario s;
  s.seed = 77;
  s.imus = imus;
  s.duration = duration;
  s.rate = rate;
  s.clock = clock;
  s.profile.kind = sim::ProfileKind::hover;
  s.faults = faults;
  sim::Flight flight(s);
  std::vector<std::unique_ptr<io::ImuLogWriter>> w;
  std::vector<std::string> paths;
  for (int i = 0; i < imus; ++i) {
    paths.push_back(dir.file("imu" + std::to_string(i + 1) + ".csv"));
    w.push_back(std::make_unique<io::ImuLogWriter>(paths.back()));
  }
  sim::FlightStep step;
  while (flight.next(step))
    for (int i = 0; i < imus; ++i)
      if (step.imu[static_cast<std::size_t>(i)])
        w[static_cast<std::size_t>(i)]->write(*step.imu[static_cast<std::size_t>(i)]);
  for (auto& x : w) x->commit();
  return paths;
}

}  // namespace ftimu::test
