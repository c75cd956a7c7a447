// ftimu-replay: the offline pipeline (docs/CONVENTIONS.md). Same core as the daemon.
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "ftimu/io/common/cli.hpp"
#include "ftimu/io/common/tmp_cleanup.hpp"
#include "ftimu/io/formats/config_loader.hpp"
#include "ftimu/io/formats/csv.hpp"
#include "ftimu/io/replay/replay.hpp"

namespace {

constexpr const char* kUsage =
    "usage: ftimu-replay --config FILE --imu FILE [--imu FILE [--imu FILE]] --out FILE\n"
    "                    [--events FILE] [--mode single|duplex|triplex|triplex-ukf] [--quiet]\n"
    "       ftimu-replay --check-config FILE\n"
    "  Formats, frames and units: docs/CONVENTIONS.md. At the end a paragraph on stderr:\n"
    "  samples in, rows out, the flight's duration, each isolation (time, sensor, IMU),\n"
    "  the shares of time degraded and with no valid output; --quiet leaves it out.\n";

int run(ftimu::cli::Args& args) {
  ftimu::io::ReplayOptions options;
  std::string config_path, mode_text;
  bool check_only = false, quiet = false;
  while (args.next()) {
    if (args.is("--config"))
      config_path = args.value();
    else if (args.is("--check-config"))
      config_path = args.value(), check_only = true;
    else if (args.is("--imu"))
      options.imu_paths.push_back(args.value());
    else if (args.is("--out"))
      options.out_path = args.value();
    else if (args.is("--events"))
      options.events_path = args.value();
    else if (args.is("--mode"))
      mode_text = args.value();
    else if (args.is("--quiet"))
      quiet = true;
    else
      args.unknown();
  }
  if (config_path.empty()) throw ftimu::cli::UsageError("--config is required");
  options.config = ftimu::io::load_config(config_path);
  if (check_only) {
    std::printf("%s: ok\n", config_path.c_str());
    return 0;
  }
  if (options.imu_paths.empty()) throw ftimu::cli::UsageError("at least one --imu is required");
  if (options.out_path.empty()) throw ftimu::cli::UsageError("--out is required");
  std::vector<ftimu::cli::PathOption> inputs = {{"--config", config_path}};
  for (const std::string& imu : options.imu_paths) inputs.push_back({"--imu", imu});
  ftimu::cli::refuse_shared_paths({{"--out", options.out_path}, {"--events", options.events_path}},
                                  inputs);
  options.mode = mode_text.empty() ? ftimu::io::default_replay_mode(options.imu_paths.size())
                                   : ftimu::io::parse_replay_mode(mode_text);
  // Killed mid-run, the outputs' temporary files go too (their destructors do not run).
  ftimu::io::tmp_cleanup::install_signal_handlers();
  const ftimu::io::ReplaySummary summary = ftimu::io::run_replay(options);
  if (!quiet)
    std::fprintf(stderr, "%s\n", ftimu::io::replay_summary_text(summary, options.out_path).c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return ftimu::cli::run_tool("ftimu-replay", kUsage, argc, argv, run);
}
