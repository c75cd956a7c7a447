// ftimu-bench-spikes: what one-sample gyro spikes on one IMU do to the voted attitude
// (issue 23), with the spike guard as configured (spike_guard.hpp) and without it,
// side by side in one run. Every flight folder under --data that holds
// imu1..imuN.csv.gz (a recorded multi-IMU flight, or a folder ftimu-sim wrote) is
// replayed through the same core as ftimu-replay and ftimud, every duplex pair and
// every triplex-ukf set of its IMUs: healthy, and with spikes on the gyro of the set's
// last member (one axis, x, y, z in turn over the sets) from mid-flight on, at each
// amplitude.
//
//   ftimu-bench-spikes [--data DIR] [--config FILE] [--report FILE] [--threads N]
//                      [--rate PER_S] [--amplitudes A1,A2,...]
//
// Per amplitude, mode and guard, median and largest over the runs: the largest angle
// between the voted attitude with spikes and the same set's healthy voted attitude
// (same guard), at the sets whose output is made of the same IMUs in both (the healthy
// IMUs' filters differ from each other, heading most of all: a change of source would
// show that difference, not the spike); the same for the spiking IMU's own filter;
// spikes the guard dropped; runs in which the spiking IMU, or a healthy one, was
// isolated.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "ftimu/core/fdir/voter.hpp"
#include "ftimu/io/common/cli.hpp"
#include "ftimu/io/formats/config_loader.hpp"
#include "ftimu/io/replay/evaluation.hpp"
#include "ftimu/io/replay/flight_bench_options.hpp"
#include "ftimu/io/replay/recorded_flight.hpp"
#include "ftimu/sim/fault.hpp"

using namespace ftimu;

namespace {

constexpr const char* kUsage =
    "usage: ftimu-bench-spikes [--data DIR] [--config FILE] [--report FILE] [--threads N]\n"
    "                          [--rate PER_S] [--amplitudes A1,A2,...]\n"
    "Replays every duplex pair and triplex-ukf set of the multi-IMU flights under DIR\n"
    "(default: the data folder's ansfl-mimu/) healthy and with one-sample gyro spikes on\n"
    "one IMU (rad/s, default 0.5,1,2,5,9 at 1 per second), with the spike guard and\n"
    "without, and prints (or writes) the markdown table of docs/BENCHMARKS.md.\n";

struct Job {
  int flight = 0;
  std::vector<int> members;
  int amplitude = -1;  // index into the amplitudes, -1 healthy
  int axis = 0;
  bool guard = true;
};

// One voted set of a healthy run: what a spiked run is compared with.
struct Voted {
  std::int64_t t_ns = 0;
  Quat q;    // voted attitude
  Quat own;  // the spiking member's own filter
  bool own_valid = false;
  OutputSource source = OutputSource::kNone;
  ImuSet faulty, suspected;
};

struct Result {
  std::vector<Voted> output;      // healthy runs
  double displacement = 0.0;      // rad, spiked runs: the voted attitude, same source
  double own_displacement = 0.0;  // rad: the spiking IMU's own filter
  bool spiker_isolated = false;
  bool healthy_isolated = false;
  std::uint64_t dropped = 0;  // gyro samples the spiking IMU's guard dropped
};

std::vector<double> parse_list(const std::string& text) {
  std::vector<double> v;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    std::size_t used = 0;
    double x = 0.0;
    try {
      x = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != item.size() || !(x > 0.0) || x >= 10.0)
      throw cli::UsageError("--amplitudes: '" + item + "' is not an amplitude in (0, 10) rad/s");
    v.push_back(x);
  }
  if (v.empty()) throw cli::UsageError("--amplitudes: empty list");
  return v;
}

Result run(const io::RecordedFlight& fl, const Job& job, const Config& guarded, double rate,
           const std::vector<double>& amplitudes, const Result* healthy) {
  Config config = guarded;
  if (!job.guard) config.filter.ingress.spike_angle = 1e9;  // no change is ever beyond it
  io::SetRun r;
  r.members = job.members;
  const double t_fault = fl.t0 + 0.5 * (fl.t1 - fl.t0);
  const int spiker = static_cast<int>(job.members.size()) - 1;  // index into members
  if (job.amplitude >= 0) {
    sim::FaultSpec spec;
    spec.imu = spiker + 1;
    spec.sensor = Sensor::kGyro;
    spec.type = sim::FaultType::spikes;
    spec.axis = static_cast<sim::FaultAxis>(job.axis);
    spec.value = amplitudes[static_cast<std::size_t>(job.amplitude)];
    spec.rate = rate;
    spec.t_start = t_fault;
    r.faults.push_back(spec);
  }
  Result out;
  std::size_t next = 0;  // the healthy output's index at or after this set's time
  r.observe = [&](const AlignedFrames& set, const VotedAttitude& v, const FaultTolerantVoter&) {
    const ImuFrame* own = set.frame[static_cast<std::size_t>(spiker)];
    if (own) out.dropped += own->estimate.gyro_spike;
    if (!healthy) {
      if (v.status == OutputStatus::kNoValidOutput) return;
      Voted x{v.t_ns, v.q, Quat::Identity(), false, v.source, v.faulty, v.suspected};
      if (own && own->estimate.initialized) x.own = own->estimate.q, x.own_valid = true;
      out.output.push_back(x);
      return;
    }
    for (std::size_t m = 0; m < job.members.size(); ++m) {
      if (!v.faulty.contains(static_cast<int>(m))) continue;
      (static_cast<int>(m) == spiker ? out.spiker_isolated : out.healthy_isolated) = true;
    }
    if (v.status == OutputStatus::kNoValidOutput) return;
    const auto& h = healthy->output;
    while (next < h.size() && h[next].t_ns < v.t_ns) ++next;
    if (next == h.size() || h[next].t_ns != v.t_ns) return;
    const Voted& ref = h[next];
    if (own && ref.own_valid && own->estimate.initialized)
      out.own_displacement =
          std::max(out.own_displacement, angle_between(ref.own, own->estimate.q));
    // The output proper only where it is made of the same IMUs as the healthy run's:
    // the healthy IMUs' filters differ from each other (heading most of all), and a
    // change of source shows that difference, not the spike.
    if (v.source == ref.source && v.faulty == ref.faulty && v.suspected == ref.suspected)
      out.displacement = std::max(out.displacement, angle_between(ref.q, v.q));
  };
  io::run_recorded_set(fl, r, config);
  return out;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}
double largest(const std::vector<double>& v) {
  return *std::max_element(v.begin(), v.end());
}

std::string table(const std::vector<Job>& jobs, const std::vector<Result>& results,
                  const std::vector<double>& amplitudes, double rate, std::size_t flights) {
  std::string s;
  char line[512];
  std::snprintf(line, sizeof line,
                "%zu flights; spikes at %.3g per second on the gyro of one IMU from mid-flight; "
                "displacement = largest angle between the voted attitude and the same set's "
                "healthy one while the spiking IMU is not isolated.\n\n",
                flights, rate);
  s += line;
  s += "| amplitude [rad/s] | mode | guard | runs | output moved, median [°] | largest [°] | "
       "spiking IMU's filter moved, median [°] | largest [°] | spikes dropped | spiking IMU "
       "isolated | healthy IMU isolated |\n"
       "|---:|---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (std::size_t a = 0; a < amplitudes.size(); ++a)
    for (std::size_t size : {2u, 3u})
      for (bool guard : {false, true}) {
        std::vector<double> d, own;
        std::uint64_t dropped = 0;
        int spiker = 0, healthy = 0;
        for (std::size_t j = 0; j < jobs.size(); ++j) {
          const Job& job = jobs[j];
          if (job.amplitude != static_cast<int>(a) || job.members.size() != size ||
              job.guard != guard)
            continue;
          d.push_back(results[j].displacement * 180.0 / kPi);
          own.push_back(results[j].own_displacement * 180.0 / kPi);
          dropped += results[j].dropped;
          spiker += results[j].spiker_isolated;
          healthy += results[j].healthy_isolated;
        }
        if (d.empty()) continue;
        std::snprintf(line, sizeof line,
                      "| %.3g | %s | %s | %zu | %.3f | %.3f | %.3f | %.3f | %llu | %d | %d |\n",
                      amplitudes[a], to_string(io::set_vote_mode(size)), guard ? "on" : "off",
                      d.size(), median(d), largest(d), median(own), largest(own),
                      static_cast<unsigned long long>(dropped), spiker, healthy);
        s += line;
      }
  return s;
}

int body(cli::Args& args) {
  io::FlightBenchOptions opt;
  double rate = 1.0;
  std::vector<double> amplitudes = {0.5, 1.0, 2.0, 5.0, 9.0};
  while (args.next()) {
    if (opt.take(args)) continue;
    if (args.is("--rate"))
      rate = args.number(0.01, 20.0);
    else if (args.is("--amplitudes"))
      amplitudes = parse_list(args.value());
    else
      args.unknown();
  }
  const Config config = opt.config();
  std::vector<std::string> skipped;
  const std::vector<io::RecordedFlight> flights = io::load_recorded_flights(opt.data, skipped);
  for (const std::string& e : skipped)
    std::fprintf(stderr, "ftimu-bench-spikes: skipped %s\n", e.c_str());

  // Healthy references first (one per set and guard), then the spiked runs against them.
  std::vector<Job> refs, jobs;
  for (int f = 0; f < static_cast<int>(flights.size()); ++f) {
    const int n = static_cast<int>(flights[static_cast<std::size_t>(f)].imus.size());
    int axis = 0;
    for (int size = 2; size <= std::min(n, 3); ++size)
      for (const auto& members : io::imu_sets(n, size)) {
        for (bool guard : {false, true}) {
          refs.push_back({f, members, -1, 0, guard});
          for (int a = 0; a < static_cast<int>(amplitudes.size()); ++a)
            jobs.push_back({f, members, a, axis, guard});
        }
        axis = (axis + 1) % 3;
      }
  }
  auto run_all = [&](const std::vector<Job>& list, std::vector<Result>& results,
                     const std::vector<Result>* healthy) {
    results.assign(list.size(), {});
    io::run_jobs(opt.threads, list.size(), [&](std::size_t j) {
      const Job& job = list[j];
      const Result* ref = nullptr;
      if (healthy)
        for (std::size_t r = 0; r < refs.size(); ++r)
          if (refs[r].flight == job.flight && refs[r].members == job.members &&
              refs[r].guard == job.guard)
            ref = &(*healthy)[r];
      results[j] =
          run(flights[static_cast<std::size_t>(job.flight)], job, config, rate, amplitudes, ref);
    });
  };
  std::vector<Result> healthy, spiked;
  run_all(refs, healthy, nullptr);
  run_all(jobs, spiked, &healthy);
  const std::string text = table(jobs, spiked, amplitudes, rate, flights.size());
  opt.write_report(text, "ftimu-bench-spikes",
                   std::to_string(refs.size() + jobs.size()) + " runs of " +
                       std::to_string(flights.size()) + " flights");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return cli::run_tool("ftimu-bench-spikes", kUsage, argc, argv, body);
}
