// ftimu-tune: the fault monitor's detection thresholds for a chosen false-alarm rate,
// from fault-free multi-IMU logs of the user's own vehicle (issue 18, item 2; the
// README's "YAML threshold tuning"). The work is threshold_tuning.hpp's; this is the
// command line around it.
//
//   ftimu-tune [--config FILE] [--alarms-per-hour R] [--out FILE] [--report FILE]
//              [--threads N] [--block S] [--fault-at F] [--no-detection] FLIGHT...
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "ftimu/io/common/cli.hpp"
#include "ftimu/io/formats/config_loader.hpp"
#include "ftimu/io/formats/csv.hpp"
#include "ftimu/io/replay/threshold_tuning.hpp"

using namespace ftimu;
namespace fs = std::filesystem;

namespace {

constexpr const char* kUsage =
    "usage: ftimu-tune [options] FLIGHT...\n"
    "Replays fault-free logs of your vehicle through the fault monitor and writes the\n"
    "alert and clear thresholds of its three automata (accel, gyro, mag) for a chosen\n"
    "false-alarm rate, as the fdir: section of a configuration file, with a report of the\n"
    "healthy spread, the rates, the margin and the detection times of the paper's faults.\n"
    "\n"
    "FLIGHT is one flight's IMU logs (CSV contract, docs/CONVENTIONS.md; one clock):\n"
    "  a folder holding imu1.csv.gz, imu2.csv.gz[, imu3.csv.gz ...],\n"
    "  a folder of such folders (every flight under it), or\n"
    "  the logs joined by commas: a.csv,b.csv[,c.csv]\n"
    "\n"
    "  --config FILE          the configuration to start from (default: built-in defaults)\n"
    "  --alarms-per-hour R    false alarms per hour of one vote's flight (default 0.01)\n"
    "  --out FILE             the tuned fdir: section (default: standard output)\n"
    "  --report FILE          the markdown report (default: none)\n"
    "  --curve FILE           the paper's 45 rows at every threshold scale tried (base\n"
    "                         factor), CSV: detection time against false-alarm rate\n"
    "                         (tools/plot_tune_curve.py draws it)\n"
    "  --threads N            replays at once (default: every hardware thread)\n"
    "  --block S              seconds per block of the block maxima (default 5)\n"
    "  --max-scale K          thresholds tried within [1/K, K] x the base, in steps of\n"
    "                         sqrt(2) (default: 1/2 to 8)\n"
    "  --fault-at F           where the detection faults start, a fraction of each flight\n"
    "                         (default 0.5)\n"
    "  --allow-lower          thresholds below the base may be written (by default they\n"
    "                         are replayed for the report only: see docs/FDIR.md)\n"
    "  --no-detection         skip the detection times (45 rows x flights x 2 replays)\n"
    "  --evaluate             no search: the report on these logs of --config as it is\n"
    "                         (held-out flights), and the file it would write unchanged\n";

std::vector<std::string> split_commas(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  for (std::string part; std::getline(in, part, ',');) out.push_back(part);
  return out;
}

// One FLIGHT argument's flights.
void load(const std::string& arg, std::vector<io::RecordedFlight>& flights,
          std::vector<cli::PathOption>& inputs) {
  if (arg.find(',') != std::string::npos) {
    const std::vector<std::string> paths = split_commas(arg);
    for (const std::string& p : paths) inputs.push_back({"FLIGHT", p});
    flights.push_back(io::load_recorded_flight_files(paths, arg));
    return;
  }
  if (!fs::is_directory(arg))
    throw io::InputError(arg, 0, "neither a folder nor IMU logs joined by commas");
  if (fs::exists(fs::path(arg) / "imu1.csv.gz")) {
    for (int i = 1; fs::exists(fs::path(arg) / ("imu" + std::to_string(i) + ".csv.gz")); ++i)
      inputs.push_back(
          {"FLIGHT", (fs::path(arg) / ("imu" + std::to_string(i) + ".csv.gz")).string()});
    flights.push_back(io::load_recorded_flight(arg, arg));
    return;
  }
  std::vector<std::string> skipped;
  for (io::RecordedFlight& f : io::load_recorded_flights(arg, skipped))
    flights.push_back(std::move(f));
  for (const std::string& s : skipped) std::fprintf(stderr, "ftimu-tune: skipped %s\n", s.c_str());
}

void write_text(const std::string& path, const std::string& text) {
  io::CsvWriter out(path, {});
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.line(line);
  out.commit();
}

int body(cli::Args& args) {
  io::TuneOptions opt;
  opt.threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::string config_path, out_path, report_path, curve_path;
  std::vector<std::string> flight_args;
  while (args.next()) {
    if (args.is("--config"))
      config_path = args.value();
    else if (args.is("--alarms-per-hour"))
      opt.per_hour = args.number(1e-9, 3600.0);
    else if (args.is("--out"))
      out_path = args.value();
    else if (args.is("--report"))
      report_path = args.value();
    else if (args.is("--curve")) {
      curve_path = args.value();
      opt.curve = true;
    } else if (args.is("--threads"))
      opt.threads = static_cast<int>(args.integer(1, 256));
    else if (args.is("--block"))
      opt.block_s = args.number(0.1, 600.0);
    else if (args.is("--max-scale")) {
      const double k = args.number(1.0, 64.0);
      opt.threshold_scales = io::scale_grid(1.0 / k, k);
    } else if (args.is("--fault-at"))
      opt.fault_at = args.number(0.05, 0.95);
    else if (args.is("--no-detection"))
      opt.detection = false;
    else if (args.is("--evaluate")) {
      opt.threshold_scales = {1.0};
      opt.factor_scales = {1.0};
    } else if (!args.option().empty() && args.option()[0] == '-')
      args.unknown();
    else
      flight_args.push_back(args.option());
  }
  if (flight_args.empty()) throw cli::UsageError("no FLIGHT given");
  const Config base = config_path.empty() ? Config{} : io::load_config(config_path);
  std::vector<io::RecordedFlight> flights;
  std::vector<cli::PathOption> inputs;
  if (!config_path.empty()) inputs.push_back({"--config", config_path});
  for (const std::string& a : flight_args) load(a, flights, inputs);
  std::vector<cli::PathOption> outputs;
  if (!out_path.empty()) outputs.push_back({"--out", out_path});
  if (!report_path.empty()) outputs.push_back({"--report", report_path});
  if (!curve_path.empty()) outputs.push_back({"--curve", curve_path});
  cli::refuse_shared_paths(outputs, inputs);

  const io::TuneResult result = io::tune_thresholds(flights, base, opt);
  std::string header = "# The fault monitor's detection thresholds tuned by ftimu-tune for ";
  char rate[32];
  std::snprintf(rate, sizeof rate, "%g", opt.per_hour);
  header += rate;
  header += " false alarms per hour\n# from ";
  header += std::to_string(flights.size());
  header += " fault-free flight(s):";
  for (const io::RecordedFlight& f : flights) {
    header += "\n#   ";
    header += f.name;
  }
  header += "\n# Merge this section into the configuration (it replaces its fdir: section).\n\n";
  const std::string yaml = io::tuned_fdir_yaml(result, header);
  // What is written reads back as a configuration: a test holds every key to it too.
  (void)io::load_config_text(yaml, "ftimu-tune output");
  if (out_path.empty())
    std::fputs(yaml.c_str(), stdout);
  else
    write_text(out_path, yaml);
  if (!report_path.empty()) write_text(report_path, io::tune_report(result, opt));
  if (!curve_path.empty()) write_text(curve_path, io::tune_curve_csv(result));
  for (const io::SensorTuning& t : result.sensors)
    std::fprintf(stderr, "ftimu-tune: %s alert_threshold %.4g -> %.4g (x%.3g)%s\n",
                 to_string(t.sensor), t.base_alert, t.alert, t.scale,
                 !t.judged ? ", never judged"
                 : !t.met  ? ", the rate is not met"
                           : "");
  std::fprintf(stderr, "ftimu-tune: spread.factor %g -> %g\n", base.fdir.spread.factor,
               result.tuned.fdir.spread.factor);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return cli::run_tool("ftimu-tune", kUsage, argc, argv, body);
}
