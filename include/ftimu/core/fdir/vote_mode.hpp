// The voting scheme: one enum for the voter, daemon.mode, ftimu-replay --mode and
// the tools. Its own small header (no Eigen, no voter) so that the configuration
// can name it without depending on the voter's headers.
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "ftimu/core/config/setting.hpp"

namespace ftimu {

enum class VoteMode : std::uint8_t { kSingle, kDuplex, kTriplex, kTriplexUkf };

// The one name table: YAML (daemon.mode), the command lines, the summaries and logs,
// through to_string and choice_value (setting.hpp).
inline constexpr std::array<SettingChoice<VoteMode>, 4> kVoteModeNames = {
    {{"single", VoteMode::kSingle},
     {"duplex", VoteMode::kDuplex},
     {"triplex", VoteMode::kTriplex},
     {"triplex-ukf", VoteMode::kTriplexUkf}}};
constexpr std::span<const SettingChoice<VoteMode>> setting_choices(VoteMode) {
  return kVoteModeNames;
}

// The IMUs a mode votes: 1, 2, 3, 3.
constexpr int imu_count(VoteMode mode) {
  switch (mode) {
    case VoteMode::kSingle:
      return 1;
    case VoteMode::kDuplex:
      return 2;
    case VoteMode::kTriplex:
    case VoteMode::kTriplexUkf:
      return 3;
  }
  return 2;
}

}  // namespace ftimu
