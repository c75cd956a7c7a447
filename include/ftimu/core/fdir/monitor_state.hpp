// The state of one fault automaton (paper Fig. 1), its names, and its wire code.
//
// Why the IMUs are not in the state: a Fault isolates a set of IMUs (one, then a
// second in a double fault), and naming "the" faulty IMU in the state value meant the
// state changed when the set changed without any transition of Fig. 1 (fault on 2 →
// fault on 1 when IMU 1 joined), the lowest IMU was recomputed in three places, and
// the state and the faulty mask could disagree. The state says what the automaton
// concluded; the ImuSet beside it says about which IMUs.
//
// No Eigen here: ftimu-sub and the daemon's log print these names too.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>

#include "ftimu/core/config/setting.hpp"
#include "ftimu/core/fdir/imu_set.hpp"

namespace ftimu {

enum class MonitorState : std::uint8_t {
  kNormal = 0,
  kAlert = 1,
  kFault = 2,        // the automaton's ImuSet holds the isolated IMUs (never empty)
  kUndecidable = 3,  // a fault is certain, which IMU is not (e.g. both of two disagree)
};

// One spelling of each state, everywhere: replay events, the daemon's log, ftimu-sub,
// the benchmarks (docs/CONVENTIONS.md, docs/FDIR.md), through to_string (setting.hpp),
// as the sensors' and the modes' names.
inline constexpr std::array<SettingChoice<MonitorState>, 4> kMonitorStateNames = {
    {{"normal", MonitorState::kNormal},
     {"alert", MonitorState::kAlert},
     {"fault", MonitorState::kFault},
     {"undecidable", MonitorState::kUndecidable}}};
constexpr std::span<const SettingChoice<MonitorState>> setting_choices(MonitorState) {
  return kMonitorStateNames;
}

// An automaton as the output reports it: its state and the IMUs it isolated.
struct AutomatonReport {
  MonitorState state = MonitorState::kNormal;
  ImuSet faulty;
  friend bool operator==(const AutomatonReport&, const AutomatonReport&) = default;
};

// The wire code of docs/PROTOCOL.md (datagram bytes 136-139, the replay CSV's state
// columns): 0 normal, 1 alert, 2 + i fault naming IMU i (the lowest isolated, so a
// double fault reads as its lower IMU; the faulty mask has both), 5 undecidable.
// Datagram::AutomatonState has these values (static_asserts in voter_loop.cpp).
inline constexpr std::uint8_t kUndecidableCode = 2 + kMaxImus;

constexpr std::uint8_t state_code(MonitorState s, ImuSet faulty) {
  switch (s) {
    case MonitorState::kNormal:
      return 0;
    case MonitorState::kAlert:
      return 1;
    case MonitorState::kFault:
      return static_cast<std::uint8_t>(2 + (faulty.empty() ? 0 : faulty.lowest()));
    case MonitorState::kUndecidable:
      break;
  }
  return kUndecidableCode;
}

constexpr std::uint8_t state_code(const AutomatonReport& r) {
  return state_code(r.state, r.faulty);
}

// A wire code read back: the state and, for a fault, the IMU it names (0-based);
// nullopt for a code no version of the protocol defines.
struct DecodedState {
  MonitorState state = MonitorState::kNormal;
  int imu = -1;  // -1 unless state is kFault
};

constexpr std::optional<DecodedState> decode_state_code(std::uint8_t code) {
  if (code == 0) return DecodedState{MonitorState::kNormal, -1};
  if (code == 1) return DecodedState{MonitorState::kAlert, -1};
  if (code < kUndecidableCode) return DecodedState{MonitorState::kFault, code - 2};
  if (code == kUndecidableCode) return DecodedState{MonitorState::kUndecidable, -1};
  return std::nullopt;
}

}  // namespace ftimu
