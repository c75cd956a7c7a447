// The state machine of automata A, G and M (paper Fig. 1) as one function of the
// step's evidence: what the monitor saw (evidence providers in voter_duplex.cpp)
// is kept apart from what it decides (next(), fdir_automaton.cpp) and from what the
// output makes of it (voter_output.cpp). Pure: no I/O, no clock, fixed sizes.
#pragma once

#include <array>
#include <cstdint>

#include "ftimu/core/fdir/fdir_config.hpp"
#include "ftimu/core/fdir/fdir_types.hpp"

namespace ftimu::detail {

// The paper's "for all h ∈ [k − k_Z, k]" in seconds: true once `cond` has held
// without a break for `window_s`. Rate-independent, allocation-free.
struct Persistence {
  std::int64_t since_ns = -1;
  bool update(bool cond, std::int64_t t_ns, double window_s);
  void reset() { since_ns = -1; }
  bool holding() const { return since_ns >= 0; }
};

// What an automaton remembers between steps: its state of Fig. 1, the IMUs it
// isolated, and the persistence of each guard.
struct AutomatonMemory {
  MonitorState state = MonitorState::kNormal;
  ImuSet faulty;  // the IMUs this automaton isolated (in Fault; in Undecidable after a tie)
  Persistence alert, clear;
  std::array<Persistence, kMaxImus> isolate{};
  Persistence both;  // isolation evidence against every candidate at once
  std::array<Persistence, kMaxImus> recover{};
  std::int64_t alert_since_ns = -1;
  std::int64_t retry_ns = -1;  // Undecidable: when the isolation test last (re)started
};

// One step's evidence for one automaton, gathered before anything is decided.
struct Evidence {
  int imu_count = 0;
  ImuSet active;          // candidates: a usable frame now, not isolated by this automaton
  bool exceed = false;    // ≥ 2 candidates and disagreement > δ_Z1 (eqs. 24-29)
  bool within = true;     // < 2 candidates or disagreement ≤ δ_Z2
  ImuSet direct;          // usable IMUs that convict themselves: frozen, zero, eq. 30
  ImuSet vouched;         // candidates no model explains while another vouches (32-35)
  bool all_high = false;  // every one of ≥ 2 candidates unexplained
  bool tie = false;       // 2 candidates disagree, nothing to tell which (hardware vote)
  ImuSet readmit;         // isolated IMUs whose re-admission guard holds (31, 33, 35)
  ImuSet stale;           // isolated IMUs without a new sample: probation keeps its verdict
};

// The transitions of one step, in order, and what the caller must do besides.
struct Decision {
  struct Transition {
    MonitorState from = MonitorState::kNormal;
    MonitorState to = MonitorState::kNormal;
    int imu = 0;    // 1-based IMU the transition names: isolated, or left isolated (0: none)
    ImuSet faulty;  // the automaton's isolated IMUs after it
  };
  static constexpr int kMax = 6;  // Normal → Alert, then one fault per IMU
  std::array<Transition, kMax> transitions{};
  int count = 0;
  bool restart_isolation = false;  // Undecidable's retry: a fresh test window
};

struct AutomatonTiming {
  double undecidable_after = 0.0;  // s in Alert before Undecidable
  double undecidable_retry = 0.0;  // s between fresh isolation tests in Undecidable
};

// Moves `m` to `to` (naming 1-based `imu`, 0 for none) and records the transition
// with the IMUs `m` isolates at that moment.
void enter(AutomatonMemory& m, Decision& d, MonitorState to, int imu, std::int64_t t_ns);

// Enters the state of what is still isolated: Fault (naming the lowest isolated IMU),
// or Normal (after a re-admission, or an Undecidable that cleared).
void settle(AutomatonMemory& m, Decision& d, std::int64_t t_ns);

// One step of Fig. 1 for automaton memory `m`, at time `t_ns`.
Decision next(AutomatonMemory& m, const Evidence& e, const SensorFdirConfig& cfg,
              const AutomatonTiming& timing, std::int64_t t_ns);

}  // namespace ftimu::detail
