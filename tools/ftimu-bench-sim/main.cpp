// ftimu-bench-sim: how long the simulator takes to generate a flight (library only,
// no file output): median wall time of several runs.
//   ftimu-bench-sim [--runs N] [--duration S] [--imus N] [--rate HZ] [--profile NAME]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "ftimu/sim/flight.hpp"

int main(int argc, char** argv) {
  ftimu::sim::Scenario s;
  s.imus = 3;
  s.duration = 40.0;
  s.profile.kind = ftimu::sim::ProfileKind::paper;
  int runs = 9;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i], v = argv[i + 1];
    if (a == "--runs")
      runs = std::max(1, std::atoi(v.c_str()));
    else if (a == "--duration")
      s.duration = std::atof(v.c_str());
    else if (a == "--imus")
      s.imus = std::atoi(v.c_str());
    else if (a == "--rate")
      s.rate = std::atof(v.c_str());
    else if (a == "--profile" && ftimu::sim::profile_kind_from_string(v))
      s.profile.kind = *ftimu::sim::profile_kind_from_string(v);
    else {
      std::fprintf(stderr, "ftimu-bench-sim: bad option %s\n", a.c_str());
      return 2;
    }
  }
  // A realistic load: one bias and one noise fault as in a benchmark scenario.
  s.faults.push_back(ftimu::sim::parse_fault("imu=2,sensor=gyro,axis=x,type=bias,t=10,value=1.74"));
  s.faults.push_back(ftimu::sim::parse_fault("imu=1,sensor=accel,axis=z,type=noise,t=5,value=2"));
  std::vector<double> ms;
  double checksum = 0.0;  // keeps the optimiser from dropping the work
  std::int64_t samples = 0;
  for (int r = 0; r < runs; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    ftimu::sim::Flight flight(s);  // construction included: it is part of generating
    ftimu::sim::FlightStep step;
    samples = 0;
    while (flight.next(step)) {
      for (const auto& x : step.imu) {
        if (x) checksum += x->accel.z() + x->gyro.x();
      }
      ++samples;
    }
    const auto t1 = std::chrono::steady_clock::now();
    ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
  }
  std::sort(ms.begin(), ms.end());
  std::printf(
      "ftimu-bench-sim: profile %s, %d IMUs, %.0f Hz, %.1f s (%lld steps): "
      "median %.2f ms over %d runs (min %.2f, max %.2f) [checksum %.3g]\n",
      ftimu::sim::to_string(s.profile.kind), s.imus, s.rate, s.duration,
      static_cast<long long>(samples), ms[ms.size() / 2], runs, ms.front(), ms.back(), checksum);
  return 0;
}
