// One simulated flight through the whole pipeline (filters, pairer, voters), as
// the daemon runs it, with the metrics of the FDIR benchmark.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "ftimu/core/config/config.hpp"
#include "ftimu/core/fdir/voter.hpp"
#include "ftimu/sim/scenario.hpp"

namespace bench {

inline constexpr int kModes = 3;  // duplex (IMUs 1-2), triplex, triplex-ukf (IMUs 1-3)
// The voter of each ModeResult, in RunResult::mode order (named by to_string).
inline constexpr std::array<ftimu::VoteMode, kModes> kVoteModes = {
    ftimu::VoteMode::kDuplex, ftimu::VoteMode::kTriplex, ftimu::VoteMode::kTriplexUkf};

struct ModeResult {
  bool alerted = false;      // any automaton left Normal at or after t_f
  double t_alert = -1.0;     // s after t_f
  double t_isolated = -1.0;  // s after t_f until every faulty IMU (of this mode) is declared
  bool wrong = false;        // a healthy IMU declared faulty at any time
  bool early = false;        // anything declared before t_f
  bool undecidable = false;
  bool no_output = false;  // kNoValidOutput after the start
  double e_max = 0.0;      // rad, largest Euler-angle displacement against the fault-free run
  // rad, the same against the fault-free run with the faulty IMU isolated ideally (its
  // frames withheld from t_f on): what detection and isolation cost beyond losing the
  // unit (duplex only)
  double e_ideal = 0.0;
  int e_axis = 0;        // 0 roll, 1 pitch, 2 yaw
  double err_max = 0.0;  // rad, largest angle to truth (after warm-up)
  double err_sq = 0.0;   // Σ angle² (after warm-up)
  std::int64_t err_n = 0;
  int final_source = 0;  // OutputSource at the end
  int alerts = 0;        // Normal → Alert transitions
};

struct RunResult {
  std::array<ModeResult, kModes> mode;
};

// A reference flight's voted attitude per set, by the set's time: units at different
// rates make sets at times that a faulted run may not share (a set of a withheld IMU).
struct ReferenceRow {
  std::int64_t t_ns = 0;
  ftimu::Vec3 euler = ftimu::Vec3::Zero();
};
using Reference = std::array<std::vector<ReferenceRow>, kModes>;

struct Trace {  // for the figures: one angle of the healthy, faulty and voted attitude
  std::vector<double> t, healthy, faulty, voted;
};

struct RunSpec {
  ftimu::sim::Scenario scenario;
  double t_fault = 1e9;          // s; 1e9: fault-free
  std::uint8_t faulty_mask = 0;  // IMUs (bit 0 = IMU 1) the faults act on
  int trace_angle = -1;          // ≥ 0: record a Trace of this angle (duplex)
  double warmup = 2.0;           // s after take-off excluded from the error against truth
  int withhold_imu = -1;         // ≥ 0: this IMU's frames are withheld from t_fault on
};

// `ref`: the fault-free run (e_max); `ideal`: the ideal isolation's run (e_ideal);
// `record`: filled with this run's voted angles.
RunResult run_flight(const RunSpec& spec, const ftimu::Config& config, const Reference* ref,
                     Reference* record, Trace* trace, const Reference* ideal = nullptr);

}  // namespace bench
