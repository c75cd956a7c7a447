// ftimu-tune's outputs: the tuned `fdir:` section and the report (threshold_tuning.hpp).
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <sstream>

#include "ftimu/io/formats/config_reference.hpp"
#include "ftimu/io/replay/threshold_tuning.hpp"

namespace ftimu::io {

namespace {

std::string printf_text(const char* format, ...) __attribute__((format(printf, 1, 2)));
std::string printf_text(const char* format, ...) {
  char buf[512];
  va_list args;
  va_start(args, format);
  std::vsnprintf(buf, sizeof buf, format, args);
  va_end(args);
  return buf;
}

const char* unit_of(Sensor s) {
  return s == Sensor::kAccel ? "m/s²" : s == Sensor::kGyro ? "rad/s" : "|M_E|";
}

const AlarmFigures* of_size(const std::vector<AlarmFigures>& v, int size) {
  for (const AlarmFigures& f : v)
    if (f.set_size == size) return &f;
  return nullptr;
}

// "1.2e-05" for a rate: the report shows the orders of magnitude the fit gives.
std::string rate_text(double per_hour) {
  // Far beyond the data the law's tail is a formula, not a figure.
  if (per_hour < 1e-6) return "< 1e-6";
  return printf_text("%.2g", per_hour);
}

}  // namespace

std::string tuned_fdir_yaml(const TuneResult& result, const std::string& header) {
  const std::string all = detail::config_yaml(result.tuned, false, "");
  std::istringstream in(all);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  std::size_t begin = 0;
  while (begin < lines.size() && lines[begin] != "fdir:") ++begin;
  // The section's own comment block above its key, back to the blank line.
  std::size_t first = begin;
  while (first > 0 && !lines[first - 1].empty() && lines[first - 1][0] == '#') --first;
  std::size_t end = begin + 1;
  while (end < lines.size() && (lines[end].empty() || lines[end][0] == ' ')) ++end;
  // The next section's comment block and the blank line before it are not ours.
  while (end > begin + 1 && (lines[end - 1].empty() || lines[end - 1][0] == '#')) --end;
  std::string out = header;
  for (std::size_t i = first; i < end; ++i) out += lines[i] + "\n";
  return out;
}

std::string tune_report(const TuneResult& r, const TuneOptions& o) {
  std::string s = "# ftimu-tune report\n\n";
  const AlarmFigures* pairs = of_size(r.sensors[0].base, 2);
  const AlarmFigures* triples = of_size(r.sensors[0].base, 3);
  s += printf_text(
      "Target: %g false alarms (an automaton's Normal → Alert) per hour of one set's flight. "
      "%d flight(s); judged after start-up: %.2f h of pairs (%d runs)",
      o.per_hour, r.flights, pairs ? pairs->hours : 0.0, pairs ? pairs->runs : 0);
  if (triples) s += printf_text(", %.2f h of triples (%d runs)", triples->hours, triples->runs);
  s += printf_text(". Blocks of %g s; %d replays of every set. spread.factor %g → %g.", o.block_s,
                   r.replays, r.tuned.fdir.spread.factor / r.factor_scale,
                   r.tuned.fdir.spread.factor);
  if (o.min_scale > 0.0)
    s += printf_text(
        " Thresholds below ×%g of the base are replayed for the curve, not written "
        "(`--allow-lower`).",
        o.min_scale);
  s += "\n\n";
  const double data_hours = pairs ? pairs->hours : 0.0;
  s += printf_text(
      "The rate is extrapolated: one alarm in %.3g h is quoted from %.2f h of data (×%.3g), "
      "through the Gumbel law of the sustained statistic's block maxima "
      "(include/ftimu/core/fdir/alarm_rate.hpp). The alarms that really happened on these logs "
      "are counted beside it. Logs of every kind of flight the vehicle makes (ground, hover, "
      "manoeuvres, wind) make the tail; a kind missing here is not covered.\n\n",
      1.0 / o.per_hour, data_hours, data_hours > 0.0 ? 1.0 / o.per_hour / data_hours : 0.0);

  s += "## Healthy spread (what the monitor learned of each pair's difference)\n\n";
  s += "RMS per axis at the end of each fault-free pair's flight, at the tuned thresholds: the "
       "median and the largest over the pairs. An axis above alert / spread.factor is judged "
       "against its own spread (healthy_spread.hpp), below it against the threshold.\n\n";
  s += "| automaton | unit | median x | y | z | largest x | y | z | alert / factor |\n";
  s += "| --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
  const double factor = r.tuned.fdir.spread.factor;
  for (const SensorTuning& t : r.sensors)
    s += printf_text("| %s | %s | %.3g | %.3g | %.3g | %.3g | %.3g | %.3g | %s |\n",
                     to_string(t.sensor), unit_of(t.sensor), t.spread_median.x(),
                     t.spread_median.y(), t.spread_median.z(), t.spread_max.x(), t.spread_max.y(),
                     t.spread_max.z(),
                     factor > 0.0 ? printf_text("%.3g", t.alert / factor).c_str() : "(off)");

  s += "\n## Thresholds\n\n";
  s += "alert_threshold (δ_Z1) and clear_threshold (δ_Z2) scaled together; the isolation "
       "thresholds are the base configuration's. *Predicted*: alarms per hour at the threshold "
       "from the fit; *seen*: Normal → Alert transitions on these logs; *margin*: the threshold "
       "over the largest sustained healthy statistic seen (> 1: never reached).\n\n";
  s += "| automaton | alert base → tuned | clear base → tuned | scale | set | predicted /h base → "
       "tuned | seen base → tuned | margin tuned |\n";
  s += "| --- | --- | --- | --- | --- | --- | --- | --- |\n";
  for (const SensorTuning& t : r.sensors) {
    std::string note;
    if (!t.judged)
      note = " (never judged: no data)";
    else if (!t.met)
      note = " (rate not met)";
    for (int size = 2; size <= 3; ++size) {
      const AlarmFigures* b = of_size(t.base, size);
      const AlarmFigures* n = of_size(t.tuned, size);
      if (!b || !n) continue;
      s += printf_text(
          "| %s | %.4g → %.4g %s | %.4g → %.4g | %.3g%s | %s | %s → %s | %d → %d | %s |\n",
          to_string(t.sensor), t.base_alert, t.alert, unit_of(t.sensor), t.base_clear, t.clear,
          t.scale, note.c_str(), size == 2 ? "pairs" : "triples", rate_text(b->predicted).c_str(),
          rate_text(n->predicted).c_str(), b->alerts, n->alerts,
          n->largest > 0.0 ? printf_text("%.2f", 1.0 / n->largest).c_str() : "-");
    }
  }
  s += printf_text(
      "\nFault-free runs, base → tuned: %d → %d transitions into Fault, %d → %d into "
      "Undecidable, %ld → %ld sets of no valid output.\n",
      r.false_faults[0], r.false_faults[1], r.undecidable[0], r.undecidable[1], r.no_output[0],
      r.no_output[1]);

  if (r.search.size() > 1) {
    s += "\n## Detection time against false-alarm rate (the search)\n\n"
         "Every setting replayed: alert and clear thresholds × scale, spread.factor × factor "
         "scale; per automaton the false alarms per hour predicted (the worse of pairs and "
         "triples) and the probes' mean delay (s to isolation plus a tenth of that to an "
         "alert, at most the probe limit: a bias on each axis of IMU 2 of pair 1-2, at the "
         "paper's size and a small one). **Bold**: the setting written.\n\n";
    s += "| factor × | scale | accel /h | accel delay | gyro /h | gyro delay | mag /h | mag delay "
         "|\n";
    s += "| --- | --- | --- | --- | --- | --- | --- | --- |\n";
    for (const SearchPoint& p : r.search) {
      std::string cells;
      for (std::size_t k = 0; k < 3; ++k) {
        const bool chosen = std::abs(p.factor_scale - r.factor_scale) < 1e-9 &&
                            std::abs(p.scale - r.sensors[k].scale) < 1e-9;
        const char* b = chosen ? "**" : "";
        cells += printf_text(" %s%s%s | %s%.2f%s |", b, rate_text(p.predicted[k]).c_str(), b, b,
                             p.delay[k], b);
      }
      s += printf_text("| %.3g | %.3g |%s\n", p.factor_scale, p.scale, cells.c_str());
    }
  }

  if (!r.detection.empty()) {
    s += printf_text(
        "\n## Detection times expected (the paper's 45 rows)\n\n"
        "Each row's fault injected into IMU 2's copy of pair 1-2 of every flight at %g of its "
        "span; *isolated*: on the right IMU within %g s with no healthy IMU declared; t_d the "
        "mean time to isolation of those. The paper's figure is its mean t_d on its own "
        "(simulated) data.\n\n",
        o.fault_at, o.detection_limit);
    s += "| row | fault | paper t_d | base: isolated | base: t_d | tuned: isolated | tuned: t_d | "
         "healthy declared base → tuned |\n";
    s += "| --- | --- | --- | --- | --- | --- | --- | --- |\n";
    for (const RowDetection& d : r.detection) {
      auto td = [](const RowOutcome& x) {
        return x.isolated > 0 ? printf_text("%.3f", x.td_mean) : std::string("-");
      };
      const RowOutcome &base = d.at[0], &tuned = d.at[1];
      s += printf_text("| %s | %s%s | %.3f | %d/%d | %s | %d/%d | %s | %d → %d |\n", d.row->symbol,
                       d.row->label,
                       d.row->value != 0.0 ? printf_text(" %g", d.row->value).c_str() : "",
                       d.row->paper_td, base.isolated, base.runs, td(base).c_str(), tuned.isolated,
                       tuned.runs, td(tuned).c_str(), base.wrong, tuned.wrong);
    }
  }
  return s;
}

std::string tune_curve_csv(const TuneResult& r) {
  std::string s =
      "scale,sensor,symbol,fault,value,alarms_per_hour,runs,isolated,td_mean,wrong,paper_td\n";
  const auto rows = sim::paper_fault_rows();
  for (const CurvePoint& p : r.curve)
    for (std::size_t i = 0; i < rows.size() && i < p.rows.size(); ++i) {
      const RowOutcome& o = p.rows[i];
      const double rate = p.predicted[static_cast<std::size_t>(rows[i].sensor)];
      s += printf_text("%.6g,%s,%s,%s,%g,%.6g,%d,%d,%.6g,%d,%.3f\n", p.scale,
                       to_string(rows[i].sensor), rows[i].symbol, rows[i].label, rows[i].value,
                       rate, o.runs, o.isolated, o.td_mean, o.wrong, rows[i].paper_td);
    }
  return s;
}

}  // namespace ftimu::io
