#include "ftimu/core/protocol/warm_state.hpp"

#include <cmath>
#include <cstring>

#include "ftimu/core/protocol/crc.hpp"

namespace ftimu {
namespace {

constexpr std::uint8_t kMagic[4] = {'F', 'T', 'W', 'S'};
constexpr std::uint16_t kFormat = 1;

}  // namespace

const char* to_string(WarmStateError e) {
  switch (e) {
    case WarmStateError::kNone:
      return "ok";
    case WarmStateError::kSize:
      return "not this build's size";
    case WarmStateError::kMagic:
      return "not a warm state file";
    case WarmStateError::kLayout:
      return "written by another build";
    case WarmStateError::kCrc:
      return "corrupted (CRC)";
    case WarmStateError::kInvalid:
      return "a value out of range";
  }
  return "?";
}

void encode_warm_state(const WarmState& s, std::span<std::uint8_t, kWarmStateSize> out) {
  std::uint8_t* p = out.data();
  std::memcpy(p, kMagic, 4);
  le::put_u16(p + 4, kFormat);
  le::put_u16(p + 6, s.imu_count);
  le::put_u32(p + 8, static_cast<std::uint32_t>(sizeof(WarmState)));
  le::put_u32(p + 12, static_cast<std::uint32_t>(sizeof(AttitudeFilterState)));
  std::memcpy(p + kWarmStateHeader, &s, sizeof(WarmState));
  const std::size_t crc_at = kWarmStateSize - 4;
  le::put_u32(p + crc_at, crc32_ieee(std::span<const std::uint8_t>(p, crc_at)));
}

std::optional<WarmState> decode_warm_state(std::span<const std::uint8_t> in, WarmStateError* why) {
  auto fail = [&](WarmStateError e) -> std::optional<WarmState> {
    if (why != nullptr) *why = e;
    return std::nullopt;
  };
  if (in.size() != kWarmStateSize) return fail(WarmStateError::kSize);
  const std::uint8_t* p = in.data();
  if (std::memcmp(p, kMagic, 4) != 0) return fail(WarmStateError::kMagic);
  if (le::get_u16(p + 4) != kFormat || le::get_u32(p + 8) != sizeof(WarmState) ||
      le::get_u32(p + 12) != sizeof(AttitudeFilterState))
    return fail(WarmStateError::kLayout);
  const std::size_t crc_at = kWarmStateSize - 4;
  if (le::get_u32(p + crc_at) != crc32_ieee(std::span<const std::uint8_t>(p, crc_at)))
    return fail(WarmStateError::kCrc);
  WarmState s;
  std::memcpy(&s, p + kWarmStateHeader, sizeof(WarmState));
  if (s.imu_count == 0 || s.imu_count > kMaxImus || s.imu_count != le::get_u16(p + 6))
    return fail(WarmStateError::kInvalid);
  if (!plain_bool(s.learning_valid)) return fail(WarmStateError::kInvalid);
  for (const WarmImuState& m : s.imu) {
    if (!plain_bool(m.filter_valid) || !plain_bool(m.align_valid))
      return fail(WarmStateError::kInvalid);
    if (m.filter_valid && !is_valid(m.filter)) return fail(WarmStateError::kInvalid);
    if (m.align_valid && (!m.align.all_finite() || std::abs(m.align.view().norm() - 1.0) > 1e-6))
      return fail(WarmStateError::kInvalid);
  }
  if (why != nullptr) *why = WarmStateError::kNone;
  return s;
}

}  // namespace ftimu
