// ftimu-bench-replay: sample pairs per second through the whole duplex
// pipeline on one thread — both attitude UKFs, the pairer, the automata and
// the voter — the core the daemon's threads and ftimu-replay both run. Two
// figures, measured alternately in one run:
//   core    the pipeline over samples in memory (what the CPU can sustain)
//   replay  `ftimu-replay --mode duplex` end to end (run_replay: CSV parsing,
//           the pipeline, CSV formatting, atomic output files)
// and, with --batch N, `ftimu-replay --flights` over N flights (run_batch): one job
// held to one CPU, one job free, and a job per hardware thread, alternated.
// A program, not a test:
//   ftimu-bench-replay [--seconds S] [--repeats N] [--dir DIR] [--batch N [--batch-seconds S]]
#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "ftimu/core/config/config.hpp"
#include "ftimu/core/fdir/imu_filter_set.hpp"
#include "ftimu/core/fdir/voter.hpp"
#include "ftimu/io/common/cli.hpp"
#include "ftimu/io/formats/csv.hpp"
#include "ftimu/io/replay/batch_replay.hpp"
#include "ftimu/io/replay/replay.hpp"
#include "ftimu/sim/flight.hpp"

namespace {

constexpr const char* kUsage =
    "usage: ftimu-bench-replay [--seconds S] [--repeats N] [--dir DIR]\n"
    "  --seconds S  simulated flight length (default 120 s at 200 Hz)\n"
    "  --repeats N  measurements of each figure, alternated (default 9; the median is printed)\n"
    "  --dir DIR    where the two IMU logs and the output are written (default /tmp)\n"
    "  --batch N    also N flights (.csv.gz, seeds 7..) through the batch replay\n"
    "  --batch-seconds S  each of those flights' length (default 30 s)\n";

using Clock = std::chrono::steady_clock;

struct Pair {
  ftimu::ImuSample s[2];
};

// The paper's flight (two IMUs, rotor vibration, MEMS errors), fault-free.
std::vector<Pair> make_flight(double seconds, std::uint64_t seed = 7) {
  ftimu::sim::Scenario scenario;
  scenario.imus = 2;
  scenario.seed = seed;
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

// The batch replay's pairs per second, its threads (and the replays' read-ahead
// threads, which inherit the mask) held to CPU 0 when `one_cpu`.
double batch_pairs_per_second(ftimu::io::BatchOptions o, int jobs, bool one_cpu,
                              std::size_t pairs) {
  cpu_set_t all, one;
  sched_getaffinity(0, sizeof all, &all);
  CPU_ZERO(&one);
  CPU_SET(0, &one);
  if (one_cpu) sched_setaffinity(0, sizeof one, &one);
  o.jobs = jobs;
  const auto t0 = Clock::now();
  const std::vector<ftimu::io::BatchResult> r = ftimu::io::run_batch(o);
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  if (one_cpu) sched_setaffinity(0, sizeof all, &all);
  std::size_t rows = 0;
  for (const auto& x : r) {
    if (!x.error.empty()) std::fprintf(stderr, "warning: %s\n", x.error.c_str());
    rows += x.summary.rows_in;
  }
  if (rows != 2 * pairs) std::fprintf(stderr, "warning: the batch read %zu rows\n", rows);
  return static_cast<double>(pairs) / s;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// One simulated flight as `dir`/imu1.csv.gz and imu2.csv.gz; its sample pairs.
std::size_t write_flight_folder(const std::filesystem::path& dir, double seconds,
                                std::uint64_t seed) {
  const std::vector<Pair> flight = make_flight(seconds, seed);
  std::filesystem::create_directories(dir);
  for (int i = 0; i < 2; ++i) {
    ftimu::io::ImuLogWriter w((dir / ("imu" + std::to_string(i + 1) + ".csv.gz")).string());
    for (const Pair& p : flight) w.write(p.s[i]);
    w.commit();
  }
  return flight.size();
}

// N flights written as a folder of flight folders, replayed by run_batch at 1 job on
// one CPU, 1 job and a job per hardware thread, alternated.
void print_batch(std::size_t flights, double seconds, long long repeats, const std::string& stem,
                 const ftimu::Config& config) {
  namespace fs = std::filesystem;
  const fs::path root = stem + "-batch";
  std::size_t pairs = 0;
  for (std::size_t k = 0; k < flights; ++k)
    pairs += write_flight_folder(root / ("flight_" + std::to_string(1000 + k)), seconds, 7 + k);
  ftimu::io::BatchOptions o;
  o.config = config;
  o.flights = ftimu::io::find_batch_flights({root.string()}, {});
  o.out_dir = (root / "out").string();
  const int all = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::vector<double> one_cpu, one_job, every;
  for (long long r = 0; r < repeats; ++r) {
    one_cpu.push_back(batch_pairs_per_second(o, 1, true, pairs));
    one_job.push_back(batch_pairs_per_second(o, 1, false, pairs));
    every.push_back(batch_pairs_per_second(o, all, false, pairs));
  }
  fs::remove_all(root);
  const double a = median(one_cpu), b = median(one_job), c = median(every);
  std::printf("batch: %zu flights of %.0f s (.csv.gz), %zu sample pairs, %lld repeats, medians\n",
              flights, seconds, pairs, repeats);
  std::printf("1 job, 1 CPU  %10.0f pairs/s\n", a);
  std::printf("1 job         %10.0f pairs/s\n", b);
  std::printf("%d jobs        %10.0f pairs/s  (%.2fx 1 job on 1 CPU, %.2fx 1 job)\n", all, c, c / a,
              c / b);
}

int run(ftimu::cli::Args& args) {
  double seconds = 120.0;
  long long repeats = 9;
  std::string dir = "/tmp";
  long long batch = 0;
  double batch_seconds = 30.0;
  while (args.next()) {
    if (args.is("--seconds"))
      seconds = args.number(1.0, 36000.0);
    else if (args.is("--repeats"))
      repeats = args.integer(1, 1001);
    else if (args.is("--dir"))
      dir = args.value();
    else if (args.is("--batch"))
      batch = args.integer(1, 100000);
    else if (args.is("--batch-seconds"))
      batch_seconds = args.number(1.0, 3600.0);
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
  if (batch > 0) print_batch(static_cast<std::size_t>(batch), batch_seconds, repeats, stem, config);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return ftimu::cli::run_tool("ftimu-bench-replay", kUsage, argc, argv, run);
}
