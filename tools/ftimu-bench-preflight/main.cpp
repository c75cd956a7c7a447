// ftimu-bench-preflight: the preflight consistency check (issue 18, item 5) on parts
// that are wrong from power-on, with the check (the configuration's bounds) and without
// it (every bound 0), side by side in one run.
//
//   ftimu-bench-preflight [--flights N] [--seed S] [--data DIR] [--config FILE]
//                         [--report FILE] [--threads N]
//
// - Simulated ground starts (profiles paper, aggressive and hover in turn, seeds S..;
//   5 s standing with the motors off, docs/SIMULATOR.md): duplex (2 IMUs) and
//   triplex-ukf (3), each fault on IMU 2 from the first sample, and fault-free.
// - Real recordings with a rest (every single-IMU recording under DIR, default the
//   repository's tests/data: BROAD's trials and the PX4 log): a duplex of the recording
//   and a second unit made from it by the simulator's sensor-error model
//   (sim::RecordedUnit, as ftimu-bench-fdir's real-recordings table), each fault on the
//   second unit from its first sample. These show the check on real parts at rest: the
//   healthy margin (the largest statistic over its bound) and what it reports.
// Per fault and setting: runs; reported within 1 s of the automata starting (a
// transition of that sensor's automaton out of Normal); the faulty IMU isolated on that
// sensor at the end; Undecidable at the end; a healthy IMU declared faulty at any time;
// simulated flights also the largest attitude error against the truth after take-off.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "ftimu/core/fdir/voter.hpp"
#include "ftimu/io/common/cli.hpp"
#include "ftimu/io/formats/csv.hpp"
#include "ftimu/io/replay/evaluation.hpp"
#include "ftimu/io/replay/flight_bench_options.hpp"
#include "ftimu/io/replay/recorded_flight.hpp"
#include "ftimu/io/replay/simulated_set.hpp"
#include "ftimu/sim/fault.hpp"
#include "ftimu/sim/flight.hpp"
#include "ftimu/sim/recorded_unit.hpp"

using namespace ftimu;

namespace {

constexpr const char* kUsage =
    "usage: ftimu-bench-preflight [--flights N] [--seed S] [--data DIR] [--config FILE]\n"
    "                             [--report FILE] [--threads N]\n"
    "Parts wrong from power-on, with the preflight check and without: N simulated ground\n"
    "starts per fault (default 30, seeds from S = 6000), duplex and triplex-ukf, and every\n"
    "single-IMU recording under DIR (default: the repository's tests/data) as a duplex\n"
    "with a second unit made from it; prints (or writes) the tables of docs/BENCHMARKS.md.\n";

struct Case {
  const char* name;
  const char* spec;  // on IMU 2 from the first sample; empty: fault-free
  Sensor sensor;
};

// The bounds (fdir.preflight): accel 1.5 m/s^2, gyro 0.4 rad/s, field angle 45 deg. The
// rows inside them show where the check ends; the magnetometer's 0.3 |M_E| is issue 18's
// hard-landing case.
const Case kCases[] = {
    {"none", "", Sensor::kAccel},
    {"accel z +0.3 g", "imu=2,sensor=accel,axis=z,type=bias,t=0,value=0.3", Sensor::kAccel},
    {"accel x +0.3 g", "imu=2,sensor=accel,axis=x,type=bias,t=0,value=0.3", Sensor::kAccel},
    {"accel x +0.1 g", "imu=2,sensor=accel,axis=x,type=bias,t=0,value=0.1", Sensor::kAccel},
    {"gyro x +0.5 rad/s", "imu=2,sensor=gyro,axis=x,type=bias,t=0,value=0.5", Sensor::kGyro},
    {"gyro x +0.2 rad/s", "imu=2,sensor=gyro,axis=x,type=bias,t=0,value=0.2", Sensor::kGyro},
    {"mag all axes -2 |M_E|", "imu=2,sensor=mag,axis=all,type=bias,t=0,value=-2", Sensor::kMag},
    {"mag x +0.3 |M_E|", "imu=2,sensor=mag,axis=x,type=bias,t=0,value=0.3", Sensor::kMag},
};
constexpr int kCaseCount = static_cast<int>(sizeof kCases / sizeof kCases[0]);

// What one run showed.
struct Outcome {
  bool reported = false;     // that sensor's automaton left Normal within 1 s of the start
  bool isolated = false;     // IMU 2 isolated on that sensor at the end
  bool undecidable = false;  // that automaton Undecidable at the end
  bool healthy_declared = false;
  int events = 0;                  // transitions of any automaton (fault-free: false alarms)
  double error_max = 0.0;          // rad, attitude against the truth after take-off (simulated)
  std::array<double, 3> margin{};  // largest statistic / bound at rest, per sensor
};

// Every step of a run: the outcome's tallies from the voter.
void tally(Outcome& o, const Case& c, const VotedAttitude& v, const FaultTolerantVoter& voter) {
  const std::int64_t start = voter.automata_start_ns();
  for (const MonitorEvent& e : voter.events()) {
    if (e.sensor == Sensor::kLink) continue;
    ++o.events;
    if (e.sensor == c.sensor && e.from == MonitorState::kNormal && start >= 0 &&
        e.t_ns - start <= seconds_to_ns(1.0))
      o.reported = true;
    if (e.sensor != Sensor::kLink && e.to == MonitorState::kFault && e.imu != 2)
      o.healthy_declared = true;
  }
  for (int s = 0; s < 3; ++s)
    o.margin[static_cast<std::size_t>(s)] = std::max(o.margin[static_cast<std::size_t>(s)],
                                                     voter.preflight(static_cast<Sensor>(s)).worst);
  const AutomatonReport& a = v.automata[static_cast<std::size_t>(c.sensor)];
  o.isolated = a.faulty.contains(1);
  o.undecidable = a.state == MonitorState::kUndecidable;
}

Config without_check(Config c) {
  c.fdir.preflight.accel = 0.0;
  c.fdir.preflight.gyro = 0.0;
  c.fdir.preflight.mag_angle = 0.0;
  return c;
}

Outcome fly_sim(std::uint64_t seed, int imus, const Case& c, const Config& config) {
  sim::Scenario s;
  s.seed = seed;
  s.imus = imus;
  s.profile.kind = static_cast<sim::ProfileKind>(seed % 3);  // paper, aggressive, hover
  if (*c.spec) s.faults.push_back(sim::parse_fault(c.spec));
  s = sim::resolve(s);
  Outcome o;
  io::SimulatedRun run;
  run.mode = imus == 2 ? VoteMode::kDuplex : VoteMode::kTriplexUkf;
  run.observe = [&](const AlignedFrames&, const VotedAttitude& v, const FaultTolerantVoter& voter,
                    const sim::TruthState& truth) {
    tally(o, c, v, voter);
    if (ns_to_seconds(v.t_ns) > s.profile.ground_time + 2.0 &&
        v.status != OutputStatus::kNoValidOutput)
      o.error_max = std::max(o.error_max, angle_between(v.q, truth.q));
  };
  io::run_simulated_set(s, config, run);
  return o;
}

struct Recording {
  std::string name;
  std::vector<ImuSample> samples;
  double rate = 0.0, field = 1.0, gravity = 9.80665;
};

// The recording as IMU 1 and a second unit made from it as IMU 2 with the fault, through
// the gates, filters (with the voter's feeds), pairer and voter of the recorded flights.
Outcome fly_recording(const Recording& r, const Case& c, const Config& config) {
  sim::RecordedUnit copy(sim::ImuParams{}, r.rate, r.field, 7);
  std::vector<sim::FaultSpec> faults;
  if (*c.spec) faults.push_back(sim::parse_fault(c.spec));
  sim::FaultInjector inject(faults, 1, 11, r.gravity, r.field, r.rate, 0.0, 0.0, 0.0);
  io::RecordedFlight fl;
  fl.name = r.name;
  fl.rate_hz = r.rate;
  fl.t0 = ns_to_seconds(r.samples.front().t_ns);
  fl.t1 = ns_to_seconds(r.samples.back().t_ns);
  fl.imus = {r.samples, {}};
  for (const ImuSample& s : r.samples) {
    ImuSample second = copy.apply(s);
    if (inject.apply(second)) fl.imus[1].push_back(second);
  }
  io::SetRun run;
  run.members = {0, 1};
  Outcome o;
  run.observe = [&](const AlignedFrames&, const VotedAttitude& v, const FaultTolerantVoter& voter) {
    tally(o, c, v, voter);
  };
  io::run_recorded_set(fl, run, config);
  return o;
}

std::vector<Recording> load_recordings(const std::string& root) {
  namespace fs = std::filesystem;
  std::vector<std::string> dirs;
  for (const auto& e : fs::recursive_directory_iterator(root))
    if (e.is_directory() && fs::exists(e.path() / "imu1.csv.gz") &&
        !fs::exists(e.path() / "imu2.csv.gz"))
      dirs.push_back(e.path().string());
  std::sort(dirs.begin(), dirs.end());
  std::vector<Recording> out;
  for (const std::string& d : dirs) {
    Recording r;
    r.name = fs::relative(d, root).string();
    std::vector<double> t;
    r.samples = io::read_imu_log(d + "/imu1.csv.gz", &t);
    if (r.samples.size() < 2) continue;
    std::vector<double> dts;
    for (std::size_t i = 1; i < t.size(); ++i) dts.push_back(t[i] - t[i - 1]);
    std::nth_element(dts.begin(), dts.begin() + static_cast<long>(dts.size() / 2), dts.end());
    r.rate = 1.0 / dts[dts.size() / 2];
    for (const ImuSample& s : r.samples)
      if (s.mag_valid && s.mag.allFinite()) {
        r.field = s.mag.norm();
        break;
      }
    out.push_back(std::move(r));
  }
  return out;
}

struct Job {
  int source = 0;  // seed index, or recording index
  int imus = 2;
  int cls = 0;
  bool check = true;
};

constexpr double kDeg = 180.0 / kPi;

std::string table(const std::vector<Job>& jobs, const std::vector<Outcome>& out, bool simulated) {
  std::string s =
      "| fault on IMU 2 from power-on | set | check | runs | reported within 1 s | IMU 2 "
      "isolated at the end | Undecidable at the end | healthy IMU declared | events |";
  s += simulated ? " largest error after take-off, median / max [°] |\n" : "\n";
  s += simulated ? "|---|---|---|---:|---:|---:|---:|---:|---:|---:|\n"
                 : "|---|---|---|---:|---:|---:|---:|---:|---:|\n";
  char line[512];
  for (int k = 0; k < kCaseCount; ++k)
    for (int imus : {2, 3})
      for (bool check : {false, true}) {
        int runs = 0, reported = 0, isolated = 0, undecidable = 0, declared = 0, events = 0;
        std::vector<double> err;
        for (std::size_t j = 0; j < jobs.size(); ++j) {
          const Job& job = jobs[j];
          if (job.cls != k || job.imus != imus || job.check != check) continue;
          const Outcome& o = out[j];
          ++runs;
          reported += o.reported, isolated += o.isolated, undecidable += o.undecidable;
          declared += o.healthy_declared, events += o.events;
          err.push_back(o.error_max);
        }
        if (!runs) continue;
        std::sort(err.begin(), err.end());
        int n = std::snprintf(line, sizeof line, "| %s | %s | %s | %d | %d | %d | %d | %d | %d |",
                              kCases[k].name, imus == 2 ? "duplex" : "triplex-ukf",
                              check ? "on" : "off", runs, reported, isolated, undecidable, declared,
                              events);
        if (simulated)
          std::snprintf(line + n, sizeof line - static_cast<std::size_t>(n), " %.1f / %.1f |",
                        err[err.size() / 2] * kDeg, err.back() * kDeg);
        s += line;
        s += "\n";
      }
  return s;
}

int body(cli::Args& args) {
  io::FlightBenchOptions opt;
  opt.data = io::default_data_dir();
  io::SimFlightOptions sim;
  sim.flights = 30;
  sim.seed = 6000;
  while (args.next())
    if (!opt.take(args) && !sim.take(args)) args.unknown();
  const int n_sim = sim.flights;
  const std::uint64_t seed = sim.seed;
  const Config config = opt.config();
  const Config off = without_check(config);

  std::vector<Job> sim_jobs;
  for (int f = 0; f < n_sim; ++f)
    for (int k = 0; k < kCaseCount; ++k)
      for (int imus : {2, 3})
        for (bool check : {false, true}) sim_jobs.push_back({f, imus, k, check});
  std::vector<Outcome> sim_out(sim_jobs.size());
  io::run_jobs(opt.threads, sim_jobs.size(), [&](std::size_t j) {
    const Job& job = sim_jobs[j];
    sim_out[j] = fly_sim(seed + static_cast<std::uint64_t>(job.source), job.imus, kCases[job.cls],
                         job.check ? config : off);
  });
  char title[512];
  std::snprintf(title, sizeof title,
                "Simulated ground starts: %d per row (seeds %llu-%llu, profiles paper, "
                "aggressive, hover in turn; 5 s standing, motors off).\n\n",
                n_sim, static_cast<unsigned long long>(seed),
                static_cast<unsigned long long>(seed + static_cast<std::uint64_t>(n_sim) - 1));
  std::string text = title;
  text += table(sim_jobs, sim_out, true);

  const std::vector<Recording> recs = load_recordings(opt.data);
  std::vector<Job> rec_jobs;
  for (int r = 0; r < static_cast<int>(recs.size()); ++r)
    for (int k = 0; k < kCaseCount; ++k)
      for (bool check : {false, true}) rec_jobs.push_back({r, 2, k, check});
  std::vector<Outcome> rec_out(rec_jobs.size());
  io::run_jobs(opt.threads, rec_jobs.size(), [&](std::size_t j) {
    const Job& job = rec_jobs[j];
    rec_out[j] = fly_recording(recs[static_cast<std::size_t>(job.source)], kCases[job.cls],
                               job.check ? config : off);
  });
  if (!recs.empty()) {
    std::snprintf(title, sizeof title,
                  "\nReal recordings with a rest: %zu (every single-IMU recording under the "
                  "data folder), each a duplex with a second unit made from it; the fault on "
                  "that unit.\n\n",
                  recs.size());
    text += title;
    text += table(rec_jobs, rec_out, false);
    text +=
        "\nHealthy margins at rest (the fault-free runs with the check: the largest "
        "statistic over its bound while the vehicle stood still; 0: never judged).\n\n"
        "| recording | accelerometer | gyro | magnetometer |\n|---|---:|---:|---:|\n";
    for (std::size_t j = 0; j < rec_jobs.size(); ++j) {
      if (rec_jobs[j].cls != 0 || !rec_jobs[j].check) continue;
      const Outcome& o = rec_out[j];
      char line[256];
      std::snprintf(line, sizeof line, "| %s | %.3f | %.3f | %.3f |\n",
                    recs[static_cast<std::size_t>(rec_jobs[j].source)].name.c_str(), o.margin[0],
                    o.margin[1], o.margin[2]);
      text += line;
    }
  }
  double sim_margin[3] = {0, 0, 0};
  for (std::size_t j = 0; j < sim_jobs.size(); ++j)
    if (sim_jobs[j].cls == 0 && sim_jobs[j].check)
      for (int s = 0; s < 3; ++s)
        sim_margin[s] = std::max(sim_margin[s], sim_out[j].margin[static_cast<std::size_t>(s)]);
  std::snprintf(title, sizeof title,
                "\nSimulated fault-free ground starts, largest statistic over its bound at rest: "
                "accelerometer %.3f, gyro %.3f, magnetometer %.3f.\n",
                sim_margin[0], sim_margin[1], sim_margin[2]);
  text += title;
  opt.write_report(text, "ftimu-bench-preflight",
                   std::to_string(sim_jobs.size() + rec_jobs.size()) + " runs");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return cli::run_tool("ftimu-bench-preflight", kUsage, argc, argv, body);
}
