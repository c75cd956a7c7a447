// The offline pipeline of docs/CONVENTIONS.md (`ftimu-replay`): IMU logs in, voted
// attitude out, deterministic and as fast as the CPU allows. It steps the same
// core objects the daemon steps, one sample at a time.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "ftimu/core/config/config.hpp"
#include "ftimu/core/estimation/sample_gate.hpp"
#include "ftimu/core/fdir/fdir_types.hpp"
#include "ftimu/core/fdir/vote_mode.hpp"

namespace ftimu::io {

struct ReplayOptions {
  Config config;
  std::vector<std::string> imu_paths;  // 1 to 3 logs
  std::string out_path;
  std::string events_path;  // empty: no events file
  VoteMode mode = VoteMode::kSingle;
};

// What a run read, wrote and decided, gathered while it runs (no second pass);
// replay_summary_text() puts it in words for ftimu-replay's stderr.
struct ReplaySummary {
  VoteMode mode = VoteMode::kSingle;
  std::size_t logs = 0;      // --imu files
  std::size_t rows_in = 0;   // samples read, all logs together
  std::size_t rows_out = 0;  // rows written to --out
  // The first and the last sample time read (any log), ns.
  std::int64_t first_t_ns = 0;
  std::int64_t last_t_ns = 0;
  // The voted samples (single: the filter's steps). Each one's output status
  // holds from its time to the next one's: span_ns is the first to the last, and
  // degraded_ns and no_output_ns the parts of it in those statuses.
  std::size_t voted = 0;
  std::int64_t span_ns = 0;
  std::int64_t degraded_ns = 0;
  std::int64_t no_output_ns = 0;
  std::int64_t start_ns = 0;     // of no_output_ns: before the first valid output
  std::int64_t aligning_ns = 0;  // the output aligning (tilt_check.hpp), any status
  // Every automaton transition to a fault on one IMU, in time order.
  std::vector<MonitorEvent> isolations;
  std::size_t undecidable = 0;  // transitions to undecidable (a fault, its IMU unknown)
  // Transitions the voter could not keep (more in one step than it holds): missing
  // from the events file, so the summary says so.
  std::uint64_t events_dropped = 0;
  // Per log (in --imu order): the samples the ingress checks refused, by reason.
  std::vector<IngressCounters> ingress;
};

// --mode: a name of vote_mode.hpp's table ("triplex-ukf", printed by to_string);
// throws std::invalid_argument naming the mode and the choices.
VoteMode parse_replay_mode(const std::string& text);
// The default of docs/CONVENTIONS.md: 1 log single, 2 duplex, 3 triplex-ukf.
VoteMode default_replay_mode(std::size_t imu_count);

// Throws InputError (file:line: what) on bad input; on any error no output file is
// left behind (outputs are written to temporary files and renamed at the end).
ReplaySummary run_replay(const ReplayOptions& options);

// One paragraph, no trailing newline: samples in, rows out to `out_path`, the
// flight's duration, each isolation (time, sensor, IMU), the shares of time
// degraded and without valid output.
std::string replay_summary_text(const ReplaySummary& summary, const std::string& out_path);

}  // namespace ftimu::io
