// The daemon's warm state (issue 19, item 3): what a restarted ftimud takes over from the
// one that stopped, so that a crash, a watchdog kill or `systemctl restart` in flight
// costs the controller the restart's gap, not a levelling in the air (0.5 rad off in a
// manoeuvre, and `aligning` for tens of seconds: tilt_check.hpp).
//
// What is kept, per IMU: its filter's whole state (attitude_filter_state.hpp: attitude,
// gyro bias and their covariance, M_E, the spike guard's learning, the tilt check) and
// the voter's learned alignment of that filter to the blend; and the monitor's learning
// of the vehicle (voter_learning.cpp: offsets, b̂_0i, healthy spreads). Not kept: the
// automata's states, which start Normal (a fault isolated before the restart is found
// again by the same evidence), the lever arms and the magnetometers' relative scales.
//
// The format is a private contract of one build with itself: a restart runs the same
// binary, and an upgrade changes the layout, which the header's sizes catch (the state
// is then not restored, and the log says why). Little-endian file:
//   0  "FTWS"   4  u16 format (1)   6  u16 IMU count   8  u32 payload size
//   12 u32 size of AttitudeFilterState   16  payload (WarmState, as bytes)   then u32
//   CRC-32 of everything before it.
// Pure: bytes in, bytes out; the daemon's housekeeping thread writes and reads the file.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <type_traits>

#include "ftimu/core/estimation/attitude_filter_state.hpp"
#include "ftimu/core/fdir/imu_set.hpp"
#include "ftimu/core/fdir/voter.hpp"

namespace ftimu {

struct WarmImuState {
  bool filter_valid = false;
  AttitudeFilterState filter;
  bool align_valid = false;
  PlainQuat align;  // the voter's rotation from this filter's attitude to the blend
};

struct WarmState {
  std::int64_t saved_ns = 0;  // CLOCK_MONOTONIC when it was taken (same boot only)
  std::uint8_t imu_count = 0;
  std::uint8_t mode = 0;  // VoteMode, as its underlying value
  std::array<WarmImuState, kMaxImus> imu{};
  // The monitor's learning (FaultTolerantVoter::save_learning: offsets, spreads).
  bool learning_valid = false;
  std::array<std::uint8_t, FaultTolerantVoter::kLearningBytes> learning{};
};
static_assert(std::is_trivially_copyable_v<WarmState>, "written and read as bytes");

inline constexpr std::size_t kWarmStateHeader = 16;
inline constexpr std::size_t kWarmStateSize = kWarmStateHeader + sizeof(WarmState) + 4;

enum class WarmStateError : std::uint8_t {
  kNone,
  kSize,     // not this build's size (another version wrote it, or cut short)
  kMagic,    // not a warm state file
  kLayout,   // another build's layout
  kCrc,      // corrupted
  kInvalid,  // a number out of range (attitude_filter_state.hpp's is_valid)
};
const char* to_string(WarmStateError e);

// Writes kWarmStateSize bytes to `out` (at least that long).
void encode_warm_state(const WarmState& s, std::span<std::uint8_t, kWarmStateSize> out);
std::optional<WarmState> decode_warm_state(std::span<const std::uint8_t> in, WarmStateError* why);

}  // namespace ftimu
