// ftimu-bench-sim: how long the simulator takes to generate a flight (library only,
// no file output): median wall time of several runs.
//   ftimu-bench-sim [--runs N] [--duration S] [--imus N] [--rate HZ] [--profile NAME]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "ftimu/io/common/cli.hpp"
#include "ftimu/sim/flight.hpp"

namespace {

constexpr const char* kUsage =
    "usage: ftimu-bench-sim [--runs N] [--duration S] [--imus N] [--rate HZ] [--profile NAME]\n"
    "  --runs N       flights generated, the median is printed (default 9)\n"
    "  --duration S   flight length (default 40 s)\n"
    "  --imus N       IMUs per flight, 1-3 (default 3)\n"
    "  --rate HZ      sample rate (default the simulator's, 200 Hz)\n"
    "  --profile NAME paper|aggressive|hover|setpoints (default paper)\n";

int run(ftimu::cli::Args& args) {
  ftimu::sim::Scenario s;
  s.imus = 3;
  s.duration = 40.0;
  s.profile.kind = ftimu::sim::ProfileKind::paper;
  int runs = 9;
  while (args.next()) {
    if (args.is("--runs")) {
      runs = static_cast<int>(args.integer(1, 100000));
    } else if (args.is("--duration")) {
      s.duration = args.number(0.1, 36000.0);
    } else if (args.is("--imus")) {
      s.imus = static_cast<int>(args.integer(1, 3));
    } else if (args.is("--rate")) {
      s.rate = args.number(1.0, 10000.0);
    } else if (args.is("--profile")) {
      const std::string v = args.value();
      const auto kind = ftimu::sim::profile_kind_from_string(v);
      if (!kind) throw ftimu::cli::UsageError("--profile: unknown profile '" + v + "'");
      s.profile.kind = *kind;
    } else {
      args.unknown();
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

}  // namespace

int main(int argc, char** argv) {
  return ftimu::cli::run_tool("ftimu-bench-sim", kUsage, argc, argv, run);
}
