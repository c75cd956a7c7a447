#include "ftimu/io/replay/threshold_tuning.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "ftimu/io/replay/flight_bench_options.hpp"

namespace ftimu::io {

namespace {

constexpr std::array<Sensor, 3> kTuned = {Sensor::kAccel, Sensor::kGyro, Sensor::kMag};
constexpr int kMinBlocks = 10;  // per set size, to fit a tail at all
constexpr double kSecondsPerHour = 3600.0;

SensorFdirConfig& part(FdirConfig& c, Sensor s) {
  return s == Sensor::kAccel ? c.accel : s == Sensor::kGyro ? c.gyro : c.mag;
}
const SensorFdirConfig& part(const FdirConfig& c, Sensor s) {
  return s == Sensor::kAccel ? c.accel : s == Sensor::kGyro ? c.gyro : c.mag;
}

Config scaled(const Config& base, const std::array<double, 3>& scale) {
  Config c = base;
  for (std::size_t k = 0; k < kTuned.size(); ++k) {
    SensorFdirConfig& p = part(c.fdir, kTuned[k]);
    p.alert_threshold *= scale[k];
    p.clear_threshold *= scale[k];
  }
  return c;
}

struct SetJob {
  const RecordedFlight* flight = nullptr;
  std::vector<int> members;
};

// One fault-free set's view of each automaton.
struct HealthyRun {
  std::array<std::vector<double>, 3> maxima;
  std::array<double, 3> largest{};
  std::array<int, 3> alerts{};
  std::array<Vec3, 3> spread{Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};  // pairs only
  int false_faults = 0, undecidable = 0;
  long no_output = 0;
};

HealthyRun run_healthy(const SetJob& job, const Config& config, const TuneOptions& o) {
  std::array<ftimu::detail::BlockMaxima, 3> blocks = {
      ftimu::detail::BlockMaxima(config.fdir.accel.alert_window, o.block_s),
      ftimu::detail::BlockMaxima(config.fdir.gyro.alert_window, o.block_s),
      ftimu::detail::BlockMaxima(config.fdir.mag.alert_window, o.block_s)};
  HealthyRun out;
  SetRun r;
  r.members = job.members;
  r.observe = [&](const AlignedFrames&, const VotedAttitude& v, const FaultTolerantVoter& voter) {
    for (const MonitorEvent& e : voter.events()) {
      const auto k = static_cast<std::size_t>(e.sensor);
      if (k < kTuned.size() && e.from == MonitorState::kNormal && e.to == MonitorState::kAlert)
        ++out.alerts[k];
    }
    const std::int64_t start = voter.automata_start_ns();
    if (start < 0 || v.t_ns < start) return;
    for (std::size_t k = 0; k < kTuned.size(); ++k) {
      const double threshold = part(config.fdir, kTuned[k]).alert_threshold;
      blocks[k].push(v.t_ns, voter.disagreement(kTuned[k]) / threshold);
      if (job.members.size() == 2) out.spread[k] = voter.pair_spread(kTuned[k], 0, 1);
    }
  };
  const SetOutcome so = run_recorded_set(*job.flight, r, config);
  out.false_faults = so.false_faults;
  out.undecidable = so.undecidable;
  out.no_output = so.no_output;
  for (std::size_t k = 0; k < kTuned.size(); ++k) {
    out.maxima[k] = blocks[k].maxima();
    out.largest[k] = blocks[k].largest();
  }
  return out;
}

struct HealthyPass {
  std::array<std::vector<AlarmFigures>, 3> figures;  // per sensor, per set size
  std::array<bool, 3> judged{};
  std::array<std::vector<Vec3>, 3> spreads;  // per sensor, one per pair
  int false_faults = 0, undecidable = 0;
  long no_output = 0;
};

HealthyPass healthy_pass(const std::vector<SetJob>& jobs, const Config& config,
                         const TuneOptions& o) {
  std::vector<HealthyRun> runs(jobs.size());
  run_jobs(o.threads, jobs.size(),
           [&](std::size_t i) { runs[i] = run_healthy(jobs[i], config, o); });
  HealthyPass pass;
  for (std::size_t k = 0; k < kTuned.size(); ++k) {
    for (int size = 2; size <= 3; ++size) {
      AlarmFigures f;
      f.set_size = size;
      std::vector<double> maxima;
      for (std::size_t i = 0; i < jobs.size(); ++i) {
        if (static_cast<int>(jobs[i].members.size()) != size) continue;
        ++f.runs;
        maxima.insert(maxima.end(), runs[i].maxima[k].begin(), runs[i].maxima[k].end());
        f.largest = std::max(f.largest, runs[i].largest[k]);
        f.alerts += runs[i].alerts[k];
      }
      if (f.runs == 0) continue;
      f.hours = static_cast<double>(maxima.size()) * o.block_s / kSecondsPerHour;
      f.fit = ftimu::detail::fit_block_maxima(maxima, o.block_s);
      f.predicted = ftimu::detail::exceedance_per_hour(f.fit, 1.0);
      pass.judged[k] = pass.judged[k] || f.largest > 0.0;
      pass.figures[k].push_back(f);
    }
    for (std::size_t i = 0; i < jobs.size(); ++i)
      if (jobs[i].members.size() == 2) pass.spreads[k].push_back(runs[i].spread[k]);
  }
  for (const HealthyRun& r : runs) {
    pass.false_faults += r.false_faults;
    pass.undecidable += r.undecidable;
    pass.no_output += r.no_output;
  }
  return pass;
}

// The level, over the threshold, that the sustained statistic reaches `per_hour` times
// an hour: the larger of the set sizes' (1 is the target).
double level_for(const std::vector<AlarmFigures>& figures, double per_hour) {
  double level = 0.0;
  for (const AlarmFigures& f : figures)
    if (f.fit.blocks >= kMinBlocks)
      level = std::max(level, ftimu::detail::level_for_rate(f.fit, per_hour));
  return level;
}

// Per axis, the median and the largest of the pairs' learned spreads.
void summarise_spread(const std::vector<Vec3>& spreads, SensorTuning& t) {
  if (spreads.empty()) return;
  for (int a = 0; a < 3; ++a) {
    std::vector<double> v;
    for (const Vec3& s : spreads) v.push_back(s[a]);
    std::sort(v.begin(), v.end());
    t.spread_median[a] = v[v.size() / 2];
    t.spread_max[a] = v.back();
  }
}

// The paper's 45 rows at each of `settings`: each row's fault injected into IMU 2's
// copy of pair 1-2 of every flight at fault_at; [setting][row].
std::vector<std::vector<RowOutcome>> detect_rows(std::span<const RecordedFlight> flights,
                                                 std::span<const Config> settings,
                                                 const TuneOptions& o) {
  const auto rows = sim::paper_fault_rows();
  struct DetectionJob {
    std::size_t row, flight, setting;
  };
  std::vector<DetectionJob> jobs;
  for (std::size_t r = 0; r < rows.size(); ++r)
    for (std::size_t f = 0; f < flights.size(); ++f)
      for (std::size_t c = 0; c < settings.size(); ++c) jobs.push_back({r, f, c});
  std::vector<SetOutcome> outcomes(jobs.size());
  run_jobs(o.threads, jobs.size(), [&](std::size_t i) {
    const DetectionJob& j = jobs[i];
    const RecordedFlight& fl = flights[j.flight];
    SetRun r;
    r.members = {0, 1};
    r.t_fault = fl.t0 + o.fault_at * (fl.t1 - fl.t0);
    r.stop_after = o.detection_limit;
    r.faults.push_back(sim::paper_fault(rows[j.row], 2, r.t_fault));
    outcomes[i] = run_recorded_set(fl, r, settings[j.setting]);
  });
  std::vector<std::vector<RowOutcome>> out(settings.size(), std::vector<RowOutcome>(rows.size()));
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    RowOutcome& d = out[jobs[i].setting][jobs[i].row];
    const SetOutcome& so = outcomes[i];
    ++d.runs;
    if (so.wrong) ++d.wrong;
    if (!so.wrong && so.t_isolated >= 0.0 && so.t_isolated <= o.detection_limit) {
      ++d.isolated;
      d.td_mean += so.t_isolated;
    }
  }
  for (auto& setting : out)
    for (RowOutcome& d : setting)
      if (d.isolated > 0) d.td_mean /= d.isolated;
  return out;
}

std::vector<RowDetection> detection_times(std::span<const RecordedFlight> flights,
                                          const Config& base, const Config& tuned,
                                          const TuneOptions& o) {
  const std::array<Config, 2> settings = {base, tuned};
  const auto by_setting = detect_rows(flights, settings, o);
  const auto rows = sim::paper_fault_rows();
  std::vector<RowDetection> out(rows.size());
  for (std::size_t r = 0; r < rows.size(); ++r) {
    out[r].row = &rows[r];
    out[r].at = {by_setting[0][r], by_setting[1][r]};
  }
  return out;
}

// The detection time against false-alarm rate of each row (TuneOptions::curve): every
// threshold scale at the base factor, its predicted rate from the search.
std::vector<CurvePoint> detection_curve(std::span<const RecordedFlight> flights, const Config& base,
                                        const std::vector<SearchPoint>& search,
                                        const TuneOptions& o) {
  std::vector<Config> settings;
  std::vector<CurvePoint> out;
  for (double scale : o.threshold_scales) {
    settings.push_back(scaled(base, {scale, scale, scale}));
    CurvePoint p;
    p.scale = scale;
    p.predicted.fill(std::numeric_limits<double>::quiet_NaN());
    for (const SearchPoint& sp : search)
      if (sp.factor_scale == 1.0 && sp.scale == scale) p.predicted = sp.predicted;
    out.push_back(p);
  }
  const auto by_setting = detect_rows(flights, settings, o);
  for (std::size_t i = 0; i < out.size(); ++i) out[i].rows = by_setting[i];
  return out;
}

// The search's measure of sensitivity: per automaton, a bias on each axis of IMU 2 of
// pair 1-2 of every flight, at two sizes: the small one of TuneOptions::probe and the
// paper's (its bias rows, sim::paper_fault_rows()). Each counts the time until the fault
// is isolated (the probe's limit where it is not, or where the healthy IMU is blamed),
// plus a tenth of the time until an automaton alerts: its mean over the probes.
constexpr double kAlertWeight = 0.1;

std::array<double, 3> probe_delays(std::span<const RecordedFlight> flights, const Config& config,
                                   const TuneOptions& o) {
  std::vector<std::pair<std::size_t, sim::FaultSpec>> probes;  // automaton, fault
  for (const sim::PaperFaultRow& row : sim::paper_fault_rows()) {
    if (row.type != sim::FaultType::bias) continue;
    const auto k = static_cast<std::size_t>(row.sensor);
    sim::FaultSpec paper = sim::paper_fault(row, 2, 0.0);
    sim::FaultSpec small = paper;
    small.value = o.probe[k];
    probes.emplace_back(k, small);
    probes.emplace_back(k, paper);
  }
  std::vector<std::pair<std::size_t, std::size_t>> jobs;  // probe, flight
  for (std::size_t p = 0; p < probes.size(); ++p)
    for (std::size_t f = 0; f < flights.size(); ++f) jobs.emplace_back(p, f);
  std::vector<double> delay(jobs.size(), o.probe_limit);
  run_jobs(o.threads, jobs.size(), [&](std::size_t i) {
    const RecordedFlight& fl = flights[jobs[i].second];
    SetRun r;
    r.members = {0, 1};
    r.t_fault = fl.t0 + o.fault_at * (fl.t1 - fl.t0);
    r.stop_after = o.probe_limit;
    sim::FaultSpec f = probes[jobs[i].first].second;
    f.t_start = r.t_fault;
    r.faults.push_back(f);
    const SetOutcome so = run_recorded_set(fl, r, config);
    const double alert = so.t_alert >= 0.0 ? std::min(so.t_alert, o.probe_limit) : o.probe_limit;
    const double isolated =
        so.t_isolated >= 0.0 && !so.wrong ? std::min(so.t_isolated, o.probe_limit) : o.probe_limit;
    delay[i] = isolated + kAlertWeight * alert;
  });
  std::array<double, 3> mean{};
  std::array<int, 3> n{};
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    const std::size_t k = probes[jobs[i].first].first;
    mean[k] += delay[i];
    ++n[k];
  }
  for (std::size_t k = 0; k < kTuned.size(); ++k)
    if (n[k] > 0) mean[k] /= n[k];
  return mean;
}

}  // namespace

std::vector<double> scale_grid(double smallest, double largest) {
  std::vector<double> out;
  const int lo = static_cast<int>(std::floor(2.0 * std::log2(smallest) + 1e-9));
  const int hi = static_cast<int>(std::ceil(2.0 * std::log2(largest) - 1e-9));
  for (int i = lo; i <= hi; ++i) out.push_back(std::exp2(0.5 * i));
  return out;
}

TuneResult tune_thresholds(std::span<const RecordedFlight> flights, const Config& base,
                           const TuneOptions& o) {
  if (!(o.per_hour > 0.0)) throw std::invalid_argument("the false-alarm rate must be > 0 per hour");
  if (!(o.block_s > 0.0)) throw std::invalid_argument("the block length must be > 0 s");
  if (o.threshold_scales.empty() || o.factor_scales.empty())
    throw std::invalid_argument("no scale to try");
  std::vector<SetJob> jobs;
  for (const RecordedFlight& fl : flights) {
    const int n = static_cast<int>(fl.imus.size());
    for (int size = 2; size <= std::min(n, 3); ++size)
      for (const std::vector<int>& set : imu_sets(n, size)) jobs.push_back({&fl, set});
  }
  if (jobs.empty()) throw std::runtime_error("no flight with two IMUs or more");

  TuneResult result;
  result.flights = static_cast<int>(flights.size());
  const HealthyPass at_base = healthy_pass(jobs, base, o);
  ++result.replays;
  for (const AlarmFigures& f : at_base.figures[0])
    if (f.fit.blocks < kMinBlocks)
      throw std::runtime_error("the logs give " + std::to_string(f.fit.blocks) + " blocks of " +
                               std::to_string(o.block_s) + " s for sets of " +
                               std::to_string(f.set_size) + " IMUs after start-up: at least " +
                               std::to_string(kMinBlocks) +
                               " are needed to fit the statistic's tail (longer or more flights)");
  for (std::size_t k = 0; k < kTuned.size(); ++k) {
    SensorTuning& t = result.sensors[k];
    t.sensor = kTuned[k];
    t.base_alert = part(base.fdir, kTuned[k]).alert_threshold;
    t.base_clear = part(base.fdir, kTuned[k]).clear_threshold;
    t.base = at_base.figures[k];
    t.judged = at_base.judged[k];
  }
  result.false_faults[0] = at_base.false_faults;
  result.undecidable[0] = at_base.undecidable;
  result.no_output[0] = at_base.no_output;

  // The search (Neyman-Pearson: the most sensitive setting whose false-alarm rate is
  // the target's). For each spread factor, every threshold scale of the grid is replayed:
  // each automaton's level for the rate (fault-free) and its probes' mean delay to
  // isolation (probe_delays). The statistic over its threshold is not inverse to the
  // threshold (where the learned spread weighs an axis down the factor sets its level, and
  // the learned spreads, lever arms and offsets are learned under gates the thresholds
  // set), so nothing is extrapolated between replays. Per automaton, of the scales that
  // meet the rate (and are at least min_scale), the one with the shortest delay (of equal ones, the
  // nearest the base) is taken; a lower threshold is not always more sensitive, since the part
  // tolerance (relative_threshold) is then subtracted from a weighed-down difference.
  // Of the factors, the one at which every automaton meets the rate with the smallest
  // summed delay; if none, the one with the lowest worst level, and the report says so.
  const std::size_t n_scales = o.threshold_scales.size();
  auto allowed = [&](std::size_t i) { return o.threshold_scales[i] >= o.min_scale * (1.0 - 1e-9); };
  struct Choice {
    double factor_scale = 1.0;
    std::array<double, 3> scale{1.0, 1.0, 1.0};
    double worst = 1e300;  // the largest level over the automata
    double delay = 1e300;  // summed mean delays
  } best;
  for (double factor_scale : o.factor_scales) {
    std::array<std::vector<double>, 3> levels, delays;
    for (double scale : o.threshold_scales) {
      Config c = scaled(base, {scale, scale, scale});
      c.fdir.spread.factor = base.fdir.spread.factor * factor_scale;
      const HealthyPass pass = healthy_pass(jobs, c, o);
      const std::array<double, 3> d = probe_delays(flights, c, o);
      ++result.replays;
      SearchPoint point;
      point.factor_scale = factor_scale;
      point.scale = scale;
      point.delay = d;
      for (std::size_t k = 0; k < kTuned.size(); ++k) {
        levels[k].push_back(level_for(pass.figures[k], o.per_hour));
        delays[k].push_back(d[k]);
        for (const AlarmFigures& f : pass.figures[k])
          point.predicted[k] = std::max(point.predicted[k], f.predicted);
      }
      result.search.push_back(point);
    }
    Choice here;
    here.factor_scale = factor_scale;
    here.worst = 0.0;
    here.delay = 0.0;
    for (std::size_t k = 0; k < kTuned.size(); ++k) {
      if (!result.sensors[k].judged) continue;
      std::size_t pick = n_scales;
      for (std::size_t i = 0; i < n_scales; ++i)
        if (allowed(i) && (pick == n_scales || levels[k][i] < levels[k][pick])) pick = i;
      if (pick == n_scales)
        throw std::invalid_argument("no threshold scale at or above the minimum");
      bool met = false;
      for (std::size_t i = 0; i < n_scales; ++i) {
        if (!allowed(i) || levels[k][i] > 1.0) continue;
        // Of equal delays (the probes tell them apart no better), the one nearest the
        // base: a threshold moves only as far as the data asks.
        const double tie = 1e-3 * delays[k][pick];
        const bool nearer = std::abs(std::log(o.threshold_scales[i])) <
                            std::abs(std::log(o.threshold_scales[pick]));
        if (!met || delays[k][i] < delays[k][pick] - tie ||
            (delays[k][i] <= delays[k][pick] + tie && nearer))
          pick = i;
        met = true;
      }
      here.scale[k] = o.threshold_scales[pick];
      here.worst = std::max(here.worst, levels[k][pick]);
      here.delay += delays[k][pick];
    }
    const bool all_met = here.worst <= 1.0;
    const bool best_met = best.worst <= 1.0;
    if ((all_met && (!best_met || here.delay < best.delay)) ||
        (!all_met && !best_met && here.worst < best.worst))
      best = here;
  }

  result.tuned = scaled(base, best.scale);
  result.tuned.fdir.spread.factor = base.fdir.spread.factor * best.factor_scale;
  result.factor_scale = best.factor_scale;
  // The chosen setting replayed once more: its figures are the report's.
  const HealthyPass pass = healthy_pass(jobs, result.tuned, o);
  ++result.replays;
  for (std::size_t k = 0; k < kTuned.size(); ++k) {
    SensorTuning& t = result.sensors[k];
    t.scale = best.scale[k];
    t.alert = part(result.tuned.fdir, kTuned[k]).alert_threshold;
    t.clear = part(result.tuned.fdir, kTuned[k]).clear_threshold;
    t.tuned = pass.figures[k];
    t.met = !t.judged || level_for(t.tuned, o.per_hour) <= 1.0;
    summarise_spread(pass.spreads[k], t);
  }
  result.false_faults[1] = pass.false_faults;
  result.undecidable[1] = pass.undecidable;
  result.no_output[1] = pass.no_output;
  if (o.detection) result.detection = detection_times(flights, base, result.tuned, o);
  if (o.curve) result.curve = detection_curve(flights, base, result.search, o);
  return result;
}

}  // namespace ftimu::io
