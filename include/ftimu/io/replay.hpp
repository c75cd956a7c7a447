// The offline pipeline of CONVENTIONS.md (`ftimu-replay`): IMU logs in, voted
// attitude out, deterministic and as fast as the CPU allows. It steps the same
// core objects the daemon steps, one sample at a time.
#pragma once

#include <string>
#include <vector>

#include "ftimu/core/config.hpp"

namespace ftimu::io {

enum class ReplayMode { kSingle, kDuplex, kTriplex, kTriplexUkf };

struct ReplayOptions {
  Config config;
  std::vector<std::string> imu_paths;  // 1 to 3 logs
  std::string out_path;
  std::string events_path;  // empty: no events file
  ReplayMode mode = ReplayMode::kSingle;
};

struct ReplaySummary {
  std::size_t rows_in = 0;
  std::size_t rows_out = 0;
};

// Parses "single|duplex|triplex|triplex-ukf"; throws std::invalid_argument.
ReplayMode parse_replay_mode(const std::string& text);
// The name parse_replay_mode reads ("triplex-ukf").
const char* replay_mode_name(ReplayMode mode);
// The default of CONVENTIONS.md: 1 log single, 2 duplex, 3 triplex-ukf.
ReplayMode default_replay_mode(std::size_t imu_count);

// Throws InputError (file:line: what) on bad input; on any error no output file is
// left behind (outputs are written to temporary files and renamed at the end).
ReplaySummary run_replay(const ReplayOptions& options);

}  // namespace ftimu::io
