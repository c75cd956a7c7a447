// ftimu-tune (threshold_tuning.hpp, tools/ftimu-tune): thresholds for a false-alarm rate
// from fault-free logs of the vehicle, on two real four-IMU flights (tests/data/README.md:
// Xsens DOTs on a DJI Phantom 4, CC BY 4.0). Small grids keep each case to seconds.
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "ftimu/io/formats/config_loader.hpp"
#include "ftimu/io/replay/evaluation.hpp"
#include "ftimu/io/replay/threshold_tuning.hpp"
#include "process.hpp"
#include "temp_dir.hpp"

using namespace ftimu;
using ftimu::test::slurp;
using ftimu::test::TempDir;

namespace {

std::string flight_dir(const std::string& name) {
  return io::default_data_dir() + "/ansfl-mimu/" + name;
}

std::vector<io::RecordedFlight> flights(std::initializer_list<const char*> names) {
  std::vector<io::RecordedFlight> out;
  for (const char* n : names) out.push_back(io::load_recorded_flight(flight_dir(n), n));
  return out;
}

io::TuneOptions small_search() {
  io::TuneOptions o;
  o.threshold_scales = {1.0, 2.0};
  o.factor_scales = {1.0};
  o.threads = 2;
  o.detection = false;
  return o;
}

struct Run {
  int status;
  std::string err;
};

Run tune_tool(const std::vector<std::string>& args) {
  TempDir logs;
  const std::string out = logs.file("stdout");
  const int status =
      ftimu::test::wait_exit(ftimu::test::spawn(ftimu::test::tool_path("ftimu-tune"), args, out));
  return {status, slurp(out + ".err")};
}

}  // namespace

TEST_CASE(
    "ftimu-tune's thresholds meet the rate on the logs they came from, and its file reads "
    "back as them",
    "[tune]") {
  const auto fl = flights({"horizontal/path_1"});
  io::TuneOptions o;  // the whole default search
  o.threads = 2;
  const io::TuneResult r = io::tune_thresholds(fl, Config{}, o);
  for (const io::SensorTuning& t : r.sensors) {
    INFO(to_string(t.sensor));
    if (!t.judged) continue;
    CHECK(t.met);
    CHECK(t.alert == Approx(t.base_alert * t.scale));
    CHECK(t.clear / t.alert == Approx(t.base_clear / t.base_alert));  // the hysteresis kept
    for (const io::AlarmFigures& f : t.tuned) CHECK(f.predicted <= o.per_hour);
  }
  CHECK(r.false_faults[1] == 0);
  CHECK(r.undecidable[1] == 0);
  CHECK(r.no_output[1] == 0);
  // The paper's 45 rows, each on pair 1-2 of the flight at both settings.
  REQUIRE(r.detection.size() == 45);
  for (const io::RowDetection& d : r.detection) CHECK(d.at[0].runs == 1);

  const std::string yaml = io::tuned_fdir_yaml(r, "# tuned\n");
  CHECK(yaml.rfind("# tuned\n", 0) == 0);
  CHECK(yaml.find("\nfdir:\n") != std::string::npos);
  CHECK(yaml.find("\ndaemon:") == std::string::npos);
  CHECK(yaml.find("\nfilter:") == std::string::npos);
  const Config back = io::load_config_text(yaml, "tuned.yaml");
  CHECK(back.fdir == r.tuned.fdir);

  const std::string report = io::tune_report(r, o);
  CHECK_THAT(report, Catch::Contains("## Healthy spread") && Catch::Contains("## Thresholds") &&
                         Catch::Contains("| Ω_r | fast drift 1 |"));
}

TEST_CASE("a false-alarm rate the logs cannot give is reported as not met", "[tune]") {
  const auto fl = flights({"horizontal/path_1"});
  io::TuneOptions o = small_search();
  o.threshold_scales = {1.0};
  o.per_hour = 1e-300;  // one alarm in 1e300 hours: no threshold of the grid gives that
  const io::TuneResult r = io::tune_thresholds(fl, Config{}, o);
  bool any_unmet = false;
  for (const io::SensorTuning& t : r.sensors) any_unmet = any_unmet || (t.judged && !t.met);
  CHECK(any_unmet);
  CHECK_THAT(io::tune_report(r, o), Catch::Contains("(rate not met)"));
}

TEST_CASE("logs too short to fit a tail are refused, saying what is missing", "[tune]") {
  auto fl = flights({"horizontal/path_1"});
  for (auto& log : fl[0].imus) log.resize(std::min<std::size_t>(log.size(), 120 * 8));  // 8 s
  CHECK_THROWS_WITH(io::tune_thresholds(fl, Config{}, small_search()),
                    Catch::Contains("blocks of 5") && Catch::Contains("at least 10"));
}

TEST_CASE("the search's replays scale alert and clear thresholds, the factor, and nothing else",
          "[tune]") {
  const auto fl = flights({"horizontal/path_1"});
  io::TuneOptions o = small_search();
  o.threshold_scales = {2.0};
  o.factor_scales = {2.0};
  const io::TuneResult r = io::tune_thresholds(fl, Config{}, o);
  FdirConfig expected = Config{}.fdir;
  for (SensorFdirConfig* p :
       {&expected.accel, &expected.gyro, static_cast<SensorFdirConfig*>(&expected.mag)}) {
    p->alert_threshold *= 2.0;
    p->clear_threshold *= 2.0;
  }
  expected.spread.factor *= 2.0;
  // A sensor never judged (no pair moved its statistic) keeps its base thresholds.
  for (const io::SensorTuning& t : r.sensors)
    if (!t.judged) {
      SensorFdirConfig& p = t.sensor == Sensor::kAccel  ? expected.accel
                            : t.sensor == Sensor::kGyro ? expected.gyro
                                                        : expected.mag;
      p.alert_threshold = t.base_alert;
      p.clear_threshold = t.base_clear;
    }
  CHECK(r.tuned.fdir == expected);
  CHECK(r.tuned.filter == Config{}.filter);
  CHECK(r.tuned.pairing == Config{}.pairing);
}

TEST_CASE("ftimu-tune names an argument that is no flight, and refuses to write over a log",
          "[tune]") {
  TempDir dir;
  const Run missing = tune_tool({dir.file("nothing-here")});
  CHECK(missing.status == 1);
  CHECK_THAT(missing.err, Catch::Contains(dir.file("nothing-here")) &&
                              Catch::Contains("neither a folder nor IMU logs"));
  const std::string a = flight_dir("horizontal/path_1") + "/imu1.csv.gz";
  const std::string b = flight_dir("horizontal/path_1") + "/imu2.csv.gz";
  const Run over = tune_tool({"--out", b, a + "," + b});
  CHECK(over.status == 64);
  CHECK_THAT(over.err, Catch::Contains("--out") && Catch::Contains("same file"));
  const Run none = tune_tool({});
  CHECK(none.status == 64);
  CHECK_THAT(none.err, Catch::Contains("no FLIGHT given"));
}

TEST_CASE("thresholds below the base are replayed for the curve but written only when allowed",
          "[tune]") {
  const auto fl = flights({"horizontal/path_1"});
  io::TuneOptions o = small_search();
  o.threshold_scales = {0.5, 1.0};
  o.per_hour = 1e6;  // any setting meets it: the most sensitive is chosen
  const io::TuneResult kept = io::tune_thresholds(fl, Config{}, o);
  REQUIRE(kept.search.size() == 2);
  for (const io::SensorTuning& t : kept.sensors) CHECK(t.scale >= 1.0);
  o.min_scale = 0.0;
  const io::TuneResult lowered = io::tune_thresholds(fl, Config{}, o);
  // On this flight the halved accelerometer floor isolates the probes sooner (the search's
  // own figures say so), so with lower thresholds allowed it is the one written.
  const auto& at_half = lowered.search[0].delay;
  const auto& at_one = lowered.search[1].delay;
  bool half_better = false;  // else the first half of this case proves nothing
  for (std::size_t k = 0; k < 3; ++k)
    half_better = half_better || (lowered.sensors[k].judged && at_half[k] < at_one[k] * 0.999);
  REQUIRE(half_better);
  for (std::size_t k = 0; k < 3; ++k) {
    INFO(k);
    if (!lowered.sensors[k].judged) continue;
    if (at_half[k] < at_one[k] * (1.0 - 1e-3)) CHECK(lowered.sensors[k].scale == 0.5);
    if (at_one[k] <= at_half[k] * (1.0 + 1e-3)) CHECK(lowered.sensors[k].scale == 1.0);
  }
}

TEST_CASE("the curve holds the paper's rows at every scale, the base's as the report's own",
          "[tune]") {
  const auto fl = flights({"horizontal/path_1"});
  io::TuneOptions o = small_search();
  o.detection = true;
  o.curve = true;
  const io::TuneResult r = io::tune_thresholds(fl, Config{}, o);
  REQUIRE(r.curve.size() == 2);
  for (const io::CurvePoint& p : r.curve) REQUIRE(p.rows.size() == 45);
  // At scale 1 (the base factor too) the rows are the base column of the detection table.
  const io::CurvePoint& at_base = r.curve[0].scale == 1.0 ? r.curve[0] : r.curve[1];
  REQUIRE(at_base.scale == 1.0);
  for (std::size_t i = 0; i < 45; ++i) {
    INFO(r.detection[i].row->symbol << " " << r.detection[i].row->label);
    CHECK(at_base.rows[i].isolated == r.detection[i].at[0].isolated);
    CHECK(at_base.rows[i].td_mean == r.detection[i].at[0].td_mean);
  }
  // Each point's rates are the search's at that scale.
  for (const io::CurvePoint& p : r.curve)
    for (const io::SearchPoint& s : r.search)
      if (s.factor_scale == 1.0 && s.scale == p.scale) CHECK(p.predicted == s.predicted);
  const std::string csv = io::tune_curve_csv(r);
  CHECK(std::count(csv.begin(), csv.end(), '\n') == 1 + 2 * 45);
  CHECK(csv.rfind("scale,sensor,symbol,fault,value,alarms_per_hour,", 0) == 0);
}

TEST_CASE("ftimu-tune writes the section, the report and the curve it is asked for", "[tune]") {
  TempDir dir;
  const Run r = tune_tool({"--max-scale", "1", "--no-detection", "--threads", "2", "--out",
                           dir.file("fdir.yaml"), "--report", dir.file("tune.md"), "--curve",
                           dir.file("curve.csv"), flight_dir("horizontal/path_1")});
  REQUIRE(r.status == 0);
  CHECK_THAT(r.err, Catch::Contains("ftimu-tune: accel alert_threshold") &&
                        Catch::Contains("spread.factor"));
  const Config tuned = io::load_config(dir.file("fdir.yaml"));
  CHECK(tuned.filter == Config{}.filter);
  CHECK_THAT(slurp(dir.file("tune.md")), Catch::Contains("# ftimu-tune report"));
  const std::string csv = slurp(dir.file("curve.csv"));
  CHECK(std::count(csv.begin(), csv.end(), '\n') == 1 + 45);  // one scale: 1
}
