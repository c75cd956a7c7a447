// ftimu-sim: simulated quadrotor flight with 1–3 faulty-able IMUs, written as the
// IMU logs of docs/CONVENTIONS.md plus a truth file and the resolved scenario.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "ftimu/io/common/cli.hpp"
#include "ftimu/io/formats/csv.hpp"
#include "ftimu/io/sim/sim_scenario.hpp"
#include "ftimu/sim/flight.hpp"

namespace {

constexpr const char* kUsage =
    "usage: ftimu-sim [--scenario FILE.yaml] [--profile paper|aggressive|hover|setpoints]\n"
    "                 [--imus 1-3] [--rate HZ] [--duration S] [--seed N]\n"
    "                 [--fault \"imu=2,sensor=gyro,axis=x,type=bias,t=10,value=1.74\"]...\n"
    "                 [--gzip] --out DIR\n"
    "Writes DIR/imu1.csv .. imuN.csv (.csv.gz with --gzip), DIR/truth.csv and\n"
    "DIR/scenario.yaml (the resolved scenario: --scenario it to reproduce the files).\n"
    "Options given on the command line override the scenario file; --fault adds a fault.\n"
    "Fault keys: imu, sensor (accel|gyro|mag|link), axis (x|y|z|all), type (bias|drift|\n"
    "sawtooth|zero|frozen|noise|spikes|dropout|stall), t, t_end, value, period, rate,\n"
    "probability, duration. Units: accel g, gyro rad/s, mag |M_E|; slopes per second.\n"
    "Log formats: docs/CONVENTIONS.md. When done, one line on stderr names what it wrote.\n";

using ftimu::cli::UsageError;

void write_truth(ftimu::io::CsvWriter& w, const ftimu::sim::TruthState& t) {
  char buf[320];
  std::snprintf(buf, sizeof buf, "%.6f,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g",
                ftimu::ns_to_seconds(t.t_ns), t.q.w(), t.q.x(), t.q.y(), t.q.z(), t.euler.x(),
                t.euler.y(), t.euler.z(), t.rates.x(), t.rates.y(), t.rates.z());
  w.line(buf);
}

class Progress {
 public:
  explicit Progress(std::int64_t total) : total_(total), on_(::isatty(2) && total > 20000) {}
  void update(std::int64_t k) {
    if (!on_) return;
    const int pct = static_cast<int>(100 * k / total_);
    if (pct == last_) return;
    last_ = pct;
    char bar[41];
    for (int i = 0; i < 40; ++i) bar[i] = i < pct * 40 / 100 ? '#' : ' ';
    bar[40] = '\0';
    std::fprintf(stderr, "\rftimu-sim [%s] %3d%%", bar, pct);
    if (pct == 100) std::fputc('\n', stderr);
  }

 private:
  std::int64_t total_;
  bool on_;
  int last_ = -1;
};

int run(ftimu::cli::Args& args) {
  ftimu::sim::Scenario scenario;
  std::string out_dir, scenario_file, profile;
  std::vector<ftimu::sim::FaultSpec> faults;
  bool gzip = false;
  int imus = -1;
  double rate = -1.0, duration = -1.0;
  bool have_seed = false;
  std::uint64_t seed = 0;

  while (args.next()) {
    if (args.is("--scenario")) {
      scenario_file = args.value();
    } else if (args.is("--profile")) {
      profile = args.value();
      if (!ftimu::sim::profile_kind_from_string(profile))
        throw UsageError("--profile: '" + profile +
                         "' is not paper, aggressive, hover or setpoints");
    } else if (args.is("--imus")) {
      imus = static_cast<int>(args.integer(1, 3));
    } else if (args.is("--rate")) {
      rate = args.number(1.0, 10000.0);  // Hz
    } else if (args.is("--duration")) {
      duration = args.number(1e-3, 86400.0);  // s
    } else if (args.is("--seed")) {
      seed = static_cast<std::uint64_t>(args.integer(0, std::numeric_limits<long long>::max()));
      have_seed = true;
    } else if (args.is("--fault")) {
      faults.push_back(ftimu::sim::parse_fault(args.value()));
    } else if (args.is("--out")) {
      out_dir = args.value();
    } else if (args.is("--gzip")) {
      gzip = true;
    } else {
      args.unknown();
    }
  }
  if (out_dir.empty()) throw UsageError("--out DIR is required");

  if (!scenario_file.empty()) scenario = ftimu::io::load_sim_scenario(scenario_file);
  if (!profile.empty()) {
    const auto kind = *ftimu::sim::profile_kind_from_string(profile);
    if (kind != scenario.profile.kind) {
      scenario.profile = ftimu::sim::ProfileSpec{};
      scenario.profile.kind = kind;
    }
  }
  if (imus > 0) scenario.imus = imus;
  if (rate > 0) scenario.rate = rate;
  if (duration > 0) scenario.duration = duration;
  if (have_seed) scenario.seed = seed;
  scenario.faults.insert(scenario.faults.end(), faults.begin(), faults.end());

  auto flight = std::make_unique<ftimu::sim::Flight>(scenario);  // invalid_argument: a usage error

  std::filesystem::create_directories(out_dir);
  const std::string ext = gzip ? ".csv.gz" : ".csv";
  std::vector<std::unique_ptr<ftimu::io::ImuLogWriter>> writers;
  for (int u = 0; u < flight->imu_count(); ++u) {
    writers.push_back(
        std::make_unique<ftimu::io::ImuLogWriter>(out_dir + "/imu" + std::to_string(u + 1) + ext));
  }
  ftimu::io::CsvWriter truth(out_dir + "/truth" + ext,
                             {"t", "qw", "qx", "qy", "qz", "roll", "pitch", "yaw", "p", "q", "r"});
  // The resolved scenario, written through the same atomic writer as the logs.
  const std::string yaml = ftimu::io::sim_scenario_to_yaml(flight->scenario());
  const std::size_t nl = yaml.find('\n');
  ftimu::io::CsvWriter echo(out_dir + "/scenario.yaml", {yaml.substr(0, nl)});
  for (std::size_t p = nl + 1; p < yaml.size();) {
    const std::size_t e = yaml.find('\n', p);
    echo.line(yaml.substr(p, e - p));
    p = e + 1;
  }

  Progress progress(flight->sample_count());
  ftimu::sim::FlightStep step;
  std::vector<std::size_t> rows(writers.size(), 0);  // an IMU's dropouts write no row
  std::size_t truth_rows = 0;
  while (flight->next(step)) {
    write_truth(truth, step.truth);
    ++truth_rows;
    for (int u = 0; u < flight->imu_count(); ++u) {
      const auto k = static_cast<std::size_t>(u);
      if (step.imu[k]) {
        writers[k]->write(*step.imu[k]);
        ++rows[k];
      }
    }
    progress.update(flight->index());
  }
  for (auto& w : writers) w->commit();
  truth.commit();
  echo.commit();
  const ftimu::sim::Scenario& done = flight->scenario();
  std::string files = out_dir.back() == '/' ? out_dir : out_dir + "/";
  files += ": ";
  for (std::size_t k = 0; k < rows.size(); ++k)
    files += "imu" + std::to_string(k + 1) + ext + " (" + std::to_string(rows[k]) + " rows), ";
  std::fprintf(stderr,
               "ftimu-sim: wrote %struth%s (%zu rows), scenario.yaml; %s profile, %.3f s at "
               "%g Hz, seed %llu, %zu fault%s\n",
               files.c_str(), ext.c_str(), truth_rows, ftimu::sim::to_string(done.profile.kind),
               done.duration, done.rate, static_cast<unsigned long long>(done.seed),
               done.faults.size(), done.faults.size() == 1 ? "" : "s");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return ftimu::cli::run_tool("ftimu-sim", kUsage, argc, argv, run);
}
