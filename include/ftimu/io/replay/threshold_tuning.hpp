// ftimu-tune's work (issue 18, item 2): the detection thresholds of the three automata
// for a chosen false-alarm rate, from fault-free multi-IMU logs of the user's own
// vehicle, run through the same core as ftimu-replay and ftimud (recorded_flight.hpp).
//
// What is tuned: per automaton, alert_threshold (δ_Z1) and clear_threshold (δ_Z2),
// scaled together (their ratio, the hysteresis, is kept), and spread.factor, the number
// of its own healthy σ an axis may move (healthy_spread.hpp). The floors set the rate
// of a quiet axis, the factor that of a vibrating one. The isolation thresholds (δ_Z3,
// δ_Z4) and everything else keep the base configuration's values: an alert is what a
// false alarm is, and isolation follows only an alert.
//
// How: every pair (and, with three IMUs or more, every triple) of each flight is
// replayed fault-free. Each automaton's disagreement over its alert threshold, held for
// its alert window, is the statistic whose tail gives the rate (alarm_rate.hpp: block
// maxima, a Gumbel law); the larger of the pairs' and triples' levels counts, so that
// the rate holds for both votes. The statistic over its threshold is not inverse to the
// threshold (the learned spreads, the lever arms and the offsets are learned under
// gates the thresholds set), so a grid of scales is replayed. A threshold that never
// alarms meets any rate and detects nothing: of the settings that meet the rate, the
// most sensitive is taken (the shortest delay to isolate biases injected into one IMU's
// copy), the Neyman-Pearson choice.
#pragma once

#include <array>
#include <span>
#include <string>
#include <vector>

#include "ftimu/core/config/config.hpp"
#include "ftimu/core/fdir/alarm_rate.hpp"
#include "ftimu/io/replay/recorded_flight.hpp"
#include "ftimu/sim/paper_faults.hpp"

namespace ftimu::io {

// The scales tried, each a factor on the base configuration's value: 2^(i/2).
std::vector<double> scale_grid(double smallest, double largest);

struct TuneOptions {
  double per_hour = 0.01;  // false alarms (Normal → Alert) per hour of one set's flight
  double block_s = 5.0;    // s per block of the block maxima
  // The alert/clear scales tried (on the base thresholds) and the spread factor's.
  std::vector<double> threshold_scales = scale_grid(0.5, 8.0);
  std::vector<double> factor_scales = {1.0, 1.4142135623730951, 2.0, 4.0};
  // The smallest scale that may be written. Scales below it are replayed for the report's
  // curve but not chosen: the base thresholds hold on data they were not tuned on (900
  // simulated flights, the real recordings), and an hour of one vehicle's logs does not
  // show that lower ones would. Tuned on 20 simulated flights, the accelerometer's floor
  // halved alerted on other simulated vehicles at 0.01 per hour predicted
  // (docs/FDIR.md, "Thresholds for a false-alarm rate").
  double min_scale = 1.0;
  // The search's probes: a bias on each axis of one IMU, per automaton, at the paper's
  // size and at this small one (accel in g as CONVENTIONS.md, gyro rad/s, mag |M_E|: the
  // small faults of issue 18, 0.5 m/s² and 0.1 rad/s, and the magnetometer's alert
  // threshold). Sensitivity is their mean delay to isolation (plus a tenth of that to an
  // alert), each at most probe_limit s.
  std::array<double, 3> probe = {0.5 / 9.80665, 0.1, 0.1};
  double probe_limit = 5.0;
  int threads = 1;
  bool detection = true;        // the paper's 45 rows injected, at base and tuned thresholds
  double fault_at = 0.5;        // where in each flight they start (fraction of its span)
  double detection_limit = 10;  // s after the fault a run stops; an isolation counts within
  // The paper's 45 rows at every threshold scale (at the base factor): the detection time
  // against false-alarm rate of each (issue 18, item 3), TuneResult::curve.
  bool curve = false;
};

// One set size's figures of one automaton at one setting.
struct AlarmFigures {
  int set_size = 0;  // 2: pairs (duplex), 3: triples (triplex-ukf)
  int runs = 0;
  double hours = 0.0;            // of judged flight (after start-up), all runs
  ftimu::detail::GumbelFit fit;  // of the sustained statistic over its threshold
  double predicted = 0.0;        // alarms per hour at the threshold (the fit)
  double largest = 0.0;          // the largest sustained statistic over its threshold
  int alerts = 0;                // Normal → Alert transitions that happened
};

struct SensorTuning {
  Sensor sensor = Sensor::kAccel;
  double base_alert = 0.0, base_clear = 0.0;  // the base configuration's
  double alert = 0.0, clear = 0.0;            // the tuned ones
  double scale = 1.0;                         // tuned / base
  bool judged = false;  // the statistic moved on some set (a magnetometer-less pair: no)
  bool met = false;     // the rate's level at or below the threshold, every set size
  std::vector<AlarmFigures> base, tuned;  // per set size
  // The healthy spread the monitor learned of the pairs' difference (rms per axis, at the
  // end of each healthy pair's flight, tuned setting): median and largest over the pairs.
  Vec3 spread_median = Vec3::Zero(), spread_max = Vec3::Zero();
};

// One of the paper's rows at one setting.
struct RowOutcome {
  int runs = 0;
  int isolated = 0;      // on the right IMU within the limit, no healthy IMU declared
  double td_mean = 0.0;  // s, mean over those isolated
  int wrong = 0;         // runs where a healthy IMU was declared faulty
};

struct RowDetection {
  const sim::PaperFaultRow* row = nullptr;
  std::array<RowOutcome, 2> at;  // [0] the base setting, [1] the tuned one
};

// One setting the search replayed: per automaton, the false alarms per hour it predicts
// (the worse of pairs and triples) and the probes' mean delay. Together, the detection
// time against false-alarm rate of each automaton on the vehicle's own logs.
struct SearchPoint {
  double factor_scale = 1.0, scale = 1.0;
  std::array<double, 3> predicted{};  // alarms per hour at the threshold
  std::array<double, 3> delay{};      // s, probe_delays()
};

// The paper's rows at one threshold scale of the curve (the base factor).
struct CurvePoint {
  double scale = 1.0;
  std::array<double, 3> predicted{};  // alarms per hour per automaton (the search's)
  std::vector<RowOutcome> rows;       // sim::paper_fault_rows() order
};

struct TuneResult {
  Config tuned;
  std::array<SensorTuning, 3> sensors;  // accel, gyro, mag
  int flights = 0;
  int replays = 0;                    // of every set, the search's and the two reported
  double factor_scale = 1.0;          // spread.factor tuned / base
  std::array<int, 2> false_faults{};  // healthy runs, [0] base, [1] tuned
  std::array<int, 2> undecidable{};
  std::array<long, 2> no_output{};
  std::vector<RowDetection> detection;  // empty without TuneOptions::detection
  std::vector<SearchPoint> search;
  std::vector<CurvePoint> curve;  // empty without TuneOptions::curve
};

// TuneResult::curve as CSV: one line per threshold scale and row (the columns are named
// in its header), for tools/plot_tune_curve.py.
std::string tune_curve_csv(const TuneResult& result);

// Throws std::runtime_error when the flights are too short to fit (fewer than 10 blocks
// of a set size judged), std::invalid_argument for options out of their range.
TuneResult tune_thresholds(std::span<const RecordedFlight> flights, const Config& base,
                           const TuneOptions& options);

// The `fdir:` section of a configuration file with the tuned values (every key, with its
// unit, range and meaning), after `header` (comment lines).
std::string tuned_fdir_yaml(const TuneResult& result, const std::string& header);
// The markdown report: the data, the healthy spread, the thresholds and their rates, the
// margin, and the detection times of the paper's rows at base and tuned thresholds.
std::string tune_report(const TuneResult& result, const TuneOptions& options);

}  // namespace ftimu::io
