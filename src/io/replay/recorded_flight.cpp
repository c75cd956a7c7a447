#include "ftimu/io/replay/recorded_flight.hpp"

#include <algorithm>
#include <bit>
#include <filesystem>

#include "ftimu/core/estimation/attitude_filter.hpp"
#include "ftimu/core/fdir/imu_filter_set.hpp"
#include "ftimu/io/formats/csv.hpp"
#include "ftimu/io/replay/flight_folders.hpp"

namespace ftimu::io {
namespace fs = std::filesystem;

RecordedFlight load_recorded_flight(const std::string& dir, const std::string& name) {
  const std::vector<std::string> paths = flight_imu_logs(dir);
  if (paths.size() < 2) throw InputError(dir, 0, "no imu1.csv.gz and imu2.csv.gz (or .csv) here");
  return load_recorded_flight_files(paths, name);
}

RecordedFlight load_recorded_flight_files(const std::vector<std::string>& paths,
                                          const std::string& name) {
  if (paths.size() < 2)
    throw InputError(paths.empty() ? name : paths.front(), 0,
                     "a flight needs two IMU logs or more");
  RecordedFlight f;
  f.name = name;
  for (const std::string& path : paths) {
    ImuLogReader reader(path, ImuLogReader::RepeatedTime::kDrop);
    std::vector<ImuSample> v;
    ImuSample s;
    double t = 0.0;
    while (reader.next(s, t)) v.push_back(s);
    if (v.size() < 2) throw InputError(path, 0, "fewer than two samples");
    double norm = 0.0;
    std::size_t fields = 0;
    for (const ImuSample& x : v)
      if (x.mag_valid && x.mag.allFinite()) norm += x.mag.norm(), ++fields;
    f.field_norm.push_back(fields > 0 && norm > 0.0 ? norm / static_cast<double>(fields) : 1.0);
    f.imus.push_back(std::move(v));
    f.dropped_repeats += reader.dropped_repeats();
  }
  const auto& first = f.imus.front();
  f.t0 = ns_to_seconds(first.front().t_ns);
  f.t1 = ns_to_seconds(first.back().t_ns);
  f.rate_hz = static_cast<double>(first.size() - 1) / (f.t1 - f.t0);
  return f;
}

std::vector<std::vector<int>> imu_sets(int imus, int size) {
  std::vector<std::vector<int>> out;
  for (unsigned mask = 0; mask < (1u << imus); ++mask) {
    if (std::popcount(mask) != size) continue;
    std::vector<int> set;
    for (int i = 0; i < imus; ++i)
      if (mask >> i & 1) set.push_back(i);
    out.push_back(set);
  }
  return out;
}

// As ftimu-replay: the logs share their rows' times, so each IMU's row at the next
// time steps its filter, then the pairer releases what it can.
std::vector<RecordedFlight> load_recorded_flights(const std::string& root,
                                                  std::vector<std::string>& skipped) {
  std::vector<RecordedFlight> flights;
  for (const std::string& dir : find_flight_folders(root, 2)) {
    const fs::path d(dir);
    try {
      flights.push_back(
          load_recorded_flight(dir, fs::relative(d, d.parent_path().parent_path()).string()));
    } catch (const InputError& e) {
      skipped.push_back(e.what());
    }
  }
  return flights;
}

SetOutcome run_recorded_set(const RecordedFlight& fl, const SetRun& run, const Config& config) {
  const int n = static_cast<int>(run.members.size());
  ImuFilterSet filters(n, config.filter, config.fdir.reconfiguration);
  FramePairer pairer(n, config.pairing, 1.0 / fl.rate_hz);
  FaultTolerantVoter voter(n, run.mode.value_or(set_vote_mode(run.members.size())), config.fdir);
  std::vector<sim::FaultInjector> injectors;
  ImuSet injected;
  for (const sim::FaultSpec& f : run.faults) injected.insert(f.imu - 1);
  for (int m = 0; m < n; ++m) {
    const auto imu = static_cast<std::size_t>(run.members[static_cast<std::size_t>(m)]);
    const double field = imu < fl.field_norm.size() ? fl.field_norm[imu] : 1.0;
    injectors.emplace_back(run.faults, m, 7 + static_cast<std::uint64_t>(m), kStandardGravity,
                           field, fl.rate_hz, 0.0, 0.0, 0.0);
  }
  SetOutcome o;
  bool started = false;
  auto drain = [&](std::int64_t now) {
    AlignedFrames set;
    while (pairer.pop(now, set)) {
      const VotedAttitude& v = voter.step(set);
      if (run.observe) run.observe(set, v, voter);
      const double t = ns_to_seconds(v.t_ns) - run.t_fault;
      for (const MonitorEvent& e : voter.events()) {
        if (e.to == MonitorState::kUndecidable) ++o.undecidable;
        if (t >= 0.0 && o.t_alert < 0.0 && e.from == MonitorState::kNormal &&
            e.sensor != Sensor::kLink)
          o.t_alert = t;
        if (e.to == MonitorState::kFault && e.imu > 0 && !injected.contains(e.imu - 1))
          ++o.false_faults;
      }
      started = started || v.status != OutputStatus::kNoValidOutput;
      if (!started) continue;
      ++o.samples;
      if (v.status == OutputStatus::kNoValidOutput) ++o.no_output;
      if (!(v.faulty - injected).empty() && !o.wrong) o.wrong = true, o.t_wrong = t;
      if (!injected.empty() && o.t_isolated < 0.0 && t >= 0.0 && !(v.faulty & injected).empty())
        o.t_isolated = t;
    }
  };
  std::vector<std::size_t> k(static_cast<std::size_t>(n), 0);
  for (;;) {
    std::int64_t t = INT64_MAX;
    for (int m = 0; m < n; ++m) {
      const auto km = static_cast<std::size_t>(m);
      const auto& log = fl.imus[static_cast<std::size_t>(run.members[km])];
      if (k[km] < log.size()) t = std::min(t, log[k[km]].t_ns);
    }
    if (t == INT64_MAX || ns_to_seconds(t) - run.t_fault > run.stop_after) break;
    for (int m = 0; m < n; ++m) {
      const auto km = static_cast<std::size_t>(m);
      const auto& log = fl.imus[static_cast<std::size_t>(run.members[km])];
      if (k[km] >= log.size() || log[k[km]].t_ns != t) continue;
      ImuSample s = log[k[km]++];
      if (!injectors[km].apply(s)) continue;
      ImuFrame f;
      if (filters.step(m, s, f, &voter.output())) pairer.push(f);
    }
    drain(t);
  }
  drain(INT64_MAX / 2);  // end of the logs: every waiting set goes out
  return o;
}

}  // namespace ftimu::io
