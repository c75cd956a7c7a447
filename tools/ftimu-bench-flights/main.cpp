// ftimu-bench-flights: the fault monitor on real multi-IMU flights (docs/FDIR.md,
// "Real flights"). Every flight folder under --data that holds imu1..imuN.csv.gz
// (N ≥ 2, one clock, rows paired by time) is replayed through the same core as
// ftimu-replay and ftimud (one AttitudeFilter per IMU, FramePairer,
// FaultTolerantVoter): every duplex pair and every triplex-ukf set of its IMUs,
// healthy, and with one fault injected into one IMU's copy at mid-flight (each
// fault class of issue 18 on each axis, on each member of the set in turn).
//
//   ftimu-bench-flights [--data DIR] [--config config/ftimu.yaml] [--report FILE]
//                       [--threads 2] [--fault-at 0.5] [--limit 1.0]
//
// Healthy runs count automaton transitions to Fault and to Undecidable and the
// samples published as "no valid output" (after the first valid one). Faulted runs
// count the fault isolated on the right IMU within --limit seconds, its mean time,
// and any healthy IMU declared faulty (before or after the fault), and measure how far
// the voted attitude's tilt moves within 5 s of the fault from that of an ideal
// isolation: the same set with the faulty IMUs' rows withheld from the fault time on. One
// class puts the same fault on two IMUs of a triple at once (the double fault that
// triplex-ukf must survive).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "ftimu/core/estimation/attitude_filter.hpp"
#include "ftimu/core/fdir/voter.hpp"
#include "ftimu/io/common/cli.hpp"
#include "ftimu/io/formats/config_loader.hpp"
#include "ftimu/io/formats/csv.hpp"
#include "ftimu/io/replay/evaluation.hpp"
#include "ftimu/io/replay/flight_bench_options.hpp"
#include "ftimu/io/replay/recorded_flight.hpp"
#include "ftimu/sim/fault.hpp"

using namespace ftimu;

namespace {

constexpr const char* kUsage =
    "usage: ftimu-bench-flights [--data DIR] [--config FILE] [--report FILE]\n"
    "                           [--threads N] [--fault-at FRACTION] [--limit S]\n"
    "                           [--trace FLIGHT:SET[:FAULT:MEMBER:AXIS]]\n"
    "                           [--trace-window FROM:TO] [--list-wrong]\n"
    "Replays every duplex pair and triplex-ukf set of the multi-IMU flights under DIR\n"
    "(default: the data folder's ansfl-mimu/), healthy and with one fault injected into\n"
    "one IMU's copy, and prints (or writes) the markdown tables of docs/FDIR.md.\n"
    "--list-wrong: every faulted run that declared a healthy IMU, on stderr, as the\n"
    "--trace argument that replays it.\n";

// One fault class of issue 18 (magnitudes in the units of CONVENTIONS.md: accel g,
// gyro rad/s).
struct FaultClass {
  const char* label;
  Sensor sensor;
  sim::FaultType type;
  double value;
  bool on_two = false;  // triples only: on every member but one, at once
};
const FaultClass kFaults[] = {
    {"gyro bias 0.5 rad/s", Sensor::kGyro, sim::FaultType::bias, 0.5},
    {"accel bias 2 m/s²", Sensor::kAccel, sim::FaultType::bias, 2.0 / 9.80665},
    {"gyro axis frozen", Sensor::kGyro, sim::FaultType::frozen, 0.0},
    {"accel axis zero", Sensor::kAccel, sim::FaultType::zero, 0.0},
    {"gyro bias 0.1 rad/s", Sensor::kGyro, sim::FaultType::bias, 0.1},
    {"accel bias 0.5 m/s²", Sensor::kAccel, sim::FaultType::bias, 0.5 / 9.80665},
    {"gyro bias 0.5 rad/s on two", Sensor::kGyro, sim::FaultType::bias, 0.5, true},
};
// The window after the fault over which the output's displacement is measured, s.
constexpr double kDisplacementWindow = 5.0;
constexpr int kFaultClasses = static_cast<int>(std::size(kFaults));

struct Job {
  int flight = 0;
  std::vector<int> members;  // 0-based IMUs of the flight in this set
  int fault = -1;            // index into kFaults, -1 healthy, kIdeal an ideal isolation
  int faulty_member = -1;    // index into members (on_two: the one left healthy)
  int axis = 0;
  int reference = -1;   // a faulted run's ideal isolation (the job whose output it is held to)
  bool on_two = false;  // kIdeal: the rows of every member but faulty_member are withheld
};
// The ideal isolation of a fault: its IMUs' rows stop at the fault time (a stall), so
// the output is made of the others, as after a perfect and instant isolation.
constexpr int kIdeal = -2;

using Flight = io::RecordedFlight;
// One run's outcome, and the largest tilt between its voted attitude and its ideal
// isolation's within kDisplacementWindow of the fault (rad; -1 if none).
struct Outcome : io::SetOutcome {
  double displacement = -1.0;
};
// An ideal isolation's voted attitude by sample time: what a faulted run is held to.
using Reference = std::vector<std::pair<std::int64_t, Quat>>;

// The window of the trace's statistics, s from the fault time (--trace-window).
struct TraceWindow {
  double from = -0.3, to = 2.0;
};

// One set of IMUs of one flight, with the job's fault (if any) from fault_at of the
// flight on; `trace` prints the transitions and, in `window`, the statistics, and at
// the end the lever arms the monitor learned.
// `reference`: an ideal isolation's output, filled by that run (kIdeal) and measured
// against by a faulted one.
Outcome run(const Flight& fl, const Job& job, const Config& config, double fault_at,
            Reference* reference, bool trace = false, TraceWindow window = {}) {
  io::SetRun r;
  r.members = job.members;
  r.t_fault = fl.t0 + fault_at * (fl.t1 - fl.t0);
  if (job.fault != -1) {
    const bool ideal = job.fault == kIdeal;
    const bool on_two = ideal ? job.on_two : kFaults[job.fault].on_two;
    for (int m = 0; m < static_cast<int>(job.members.size()); ++m) {
      if (on_two ? m == job.faulty_member : m != job.faulty_member) continue;
      sim::FaultSpec spec;
      spec.imu = m + 1;
      if (ideal) {
        spec.type = sim::FaultType::stall;
      } else {
        spec.sensor = kFaults[job.fault].sensor;
        spec.type = kFaults[job.fault].type;
        spec.axis = static_cast<sim::FaultAxis>(job.axis);
        spec.value = kFaults[job.fault].value;
      }
      spec.t_start = r.t_fault;
      r.faults.push_back(spec);
    }
  }
  Outcome o;
  const bool record = reference && job.fault == kIdeal;
  const bool measure = reference && job.fault >= 0 && !reference->empty();
  if (measure) o.displacement = 0.0;
  double last_print = -1e9;
  std::array<Vec3, kMaxImus> lever{};        // the learned positions at the end (trace)
  std::array<double, kMaxImus> mag_scale{};  // the magnetometers' learned scales
  r.observe = [&](const AlignedFrames& set, const VotedAttitude& v,
                  const FaultTolerantVoter& voter) {
    if (record) reference->emplace_back(v.t_ns, v.q);
    const double t = ns_to_seconds(v.t_ns) - r.t_fault;
    if (measure && t >= 0.0 && t <= kDisplacementWindow) {
      const auto it = std::lower_bound(
          reference->begin(), reference->end(), v.t_ns,
          [](const std::pair<std::int64_t, Quat>& e, std::int64_t x) { return e.first < x; });
      if (it != reference->end() && it->first == v.t_ns && v.status != OutputStatus::kNoValidOutput)
        o.displacement = std::max(o.displacement, tilt_between(it->second, v.q));
    }
    if (!trace) return;
    {
      for (int m = 0; m < voter.imu_count(); ++m)
        lever[static_cast<std::size_t>(m)] = voter.lever_arm(m),
        mag_scale[static_cast<std::size_t>(m)] = voter.mag_scale(m);
      if (voter.events().empty() && !(t > window.from && t < window.to && t - last_print >= 0.05))
        return;
      last_print = t;
      std::fprintf(stderr, "t %7.3f states %d%d%d%d faulty %d |", t, state_code(v.automata[0]),
                   state_code(v.automata[1]), state_code(v.automata[2]), state_code(v.automata[3]),
                   v.faulty.bits());
      for (Sensor z : {Sensor::kAccel, Sensor::kGyro, Sensor::kMag})
        std::fprintf(stderr, " %c d=%.3f st=%.3f,%.3f,%.3f", "AGM"[static_cast<int>(z)],
                     voter.disagreement(z), voter.isolation_statistic(z, 0),
                     voter.isolation_statistic(z, 1), voter.isolation_statistic(z, 2));
      for (std::size_t m = 0; m < r.members.size(); ++m)
        if (set.frame[m])
          std::fprintf(stderr, " roll,pitch%zu=%.3f,%.3f", m + 1,
                       set.frame[m]->estimate.euler().x(), set.frame[m]->estimate.euler().y());
      for (const MonitorEvent& e : voter.events())
        std::fprintf(stderr, " [event %c %d->%d imu %d]", "AGML"[static_cast<int>(e.sensor)],
                     static_cast<int>(e.from), static_cast<int>(e.to), e.imu);
      std::fprintf(stderr, "\n");
    }
  };
  static_cast<io::SetOutcome&>(o) = io::run_recorded_set(fl, r, config);
  if (trace)
    for (std::size_t m = 0; m < job.members.size(); ++m)
      std::fprintf(stderr, "lever arm of member %zu: %.3f %.3f %.3f m; magnetometer scale %.3f\n",
                   m + 1, lever[m].x(), lever[m].y(), lever[m].z(), mag_scale[m]);
  return o;
}

// The faulted runs of one row of a table, counted one way for every table.
struct FaultTally {
  int runs = 0, in_time = 0, at_all = 0, wrong = 0, alerted = 0, undecided = 0;
  double sum = 0.0, worst = 0.0;
  std::vector<double> displacements;  // rad
  void add(const Outcome& o, double limit) {
    ++runs;
    if (o.displacement >= 0.0) displacements.push_back(o.displacement);
    wrong += o.wrong;
    alerted += o.t_alert >= 0.0 && o.t_alert <= limit;
    undecided += o.undecidable > 0;
    if (o.t_isolated < 0.0) return;
    ++at_all, sum += o.t_isolated, worst = std::max(worst, o.t_isolated);
    in_time += o.t_isolated <= limit;
  }
};

// "median / max" of the displacements in degrees, "–" without any.
std::string displacement_cell(std::vector<double> d) {
  if (d.empty()) return "–";
  std::sort(d.begin(), d.end());
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.1f / %.1f", d[d.size() / 2] * 180.0 / kPi,
                d.back() * 180.0 / kPi);
  return buf;
}

std::string set_name(const std::vector<int>& members) {
  std::string s;
  for (int m : members) s += std::to_string(m + 1);
  return s;
}

int body(cli::Args& args) {
  io::FlightBenchOptions opt;
  double fault_at = 0.5, limit = 1.0;
  TraceWindow window;
  std::string trace;  // FLIGHT:SET:FAULT:MEMBER:AXIS, e.g. horizontal/path_1:12:0:1:0
  bool list_wrong = false;
  while (args.next()) {
    if (opt.take(args)) continue;
    if (args.is("--fault-at"))
      fault_at = args.number(0.1, 0.9);
    else if (args.is("--limit"))
      limit = args.number(0.01, 60.0);
    else if (args.is("--trace"))
      trace = args.value();
    else if (args.is("--list-wrong"))
      list_wrong = true;
    else if (args.is("--trace-window")) {
      // s from the fault time (mid-flight when healthy): the statistics printed.
      const std::string w = args.value();
      if (std::sscanf(w.c_str(), "%lf:%lf", &window.from, &window.to) != 2 ||
          !(window.from < window.to))
        throw cli::UsageError("--trace-window takes FROM:TO in seconds, FROM < TO");
    } else
      args.unknown();
  }
  const Config config = opt.config();
  std::vector<std::string> skipped;
  const std::vector<Flight> flights = io::load_recorded_flights(opt.data, skipped);

  if (!trace.empty()) {
    // One run, its transitions and (around the fault) its statistics on stderr.
    char name[256];
    char set[8];
    int fault = -1, member = 0, axis = 0;
    if (std::sscanf(trace.c_str(), "%255[^:]:%7[0-9]:%d:%d:%d", name, set, &fault, &member, &axis) <
        2)
      throw cli::UsageError("--trace takes FLIGHT:SET[:FAULT:MEMBER:AXIS]");
    for (int fi = 0; fi < static_cast<int>(flights.size()); ++fi) {
      if (flights[static_cast<std::size_t>(fi)].name != name) continue;
      Job j{fi, {}, fault, member, axis};
      for (const char* c = set; *c; ++c) j.members.push_back(*c - '1');
      const Outcome o =
          run(flights[static_cast<std::size_t>(fi)], j, config, fault_at, nullptr, true, window);
      std::printf("faults %d undecidable %d no_output %ld t_alert %.3f t_isolated %.3f wrong %d\n",
                  o.false_faults, o.undecidable, o.no_output, o.t_alert, o.t_isolated, o.wrong);
      return 0;
    }
    throw cli::UsageError(std::string("--trace: no flight ") + name);
  }
  std::vector<Job> jobs;
  for (int fi = 0; fi < static_cast<int>(flights.size()); ++fi) {
    const int imus = static_cast<int>(flights[static_cast<std::size_t>(fi)].imus.size());
    for (int size : {2, 3}) {
      if (size > imus) continue;
      for (const auto& members : io::imu_sets(imus, size)) {
        jobs.push_back({fi, members, -1, -1, 0});
        // The ideal isolations: one per member (its rows withheld), and for triples one
        // per member left alone.
        std::array<std::array<int, kMaxImus>, 2> ideal{};
        for (int two = 0; two < (size >= 3 ? 2 : 1); ++two)
          for (int fm = 0; fm < size; ++fm) {
            ideal[static_cast<std::size_t>(two)][static_cast<std::size_t>(fm)] =
                static_cast<int>(jobs.size());
            jobs.push_back({fi, members, kIdeal, fm, 0, -1, two == 1});
          }
        for (int c = 0; c < kFaultClasses; ++c) {
          if (kFaults[c].on_two && size < 3) continue;
          for (int fm = 0; fm < size; ++fm)
            for (int axis = 0; axis < 3; ++axis)
              jobs.push_back({fi, members, c, fm, axis,
                              ideal[kFaults[c].on_two ? 1 : 0][static_cast<std::size_t>(fm)]});
        }
      }
    }
  }
  // The ideal isolations first (they record the references), then the others.
  std::vector<Outcome> outcomes(jobs.size());
  std::vector<Reference> references(jobs.size());
  for (bool faulted : {false, true})
    io::run_jobs(opt.threads, jobs.size(), [&](std::size_t j) {
      const Job& jb = jobs[j];
      if ((jb.fault != kIdeal) != faulted) return;
      Reference* ref = jb.fault == -1 ? nullptr
                       : faulted      ? &references[static_cast<std::size_t>(jb.reference)]
                                      : &references[j];
      outcomes[j] = run(flights[static_cast<std::size_t>(jb.flight)], jb, config, fault_at, ref);
    });

  if (list_wrong)
    for (std::size_t j = 0; j < jobs.size(); ++j) {
      const Job& jb = jobs[j];
      const Outcome& o = outcomes[j];
      if (jb.fault < 0 || !o.wrong) continue;
      std::fprintf(stderr, "wrong: %s:%s:%d:%d:%d (%s) healthy declared at %.3f s, isolated %.3f\n",
                   flights[static_cast<std::size_t>(jb.flight)].name.c_str(),
                   set_name(jb.members).c_str(), jb.fault, jb.faulty_member, jb.axis,
                   kFaults[jb.fault].label, o.t_wrong, o.t_isolated);
    }
  std::string md;
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "Flights: %zu under `%s`; fault injected at %.0f %% of each flight; "
                "isolation limit %.2f s; config `%s`.\n\n",
                flights.size(), opt.data.c_str(), fault_at * 100.0, limit,
                opt.config_path.empty() ? "built-in defaults" : opt.config_path.c_str());
  md += buf;
  for (const Flight& fl : flights)
    if (fl.dropped_repeats) {
      std::snprintf(buf, sizeof buf, "`%s`: %zu row(s) dropped for a repeated time stamp.\n\n",
                    fl.name.c_str(), fl.dropped_repeats);
      md += buf;
    }
  for (const std::string& why : skipped)
    md += "Left out (the log breaks the CSV contract): `" + why + "`.\n\n";
  // Healthy runs, per flight and kind of set.
  md +=
      "### Healthy\n\n| flight | s | set | runs | false faults | Undecidable | no valid "
      "output (samples) | sets with a false fault |\n|---|---|---|---|---|---|---|---|\n";
  std::array<int, 2> tot_runs{}, tot_faults{}, tot_undec{}, tot_bad_sets{};
  std::array<long, 2> tot_nvo{};
  for (int fi = 0; fi < static_cast<int>(flights.size()); ++fi) {
    for (int size : {2, 3}) {
      int runs = 0, faults = 0, undec = 0, bad = 0;
      long nvo = 0;
      std::string bad_sets;
      for (std::size_t j = 0; j < jobs.size(); ++j) {
        const Job& jb = jobs[j];
        if (jb.flight != fi || jb.fault != -1 || static_cast<int>(jb.members.size()) != size)
          continue;
        const Outcome& o = outcomes[j];
        ++runs, faults += o.false_faults, undec += o.undecidable, nvo += o.no_output;
        if (o.false_faults || o.undecidable || o.no_output) {
          ++bad;
          if (!bad_sets.empty()) bad_sets += ' ';
          bad_sets += set_name(jb.members);
        }
      }
      if (!runs) continue;
      const auto z = static_cast<std::size_t>(size - 2);
      tot_runs[z] += runs, tot_faults[z] += faults, tot_undec[z] += undec, tot_nvo[z] += nvo,
          tot_bad_sets[z] += bad;
      const Flight& fl = flights[static_cast<std::size_t>(fi)];
      std::snprintf(buf, sizeof buf, "| %s | %.0f | %s | %d | %d | %d | %ld | %s |\n",
                    fl.name.c_str(), fl.t1 - fl.t0,
                    to_string(io::set_vote_mode(static_cast<std::size_t>(size))), runs, faults,
                    undec, nvo, bad_sets.empty() ? "–" : bad_sets.c_str());
      md += buf;
    }
  }
  for (int z = 0; z < 2; ++z) {
    std::snprintf(buf, sizeof buf, "| **all** | | %s | %d | %d | %d | %ld | %d sets |\n",
                  to_string(io::set_vote_mode(static_cast<std::size_t>(z + 2))), tot_runs[z],
                  tot_faults[z], tot_undec[z], tot_nvo[z], tot_bad_sets[z]);
    md += buf;
  }
  // The faulted runs of fault class `c` in sets of `size`, on `axis` (-1: every axis).
  auto tally = [&](int c, int size, int axis) {
    FaultTally n;
    for (std::size_t j = 0; j < jobs.size(); ++j)
      if (jobs[j].fault == c && static_cast<int>(jobs[j].members.size()) == size &&
          (axis < 0 || jobs[j].axis == axis))
        n.add(outcomes[j], limit);
    return n;
  };
  // Faulted runs, per fault class and kind of set.
  md +=
      "\n### One fault injected into one IMU's copy (\"on two\": into two of a triple)\n\n| fault "
      "| set | runs | isolated ≤ "
      "limit | isolated at all | mean t_d [s] | max t_d [s] | healthy IMU declared faulty "
      "| alerted ≤ limit | Undecidable | tilt moved in 5 s, median / max [°] |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (int c = 0; c < kFaultClasses; ++c) {
    for (int size : {2, 3}) {
      const FaultTally n = tally(c, size, -1);
      if (!n.runs) continue;
      std::snprintf(buf, sizeof buf, "| %s | %s | %d | %d | %d | %s | %s | %d | %d | %d | %s |\n",
                    kFaults[c].label, to_string(io::set_vote_mode(static_cast<std::size_t>(size))),
                    n.runs, n.in_time, n.at_all,
                    n.at_all ? std::to_string(n.sum / n.at_all).substr(0, 5).c_str() : "–",
                    n.at_all ? std::to_string(n.worst).substr(0, 5).c_str() : "–", n.wrong,
                    n.alerted, n.undecided, displacement_cell(n.displacements).c_str());
      md += buf;
    }
  }
  // The same runs by faulty axis: a body-z gyro bias shows in the accelerometer only
  // while the vehicle is tilted, and most of these flights have no magnetometer.
  md +=
      "\n### By axis of the fault\n\n| fault | set | axis | runs | isolated ≤ limit | "
      "isolated at all | healthy IMU declared faulty | Undecidable |\n"
      "|---|---|---|---|---|---|---|---|\n";
  for (int c = 0; c < kFaultClasses; ++c) {
    for (int size : {2, 3}) {
      for (int axis = 0; axis < 3; ++axis) {
        const FaultTally n = tally(c, size, axis);
        if (!n.runs) continue;
        std::snprintf(buf, sizeof buf, "| %s | %s | %c | %d | %d | %d | %d | %d |\n",
                      kFaults[c].label,
                      to_string(io::set_vote_mode(static_cast<std::size_t>(size))), "xyz"[axis],
                      n.runs, n.in_time, n.at_all, n.wrong, n.undecided);
        md += buf;
      }
    }
  }
  opt.write_report(
      md, "ftimu-bench-flights",
      std::to_string(jobs.size()) + " runs of " + std::to_string(flights.size()) + " flights");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return cli::run_tool("ftimu-bench-flights", kUsage, argc, argv, body);
}
