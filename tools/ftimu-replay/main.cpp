// ftimu-replay: the offline pipeline (docs/CONVENTIONS.md). Same core as the daemon.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <exception>
#include <string>
#include <thread>
#include <vector>

#include "ftimu/io/common/cli.hpp"
#include "ftimu/io/common/tmp_cleanup.hpp"
#include "ftimu/io/formats/config_loader.hpp"
#include "ftimu/io/formats/csv.hpp"
#include "ftimu/io/replay/batch_replay.hpp"
#include "ftimu/io/replay/replay.hpp"

namespace {

constexpr const char* kUsage =
    "usage: ftimu-replay --config FILE --imu FILE [--imu FILE [--imu FILE]] --out FILE\n"
    "                    [--events FILE] [--mode single|duplex|triplex|triplex-ukf] [--quiet]\n"
    "       ftimu-replay --config FILE --flights PATH [--flights PATH ...] --out-dir DIR\n"
    "                    [--jobs N] [--imus LIST] [--mode MODE] [--quiet]\n"
    "       ftimu-replay --check-config FILE\n"
    "  Formats, frames and units: docs/CONVENTIONS.md. At the end a paragraph on stderr:\n"
    "  samples in, rows out, the flight's duration, each isolation (time, sensor, IMU),\n"
    "  the shares of time degraded and with no valid output; --quiet leaves it out.\n"
    "  Many flights: PATH is a flight folder (imu1.csv.gz, imu2.csv.gz, ...; .csv too), a\n"
    "  folder of them, or a file listing them one per line. Each flight is replayed as\n"
    "  with --imu into DIR/<its path>/attitude.csv and events.jsonl, N at once (default:\n"
    "  every hardware thread); DIR/summary.csv and summary.jsonl hold a row per flight.\n"
    "  --imus 1,2 picks the logs of folders with more (e.g. four IMUs). A flight that\n"
    "  fails is its row's error, the others go on; the exit status is then 1.\n";

std::vector<int> parse_imus(const std::string& text) {
  std::vector<int> imus;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = text.find(',', start);
    const std::string item = text.substr(start, comma - start);
    int imu = 0;
    if (item.size() != 1 || item[0] < '1' || item[0] > '9')
      throw ftimu::cli::UsageError("--imus " + text + ": a list of IMU numbers, e.g. 1,2");
    imu = item[0] - '0';
    for (int seen : imus)
      if (seen == imu) throw ftimu::cli::UsageError("--imus " + text + ": IMU " + item + " twice");
    imus.push_back(imu);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (imus.size() > 3) throw ftimu::cli::UsageError("--imus " + text + ": 1 to 3 IMUs");
  return imus;
}

// Many flights at once (batch_replay.hpp): a line per flight as it ends, one at the end.
int run_batch(ftimu::io::BatchOptions& batch, const std::vector<std::string>& paths,
              const std::vector<int>& imus, bool quiet) {
  batch.flights = ftimu::io::find_batch_flights(paths, imus);
  const std::size_t total = batch.flights.size();
  std::atomic<std::size_t> finished{0};
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<ftimu::io::BatchResult> results =
      ftimu::io::run_batch(batch, [&](const ftimu::io::BatchResult& r) {
        const std::size_t k = ++finished;
        if (!r.error.empty()) {
          std::fprintf(stderr, "ftimu-replay: [%zu/%zu] %s: %s\n", k, total, r.name.c_str(),
                       r.error.c_str());
        } else if (!quiet) {
          std::fprintf(
              stderr, "ftimu-replay: [%zu/%zu] %s: %s, %zu rows, %zu isolation%s (%.2f s)\n", k,
              total, r.name.c_str(), ftimu::to_string(r.mode), r.summary.rows_out,
              r.summary.isolations.size(), r.summary.isolations.size() == 1 ? "" : "s", r.wall_s);
        }
      });
  std::size_t failed = 0, pairs = 0;
  for (const ftimu::io::BatchResult& r : results) {
    failed += r.error.empty() ? 0 : 1;
    pairs += r.summary.rows_in;
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!quiet || failed > 0)
    std::fprintf(stderr,
                 "ftimu-replay: %zu flight%s, %zu replayed, %zu failed, %zu samples in %.2f s on "
                 "%d job%s; the summary is %s/summary.csv (and .jsonl)\n",
                 total, total == 1 ? "" : "s", total - failed, failed, pairs, wall, batch.jobs,
                 batch.jobs == 1 ? "" : "s", batch.out_dir.c_str());
  return failed > 0 ? ftimu::cli::kExitFailure : 0;
}

int run(ftimu::cli::Args& args) {
  ftimu::io::ReplayOptions options;
  ftimu::io::BatchOptions batch;
  batch.jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::vector<std::string> flight_paths;
  std::vector<int> imus;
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
    else if (args.is("--flights"))
      flight_paths.push_back(args.value());
    else if (args.is("--out-dir"))
      batch.out_dir = args.value();
    else if (args.is("--jobs"))
      batch.jobs = static_cast<int>(args.integer(1, 1024));
    else if (args.is("--imus"))
      imus = parse_imus(args.value());
    else
      args.unknown();
  }
  if (config_path.empty()) throw ftimu::cli::UsageError("--config is required");
  options.config = ftimu::io::load_config(config_path);
  if (check_only) {
    std::printf("%s: ok\n", config_path.c_str());
    return 0;
  }
  if (!flight_paths.empty() || !batch.out_dir.empty()) {
    if (!options.imu_paths.empty() || !options.out_path.empty() || !options.events_path.empty())
      throw ftimu::cli::UsageError("--flights and --out-dir replace --imu, --out and --events");
    if (flight_paths.empty()) throw ftimu::cli::UsageError("--out-dir needs --flights");
    if (batch.out_dir.empty()) throw ftimu::cli::UsageError("--flights needs --out-dir");
    batch.config = options.config;
    if (!mode_text.empty()) batch.mode = ftimu::io::parse_replay_mode(mode_text);
    ftimu::io::tmp_cleanup::install_signal_handlers();
    return run_batch(batch, flight_paths, imus, quiet);
  }
  if (!imus.empty()) throw ftimu::cli::UsageError("--imus picks the logs of --flights folders");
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
