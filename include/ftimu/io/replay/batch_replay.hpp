// Many flights through ftimu-replay at once (issue 21, item 2): each flight is run by
// run_replay() exactly as `ftimu-replay --imu ...` runs it, on a pool of jobs, into a
// folder of its own, and one summary table says what each flight did.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "ftimu/core/config/config.hpp"
#include "ftimu/io/replay/replay.hpp"

namespace ftimu::io {

struct BatchFlight {
  std::string name;                    // its output folder under out_dir ("horizontal/path_1")
  std::vector<std::string> imu_paths;  // the logs replayed, in --imu order
};

// The flights of each PATH: a flight folder (flight_folders.hpp), a folder of flight
// folders (each named by its path below PATH), or a text file that lists flight
// folders (read_flight_list; named as listed). `imus` (1-based, empty: every log of
// the folder) picks the logs replayed. Throws InputError for a path that holds no
// flight, a flight without one of the picked IMUs or with more than 3 logs and no
// pick, and for two flights of one name (the second would overwrite the first).
std::vector<BatchFlight> find_batch_flights(const std::vector<std::string>& paths,
                                            const std::vector<int>& imus);

struct BatchOptions {
  Config config;
  std::vector<BatchFlight> flights;
  std::string out_dir;           // OUT/<name>/attitude.csv and events.jsonl, OUT/summary.*
  std::optional<VoteMode> mode;  // none: default_replay_mode of each flight's log count
  int jobs = 1;                  // flights replayed at once
};

struct BatchResult {
  std::string name;
  std::vector<std::string> imu_paths;
  VoteMode mode = VoteMode::kSingle;
  std::string error;      // empty: replayed; else what run_replay threw (file:line: what)
  ReplaySummary summary;  // when replayed
  double wall_s = 0.0;    // the flight's own run time
};

// Replays every flight (a bad one is reported in its result, the others go on) and
// writes OUT/summary.csv and OUT/summary.jsonl; results in the order of `flights`.
// `done`, when given, is called on the job's thread after each flight.
std::vector<BatchResult> run_batch(const BatchOptions& options,
                                   const std::function<void(const BatchResult&)>& done = {});

// The summary table: a row (a JSON object) per flight, in the order given.
std::string batch_summary_csv(const std::vector<BatchResult>& results);
std::string batch_summary_jsonl(const std::vector<BatchResult>& results);

}  // namespace ftimu::io
