// Multi-IMU recordings of one flight (imu1..imuN.csv.gz in one folder, one clock),
// replayed set by set through the same core as ftimu-replay and ftimud (one
// AttitudeFilter per IMU, FramePairer, FaultTolerantVoter), optionally with faults
// injected into one IMU's copy (sim::FaultInjector). Used by ftimu-bench-flights and
// by the real-flight regression tests.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "ftimu/core/config/config.hpp"
#include "ftimu/core/fdir/voter.hpp"
#include "ftimu/sim/fault.hpp"

namespace ftimu::io {

struct RecordedFlight {
  std::string name;
  std::vector<std::vector<ImuSample>> imus;  // one log per IMU
  double rate_hz = 0.0;
  double t0 = 0.0, t1 = 0.0;        // s, span of the first log
  std::size_t dropped_repeats = 0;  // rows dropped for a repeated time stamp
  // Per IMU, the mean norm of its magnetometer readings (in the log's own unit, µT,
  // gauss or a.u.: CONVENTIONS.md): |M_E|, the unit of an injected magnetometer fault.
  // 1 for an IMU without a magnetometer, and for every IMU when empty.
  std::vector<double> field_norm;
};

// Reads `dir`/imu1.csv.gz, imu2.csv.gz, ... (at least two, each .csv.gz or .csv:
// flight_folders.hpp); throws InputError.
RecordedFlight load_recorded_flight(const std::string& dir, const std::string& name);
// The same from IMU logs named one by one (plain .csv or .csv.gz, CONVENTIONS.md), two
// or more of one flight on one clock; throws InputError.
RecordedFlight load_recorded_flight_files(const std::vector<std::string>& paths,
                                          const std::string& name);

// Every flight folder of find_flight_folders(root, 2) (`root` itself, or every folder
// under it with imu1 and imu2), each named by its last two path components
// ("horizontal/path_1").
// A folder whose logs break the CSV contract is left out and its error appended to
// `skipped`; throws InputError when `root` is not a folder or holds no flight.
std::vector<RecordedFlight> load_recorded_flights(const std::string& root,
                                                  std::vector<std::string>& skipped);

// What one set of IMUs did over the flight. Times in s after `t_fault`.
struct SetOutcome {
  int false_faults = 0;      // transitions into Fault naming a healthy IMU
  int undecidable = 0;       // transitions into Undecidable
  long no_output = 0;        // sets published as "no valid output" after the first valid one
  long samples = 0;          // sets published after the first valid one
  bool wrong = false;        // a healthy IMU in the faulty mask at any time
  double t_wrong = -1.0;     // s: the first time it was (-1: never)
  double t_alert = -1.0;     // until an automaton (A, G, M) leaves Normal (-1: never)
  double t_isolated = -1.0;  // until the faulty IMU is in the faulty mask (-1: never)
};

struct SetRun {
  std::vector<int> members;            // 0-based IMUs of the flight; 2: duplex, 3: triplex-ukf
  std::vector<sim::FaultSpec> faults;  // `imu` is 1-based within `members`
  double t_fault = 1e300;              // s: the time the outcome's times count from
  double stop_after = 1e300;           // s after t_fault: the logs are read no further
  // The voter to run; none: set_vote_mode(members.size()).
  std::optional<VoteMode> mode;
  // Called after every voter step (diagnostics).
  std::function<void(const AlignedFrames&, const VotedAttitude&, const FaultTolerantVoter&)>
      observe;
};

// Every set of `size` of the IMUs 0..imus−1 (0-based, ascending), in the order of
// their bitmasks: the pairs and triples the real-flight checks run.
std::vector<std::vector<int>> imu_sets(int imus, int size);
// The voter a set of `members` IMUs runs: duplex for a pair, triplex-ukf for more.
constexpr VoteMode set_vote_mode(std::size_t members) {
  return members == 2 ? VoteMode::kDuplex : VoteMode::kTriplexUkf;
}

SetOutcome run_recorded_set(const RecordedFlight& flight, const SetRun& run, const Config& config);

}  // namespace ftimu::io
