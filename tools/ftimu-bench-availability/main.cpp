// ftimu-bench-availability: how much of the time a duplex pair has a valid output, and
// how good it is, when two single-sensor faults hit different IMUs (issue 19), with the
// sensor-level reconfiguration (fdir.reconfiguration, sensor_feed.hpp) on and off, side
// by side in one run.
//
//   ftimu-bench-availability [--flights N] [--seed S] [--data DIR] [--config FILE]
//                            [--report FILE] [--threads N]
//
// Every ordered pair of sensors (accelerometer, gyro, magnetometer): the first on IMU 1
// at 35 % of the flight, the second on IMU 2 at 60 %, each a bias of the paper's
// magnitude (0.2 g, 1.74 rad/s, 0.2 |M_E|, axis x).
// - Simulated flights (the paper, aggressive and hover profiles in turn, seeds S..):
//   the error is the voted attitude's angle to the truth, beside the same flight's
//   fault-free run.
// - Recorded flights (every pair of IMUs of every flight under DIR, default the data
//   folder's ansfl-mimu/; the faults injected into the IMUs' copies): the error is the
//   angle to the same pair's fault-free voted attitude, which is what the faults cost.
// Per class and setting: the share of the sets after the first fault with a valid
// output; the median over runs of the RMS error over those valid sets, and its ratio to
// the fault-free run's RMS over the same span (simulated flights); the largest error;
// the share of the sets whose heading runs on the gyros alone.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "ftimu/core/fdir/voter.hpp"
#include "ftimu/io/common/cli.hpp"
#include "ftimu/io/formats/config_loader.hpp"
#include "ftimu/io/replay/flight_bench_options.hpp"
#include "ftimu/io/replay/recorded_flight.hpp"
#include "ftimu/io/replay/simulated_set.hpp"
#include "ftimu/sim/flight.hpp"

using namespace ftimu;

namespace {

constexpr const char* kUsage =
    "usage: ftimu-bench-availability [--flights N] [--seed S] [--data DIR] [--config FILE]\n"
    "                                [--report FILE] [--threads N]\n"
    "Two single-sensor faults on different IMUs of a duplex pair (every ordered pair of\n"
    "sensors), on N simulated flights (default 10, seeds from S = 4000) and on every pair\n"
    "of IMUs of the recorded flights under DIR (default: the data folder's ansfl-mimu/),\n"
    "with fdir.reconfiguration on and off; prints (or writes) the markdown tables of\n"
    "docs/BENCHMARKS.md.\n";

constexpr Sensor kSensors[3] = {Sensor::kAccel, Sensor::kGyro, Sensor::kMag};
constexpr double kFirst = 0.35, kSecond = 0.60;  // fault times, share of the flight

struct FaultClass {
  Sensor first, second;  // on IMU 1, then on IMU 2
};

std::vector<FaultClass> fault_classes() {
  std::vector<FaultClass> v;
  for (Sensor a : kSensors)
    for (Sensor b : kSensors) v.push_back({a, b});
  return v;
}

sim::FaultSpec bias(Sensor s, int imu, double t) {
  sim::FaultSpec f;
  f.imu = imu;
  f.sensor = s;
  f.axis = sim::FaultAxis::x;
  f.type = sim::FaultType::bias;
  f.t_start = t;
  f.value = s == Sensor::kGyro ? 1.74 : 0.2;  // rad/s; g and |M_E| (bench-fdir's bias rows)
  return f;
}

// What one run measured over the sets from the first fault on.
struct Tally {
  long sets = 0, valid = 0, unaided = 0;
  double err_sq = 0.0, err_max = 0.0;  // rad, over the valid sets
  double rms() const { return valid ? std::sqrt(err_sq / static_cast<double>(valid)) : NAN; }
  void add(const VotedAttitude& v, double err) {
    ++sets;
    if (v.status == OutputStatus::kNoValidOutput) return;
    ++valid;
    unaided += !v.heading_aided;
    err_sq += err * err;
    err_max = std::max(err_max, err);
  }
};

// One simulated duplex flight; `c` null: fault-free.
Tally fly_sim(std::uint64_t seed, const FaultClass* c, const Config& config) {
  sim::Scenario s;
  s.seed = seed;
  s.imus = 2;
  s.profile.kind = static_cast<sim::ProfileKind>(seed % 3);  // paper, aggressive, hover
  s = sim::resolve(s);
  const double t1 = kFirst * s.duration, t2 = kSecond * s.duration;
  if (c) s.faults = {bias(c->first, 1, t1), bias(c->second, 2, t2)};
  Tally t;
  io::SimulatedRun run;
  run.observe = [&](const AlignedFrames&, const VotedAttitude& v, const FaultTolerantVoter&,
                    const sim::TruthState& truth) {
    if (ns_to_seconds(v.t_ns) >= t1) t.add(v, angle_between(v.q, truth.q));
  };
  io::run_simulated_set(s, config, run);
  return t;
}

// One pair of a recorded flight; `reference`: the fault-free run's voted attitudes
// (filled when `c` is null).
struct Voted {
  std::int64_t t_ns;
  Quat q;
};
Tally fly_recorded(const io::RecordedFlight& fl, const std::vector<int>& members,
                   const FaultClass* c, const Config& config, std::vector<Voted>& reference) {
  io::SetRun r;
  r.members = members;
  const double t1 = fl.t0 + kFirst * (fl.t1 - fl.t0), t2 = fl.t0 + kSecond * (fl.t1 - fl.t0);
  if (c) r.faults = {bias(c->first, 1, t1), bias(c->second, 2, t2)};
  Tally t;
  std::size_t next = 0;
  r.observe = [&](const AlignedFrames&, const VotedAttitude& v, const FaultTolerantVoter&) {
    if (!c) {
      if (v.status != OutputStatus::kNoValidOutput) reference.push_back({v.t_ns, v.q});
      return;
    }
    if (ns_to_seconds(v.t_ns) < t1) return;
    while (next < reference.size() && reference[next].t_ns < v.t_ns) ++next;
    if (next == reference.size() || reference[next].t_ns != v.t_ns) return;
    // Tilt only: 12 of the 13 DOT flights carry no magnetometer, so every filter's heading
    // runs on its gyro there, and two filters' headings part by their gyros' biases.
    t.add(v, tilt_between(v.q, reference[next].q));
  };
  io::run_recorded_set(fl, r, config);
  return t;
}

double median(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return std::isnan(x); }), v.end());
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

constexpr double kDeg = 180.0 / kPi;

struct Job {
  int source = 0;  // simulated seed index, or recorded flight index
  std::vector<int> members;
  int cls = -1;  // index into fault_classes(), -1 fault-free
  bool reconfigure = true;
};

std::string table(const char* title, const std::vector<Job>& jobs, const std::vector<Tally>& out,
                  const std::vector<Tally>& clean, const std::vector<FaultClass>& classes,
                  bool ratio) {
  std::string s = title;
  char line[512];
  s += "| first fault (IMU 1) | second (IMU 2) | reconfiguration | runs | valid output "
       "[%] | fewest [%] | RMS error, median [°] | ";
  s += ratio ? "× fault-free | " : "";
  s += "largest [°] | heading on gyros [%] |\n|---|---|---|---:|---:|---:|---:|";
  s += ratio ? "---:|" : "";
  s += "---:|---:|\n";
  for (std::size_t k = 0; k < classes.size(); ++k)
    for (bool on : {false, true}) {
      long sets = 0, valid = 0, unaided = 0;
      double fewest = 100.0, largest = 0.0;
      std::vector<double> rms, ratios;
      int runs = 0;
      for (std::size_t j = 0; j < jobs.size(); ++j) {
        if (jobs[j].cls != static_cast<int>(k) || jobs[j].reconfigure != on) continue;
        const Tally& t = out[j];
        ++runs;
        sets += t.sets, valid += t.valid, unaided += t.unaided;
        if (t.sets) fewest = std::min(fewest, 100.0 * static_cast<double>(t.valid) / t.sets);
        largest = std::max(largest, t.err_max);
        rms.push_back(t.rms());
        if (ratio)
          ratios.push_back(t.rms() / clean[static_cast<std::size_t>(jobs[j].source)].rms());
      }
      if (!runs) continue;
      const double share = sets ? 100.0 * static_cast<double>(valid) / sets : 0.0;
      const double gyro_heading = valid ? 100.0 * static_cast<double>(unaided) / valid : 0.0;
      int n = std::snprintf(line, sizeof line, "| %s | %s | %s | %d | %.1f | %.1f | %.2f | ",
                            to_string(classes[k].first), to_string(classes[k].second),
                            on ? "on" : "off", runs, share, fewest, median(rms) * kDeg);
      if (ratio) n += std::snprintf(line + n, sizeof line - n, "%.2f | ", median(ratios));
      std::snprintf(line + n, sizeof line - n, "%.2f | %.1f |\n", largest * kDeg, gyro_heading);
      s += line;
    }
  return s;
}

int body(cli::Args& args) {
  io::FlightBenchOptions opt;
  io::SimFlightOptions sim;
  sim.flights = 10;
  sim.seed = 4000;
  while (args.next())
    if (!opt.take(args) && !sim.take(args)) args.unknown();
  const int n_sim = sim.flights;
  const std::uint64_t seed = sim.seed;
  const Config config = opt.config();
  Config off = config;
  off.fdir.reconfiguration.enabled = false;
  const std::vector<FaultClass> classes = fault_classes();

  // Simulated flights: the fault-free runs, then every class with and without.
  std::vector<Job> sim_jobs;
  for (int f = 0; f < n_sim; ++f)
    for (int k = 0; k < static_cast<int>(classes.size()); ++k)
      for (bool on : {false, true}) sim_jobs.push_back({f, {0, 1}, k, on});
  std::vector<Tally> sim_clean(static_cast<std::size_t>(n_sim)), sim_out(sim_jobs.size());
  io::run_jobs(opt.threads, static_cast<std::size_t>(n_sim),
               [&](std::size_t f) { sim_clean[f] = fly_sim(seed + f, nullptr, config); });
  io::run_jobs(opt.threads, sim_jobs.size(), [&](std::size_t j) {
    const Job& job = sim_jobs[j];
    sim_out[j] =
        fly_sim(seed + static_cast<std::uint64_t>(job.source),
                &classes[static_cast<std::size_t>(job.cls)], job.reconfigure ? config : off);
  });
  char title[256];
  std::snprintf(title, sizeof title,
                "Simulated flights: %d (seeds %llu-%llu, profiles paper, aggressive, hover in "
                "turn), duplex; error against the truth.\n\n",
                n_sim, static_cast<unsigned long long>(seed),
                static_cast<unsigned long long>(seed + static_cast<std::uint64_t>(n_sim) - 1));
  std::string text = table(title, sim_jobs, sim_out, sim_clean, classes, true);
  double clean_rms = median([&] {
    std::vector<double> v;
    for (const Tally& t : sim_clean) v.push_back(t.rms());
    return v;
  }());
  std::snprintf(title, sizeof title,
                "\nFault-free, the same flights and span: RMS error median %.2f°.\n",
                clean_rms * kDeg);
  text += title;

  // Recorded flights: every pair of every flight.
  std::vector<std::string> skipped;
  const std::vector<io::RecordedFlight> flights =
      opt.data == "none" ? std::vector<io::RecordedFlight>{}
                         : io::load_recorded_flights(opt.data, skipped);
  for (const std::string& e : skipped)
    std::fprintf(stderr, "ftimu-bench-availability: skipped %s\n", e.c_str());
  std::vector<Job> pairs, rec_jobs;
  for (int f = 0; f < static_cast<int>(flights.size()); ++f)
    for (const auto& m :
         io::imu_sets(static_cast<int>(flights[static_cast<std::size_t>(f)].imus.size()), 2))
      pairs.push_back({f, m, -1, true});
  std::vector<std::vector<Voted>> refs(pairs.size());
  std::vector<Tally> unused(pairs.size());
  io::run_jobs(opt.threads, pairs.size(), [&](std::size_t p) {
    unused[p] = fly_recorded(flights[static_cast<std::size_t>(pairs[p].source)], pairs[p].members,
                             nullptr, config, refs[p]);
  });
  for (int p = 0; p < static_cast<int>(pairs.size()); ++p)
    for (int k = 0; k < static_cast<int>(classes.size()); ++k)
      for (bool on : {false, true})
        rec_jobs.push_back({p, pairs[static_cast<std::size_t>(p)].members, k, on});
  std::vector<Tally> rec_out(rec_jobs.size());
  io::run_jobs(opt.threads, rec_jobs.size(), [&](std::size_t j) {
    const Job& job = rec_jobs[j];
    const Job& pair = pairs[static_cast<std::size_t>(job.source)];
    rec_out[j] =
        fly_recorded(flights[static_cast<std::size_t>(pair.source)], pair.members,
                     &classes[static_cast<std::size_t>(job.cls)], job.reconfigure ? config : off,
                     refs[static_cast<std::size_t>(job.source)]);
  });
  if (!pairs.empty()) {
    std::snprintf(title, sizeof title,
                  "\nRecorded flights: %zu, every pair of their IMUs (%zu runs per row); error "
                  "against the same pair's fault-free voted attitude, tilt only (roll and pitch: "
                  "12 of the 13 flights have no magnetometer).\n\n",
                  flights.size(), pairs.size());
    text += table(title, rec_jobs, rec_out, {}, classes, false);
  }
  opt.write_report(text, "ftimu-bench-availability",
                   std::to_string(sim_jobs.size() + rec_jobs.size()) + " faulted runs");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return cli::run_tool("ftimu-bench-availability", kUsage, argc, argv, body);
}
