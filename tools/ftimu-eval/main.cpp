// ftimu-eval: accuracy of the single-IMU attitude filter on the recorded data
// (BROAD trials and the PX4 flight), as a markdown table; with --sim N also on N
// simulated flights of each profile, as shipped and started from the true gyro bias.
//   ftimu-eval [--data DIR] [--config FILE] [--error-csv FILE --trial NAME] [--sim N]
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "ftimu/io/common/cli.hpp"
#include "ftimu/io/formats/config_loader.hpp"
#include "ftimu/io/formats/csv.hpp"
#include "ftimu/io/replay/evaluation.hpp"
#include "sim_flights.hpp"

namespace {

constexpr double kDeg = 180.0 / 3.14159265358979323846;
constexpr const char* kUsage =
    "usage: ftimu-eval [--data DIR] [--config FILE] [--error-csv FILE --trial NAME] [--sim N]\n"
    "  --data DIR  the recordings, broad/ and px4-auav-x21/ (default: the repository's\n"
    "              tests/data, or $FTIMU_DATA_DIR when set)\n";

// Simulated flights: seeds 9001.., kept apart from the FDIR benchmark's (1000..).
constexpr int kSimSeed0 = 9000;
constexpr double kSettleS = 20.0;

void print_sim_flights(int seeds, const ftimu::FilterConfig& config) {
  std::printf(
      "\n| simulated flights, IMU 1 | flights | RMS [°] | RMS from %.0f s after take-off [°] | "
      "max [°] | "
      "RMS, true bias at start [°] | max, true bias at start [°] |\n",
      kSettleS);
  std::printf("|---|---:|---:|---:|---:|---:|---:|\n");
  for (const ftimu::sim::ProfileKind kind :
       {ftimu::sim::ProfileKind::paper, ftimu::sim::ProfileKind::aggressive,
        ftimu::sim::ProfileKind::hover}) {
    const auto shipped =
        ftimu::eval::evaluate_sim_flights(kind, seeds, kSimSeed0, config, false, kSettleS);
    const auto known =
        ftimu::eval::evaluate_sim_flights(kind, seeds, kSimSeed0, config, true, kSettleS);
    std::printf("| %s | %d | %.1f | %.1f | %.1f | %.1f | %.1f |\n", ftimu::sim::to_string(kind),
                shipped.flights, shipped.rms_rad * kDeg, shipped.rms_after_rad * kDeg,
                shipped.max_rad * kDeg, known.rms_rad * kDeg, known.max_rad * kDeg);
  }
}

int run(ftimu::cli::Args& args) {
  std::string data = ftimu::io::default_data_dir();
  std::string error_csv, error_trial;
  std::string config_path;  // default: the built-in defaults (= config/ftimu.yaml)
  int sim_flights = 0;
  while (args.next()) {
    if (args.is("--data"))
      data = args.value();
    else if (args.is("--error-csv"))
      error_csv = args.value();
    else if (args.is("--trial"))
      error_trial = args.value();
    else if (args.is("--config"))
      config_path = args.value();
    else if (args.is("--sim"))
      sim_flights = static_cast<int>(args.integer(1, 1000));
    else
      args.unknown();
  }
  {
    std::error_code ec;
    if (!std::filesystem::is_directory(data, ec))
      throw std::runtime_error("--data " + data +
                               ": no such directory (it holds broad/ and px4-auav-x21/, as "
                               "tests/data does: tests/data/README.md)");
    ftimu::FilterConfig config;
    if (!config_path.empty()) config = ftimu::io::load_config(config_path).filter;
    std::printf(
        "| BROAD trial | duration [s] | RMSE total [°] | RMSE inclination [°] | max [°] |\n");
    std::printf("|---|---:|---:|---:|---:|\n");
    double sum = 0.0, worst = 0.0;
    int n = 0;
    for (const std::string& dir : ftimu::io::broad_trials(data + "/broad")) {
      std::vector<ftimu::AttitudeEstimate> trace;
      const ftimu::io::TrialResult r = ftimu::io::evaluate_broad_trial(dir, config, &trace);
      std::printf("| %s | %.0f | %.2f | %.2f | %.1f |\n", r.name.c_str(), r.duration_s,
                  r.error.rmse_rad * kDeg, r.error.inclination_rmse_rad * kDeg,
                  r.error.max_rad * kDeg);
      sum += r.error.rmse_rad * kDeg;
      worst = std::max(worst, r.error.rmse_rad * kDeg);
      ++n;
      if (!error_csv.empty() && r.name.find(error_trial) != std::string::npos) {
        ftimu::io::CsvWriter w(error_csv, {"t", "error_deg", "roll", "pitch", "yaw", "roll_ref",
                                           "pitch_ref", "yaw_ref", "bx", "by", "bz", "mag_use",
                                           "accel_scale", "mag_scale", "accel_nis", "heading_nis"});
        for (std::size_t k = 0; k < r.t.size(); ++k) {
          const ftimu::AttitudeEstimate& e = trace[k];
          const ftimu::Vec3 ref = r.truth[k].coeffs().allFinite() ? ftimu::euler_zyx(r.truth[k])
                                                                  : ftimu::Vec3::Constant(NAN);
          const ftimu::Vec3 euler = e.euler();
          w.row({r.t[k], r.error_all[k] * kDeg, euler.x() * kDeg, euler.y() * kDeg,
                 euler.z() * kDeg, ref.x() * kDeg, ref.y() * kDeg, ref.z() * kDeg, e.bias.x(),
                 e.bias.y(), e.bias.z(), double(e.mag_use), e.accel_noise_scale, e.mag_noise_scale,
                 e.accel_nis, e.heading_nis},
                6);
        }
        w.commit();
      }
    }
    std::printf("| **mean** | | **%.2f** | | (worst trial %.2f) |\n\n", n ? sum / n : NAN, worst);
    const ftimu::io::ReferenceFlightResult px4 =
        ftimu::io::evaluate_reference_flight(data + "/px4-auav-x21", config);
    std::printf(
        "| PX4 flight (vs autopilot estimate) | rows | roll RMS [°] | pitch RMS [°] | heading RMS "
        "[°] |\n");
    std::printf("|---|---:|---:|---:|---:|\n");
    std::printf("| px4-auav-x21 (%.0f s) | %zu | %.2f | %.2f | %.2f |\n", px4.duration_s, px4.rows,
                px4.rms.roll * kDeg, px4.rms.pitch * kDeg, px4.rms.heading * kDeg);
    if (sim_flights > 0) print_sim_flights(sim_flights, config);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return ftimu::cli::run_tool("ftimu-eval", kUsage, argc, argv, run);
}
