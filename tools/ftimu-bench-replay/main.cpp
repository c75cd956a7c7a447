// ftimu-bench-replay: sample pairs per second through the whole duplex
// pipeline on one thread — both attitude UKFs, the pairer, the automata and
// the voter — the core the daemon's threads and ftimu-replay both run. Two
// figures, measured alternately in one run:
//   core    the pipeline over samples in memory (what the CPU can sustain)
//   replay  `ftimu-replay --mode duplex` end to end (run_replay: CSV parsing,
//           the pipeline, CSV formatting, atomic output files)
// A program, not a test:
//   ftimu-bench-replay [--seconds S] [--repeats N] [--dir DIR]
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "ftimu/core/config/config.hpp"
#include "ftimu/core/fdir/imu_filter_set.hpp"
#include "ftimu/core/fdir/voter.hpp"
#include "ftimu/io/common/cli.hpp"
#include "ftimu/io/formats/csv.hpp"
#include "ftimu/io/replay/replay.hpp"
#include "ftimu/sim/flight.hpp"

namespace {

constexpr const char* kUsage =
    "usage: ftimu-bench-replay [--seconds S] [--repeats N] [--dir DIR]\n"
    "  --seconds S  simulated flight length (default 120 s at 200 Hz)\n"
    "  --repeats N  measurements of each figure, alternated (default 9; the median is printed)\n"
    "  --dir DIR    where the two IMU logs and the output are written (default /tmp)\n";

using Clock = std::chrono::steady_clock;

struct Pair {
  ftimu::ImuSample s[2];
};

// The paper's flight (two IMUs, rotor vibration, MEMS errors), fault-free.
std::vector<Pair> make_flight(double seconds) {
  ftimu::sim::Scenario scenario;
  scenario.imus = 2;
  scenario.seed = 7;
  scenario.duration = seconds;
  ftimu::sim::Flight flight(scenario);
  std::vector<Pair> out;
  ftimu::sim::FlightStep step;
  while (flight.next(step))
    if (step.imu[0] && step.imu[1]) out.push_back({{*step.imu[0], *step.imu[1]}});
  return out;
}

// The core loop of ftimu-replay's duplex mode, without the files.
double core_pairs_per_second(const std::vector<Pair>& flight, const ftimu::Config& config,
                             double& sink) {
  using namespace ftimu;
  ImuFilterSet filters(2, config.filter, config.fdir.reconfiguration);
  // The flight's own period: the simulator's default rate, as make_flight uses it.
  FramePairer pairer(2, config.pairing, 1.0 / ftimu::sim::Scenario{}.rate);
  FaultTolerantVoter voter(2, VoteMode::kDuplex, config.fdir);
  ImuFrame frame[2];
  std::size_t voted = 0;
  const auto t0 = Clock::now();
  for (const Pair& p : flight) {
    for (int i = 0; i < 2; ++i) {
      if (filters.step(i, p.s[i], frame[i], &voter.output())) pairer.push(frame[i]);
    }
    AlignedFrames set;
    while (pairer.pop(std::max(p.s[0].t_ns, p.s[1].t_ns), set)) {
      sink += voter.step(set).q.w();
      ++voted;
    }
  }
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  if (voted + 2 < flight.size()) std::fprintf(stderr, "warning: only %zu sets voted\n", voted);
  return static_cast<double>(flight.size()) / s;
}

double replay_pairs_per_second(const ftimu::io::ReplayOptions& o, std::size_t pairs) {
  const auto t0 = Clock::now();
  const ftimu::io::ReplaySummary r = ftimu::io::run_replay(o);
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  if (r.rows_in != 2 * pairs) std::fprintf(stderr, "warning: replay read %zu rows\n", r.rows_in);
  return static_cast<double>(pairs) / s;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

int run(ftimu::cli::Args& args) {
  double seconds = 120.0;
  long long repeats = 9;
  std::string dir = "/tmp";
  while (args.next()) {
    if (args.is("--seconds"))
      seconds = args.number(1.0, 36000.0);
    else if (args.is("--repeats"))
      repeats = args.integer(1, 1001);
    else if (args.is("--dir"))
      dir = args.value();
    else
      args.unknown();
  }
  const std::vector<Pair> flight = make_flight(seconds);
  const ftimu::Config config;
  ftimu::io::ReplayOptions o;
  o.config = config;
  o.mode = ftimu::VoteMode::kDuplex;
  const std::string stem = dir + "/ftimu-bench-replay-" + std::to_string(::getpid());
  for (int i = 0; i < 2; ++i) {
    o.imu_paths.push_back(stem + "-imu" + std::to_string(i + 1) + ".csv");
    ftimu::io::ImuLogWriter w(o.imu_paths.back());
    for (const Pair& p : flight) w.write(p.s[i]);
    w.commit();
  }
  o.out_path = stem + "-voted.csv";

  double sink = 0.0;
  std::vector<double> core, replay;
  for (long long r = 0; r < repeats; ++r) {  // alternated: the same machine state for both
    core.push_back(core_pairs_per_second(flight, config, sink));
    replay.push_back(replay_pairs_per_second(o, flight.size()));
  }
  for (const std::string& p : {o.imu_paths[0], o.imu_paths[1], o.out_path})
    std::filesystem::remove(p);
  const double c = median(core), rp = median(replay);
  std::printf("flight: %zu sample pairs (%.0f s at 200 Hz), %lld repeats, medians\n", flight.size(),
              seconds, repeats);
  std::printf("core    %10.0f pairs/s  (%6.2f us per pair, %5.0fx real time at 200 Hz)\n", c,
              1e6 / c, c / 200.0);
  std::printf("replay  %10.0f pairs/s  (%6.2f us per pair, %5.0fx real time at 200 Hz)\n", rp,
              1e6 / rp, rp / 200.0);
  std::printf("ratio replay/core %.2f   (checksum %.3f)\n", rp / c, sink);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return ftimu::cli::run_tool("ftimu-bench-replay", kUsage, argc, argv, run);
}
