// The output datagram: voted attitude, rates, specific force and health, one
// UDP datagram per voted sample. Fixed size, little-endian, versioned, CRC-32
// protected. The byte layout is specified in docs/PROTOCOL.md (the document
// is the contract; this file implements it).
//
// Header-only on purpose: the controller integrator includes
// ftimu/client.hpp and needs nothing else from us (no Eigen, no library).
// Fields are written one by one at fixed offsets, never by copying a struct.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

#include "ftimu/core/protocol/crc.hpp"

namespace ftimu {

struct DatagramImuHealth {
  bool present = false;          // configured and its link is open
  bool healthy = false;          // not declared faulty, samples arriving
  std::uint32_t frames = 0;      // good frames received (wraps at 2^32)
  std::uint32_t crc_errors = 0;  // wraps
  std::uint32_t resync_bytes = 0;
  std::uint32_t sequence_gaps = 0;
  std::int64_t last_sample_age_ns = -1;  // publish time − last sample time; −1: none yet
  std::uint16_t rejected = 0;            // samples the ingress checks refused (wraps at 2^16)
  bool operator==(const DatagramImuHealth&) const = default;
};

// Version 2's block after version 1's records (docs/PROTOCOL.md §1.8): the output's
// condition, what a filter of the output runs on.
struct DatagramCondition {
  static constexpr std::uint8_t kOwn = 0;    // a filter's sensor source: its own IMU's
  static constexpr std::uint8_t kNone = 15;  // none (else 1..3: IMU n's)
  bool heading_unaided = false;              // no filter of the output fuses a healthy magnetometer
  std::array<std::uint8_t, 3> accel_source{};  // IMU n's filter's accelerometer
  std::array<std::uint8_t, 3> mag_source{};    // IMU n's filter's magnetometer
  std::int64_t heading_unaided_since_ns = -1;  // sample time it began; −1 while aided
  std::int64_t no_output_since_ns = -1;        // sample time "no valid output" began; −1
  bool aligning = false;  // no filter of the output has its tilt shown yet (flags bit 1)
  // Every filter of the output fed a healthy magnetometer rejects its field as disturbed;
  // heading_unaided too (flags bit 2).
  bool mag_disturbed = false;
  std::int64_t aligning_since_ns = -1;  // sample time it began; −1 while aligned
  bool operator==(const DatagramCondition&) const = default;
};

struct Datagram {
  static constexpr std::array<std::uint8_t, 4> kMagic{'F', 'T', 'I', 'M'};
  static constexpr std::uint16_t kVersion = 1;  // what encode() without a version writes
  static constexpr std::uint16_t kMaxVersion = 2;
  static constexpr std::size_t kSize = 264;  // version 1
  static constexpr std::size_t kSizeV2 = 296;
  static constexpr std::size_t kMaxSize = kSizeV2;
  static constexpr std::size_t kMaxImus = 3;
  static constexpr std::size_t kImuRecordOffset = 176;
  static constexpr std::size_t kImuRecordSize = 28;
  static constexpr std::size_t kCrcOffset = kSize - 4;  // version 1
  static constexpr std::size_t kConditionOffset = 260;  // version 2
  static constexpr std::size_t size_of(std::uint16_t version) {
    return version == 2 ? kSizeV2 : version == 1 ? kSize : 0;
  }

  enum class SystemStatus : std::uint8_t { ok = 0, degraded = 1, no_valid_output = 2 };
  enum class Source : std::uint8_t { none = 0, imu1 = 1, imu2 = 2, imu3 = 3, blend = 4 };
  // One fault automaton (accelerometer, gyroscope, magnetometer or link).
  enum class AutomatonState : std::uint8_t {
    normal = 0,
    alert = 1,
    fault_on_imu_1 = 2,
    fault_on_imu_2 = 3,
    fault_on_imu_3 = 4,
    undecidable = 5,  // a fault is certain but which IMU is not (e.g. both of two)
  };

  std::uint32_t sequence = 0;  // +1 per datagram, wraps
  SystemStatus status = SystemStatus::no_valid_output;
  Source source = Source::none;
  std::uint8_t faulty_mask = 0;            // bit i = IMU i+1 declared faulty
  std::uint8_t imu_count = 0;              // IMUs configured (1..3)
  std::int64_t sample_time_ns = 0;         // CLOCK_MONOTONIC of the voted sample
  std::int64_t publish_time_ns = 0;        // CLOCK_MONOTONIC when sent
  std::array<double, 4> q{1, 0, 0, 0};     // w,x,y,z, body FRD → NED, unit
  std::array<double, 3> euler{};           // roll, pitch, yaw (ZYX), rad
  std::array<double, 3> rates{};           // p, q, r, bias-corrected, rad/s
  std::array<double, 3> specific_force{};  // body FRD, m/s²
  AutomatonState accel_state = AutomatonState::normal;
  AutomatonState gyro_state = AutomatonState::normal;
  AutomatonState mag_state = AutomatonState::normal;
  AutomatonState link_state = AutomatonState::normal;
  std::uint32_t reset_counter = 0;                  // +1 at every output discontinuity
  std::array<double, 4> delta_q_reset{1, 0, 0, 0};  // q_new = delta ⊗ q_old at the last reset
  std::array<DatagramImuHealth, kMaxImus> imu{};
  std::uint16_t version = 1;    // as decoded (encode() is told which to write)
  DatagramCondition condition;  // version 2; the defaults in a version 1 datagram

  bool operator==(const Datagram&) const = default;
};

enum class DatagramError : std::uint8_t {
  none = 0,
  bad_magic,
  unsupported_version,
  bad_size,  // buffer length or size field is not size_of(version)
  bad_crc,
  bad_field,  // CRC good but an enumeration or flag is out of range
};

// Writes `d` as datagram `version` (1 or 2) into `out` (at least size_of(version)
// bytes) and returns its size; 0 for another version or a short buffer.
inline std::size_t encode(const Datagram& d, std::uint16_t version, std::span<std::uint8_t> out) {
  const std::size_t size = Datagram::size_of(version);
  if (size == 0 || out.size() < size) return 0;
  std::uint8_t* p = out.data();
  for (std::size_t i = 0; i < 4; ++i) p[i] = Datagram::kMagic[i];
  le::put_u16(p + 4, version);
  le::put_u16(p + 6, static_cast<std::uint16_t>(size));
  le::put_u32(p + 8, d.sequence);
  p[12] = static_cast<std::uint8_t>(d.status);
  p[13] = static_cast<std::uint8_t>(d.source);
  p[14] = d.faulty_mask;
  p[15] = d.imu_count;
  le::put_i64(p + 16, d.sample_time_ns);
  le::put_i64(p + 24, d.publish_time_ns);
  for (std::size_t i = 0; i < 4; ++i) le::put_f64(p + 32 + 8 * i, d.q[i]);
  for (std::size_t i = 0; i < 3; ++i) {
    le::put_f64(p + 64 + 8 * i, d.euler[i]);
    le::put_f64(p + 88 + 8 * i, d.rates[i]);
    le::put_f64(p + 112 + 8 * i, d.specific_force[i]);
  }
  p[136] = static_cast<std::uint8_t>(d.accel_state);
  p[137] = static_cast<std::uint8_t>(d.gyro_state);
  p[138] = static_cast<std::uint8_t>(d.mag_state);
  p[139] = static_cast<std::uint8_t>(d.link_state);
  le::put_u32(p + 140, d.reset_counter);
  for (std::size_t i = 0; i < 4; ++i) le::put_f64(p + 144 + 8 * i, d.delta_q_reset[i]);
  for (std::size_t k = 0; k < Datagram::kMaxImus; ++k) {
    std::uint8_t* r = p + Datagram::kImuRecordOffset + Datagram::kImuRecordSize * k;
    const DatagramImuHealth& h = d.imu[k];
    r[0] = h.present ? 1 : 0;
    r[1] = h.healthy ? 1 : 0;
    le::put_u16(r + 2, h.rejected);  // was reserved (0): version 1 decoders ignore it
    le::put_u32(r + 4, h.frames);
    le::put_u32(r + 8, h.crc_errors);
    le::put_u32(r + 12, h.resync_bytes);
    le::put_u32(r + 16, h.sequence_gaps);
    le::put_i64(r + 20, h.last_sample_age_ns);
  }
  if (version == 2) {
    const DatagramCondition& c = d.condition;
    std::uint8_t* x = p + Datagram::kConditionOffset;
    x[0] = static_cast<std::uint8_t>((c.heading_unaided ? 1u : 0u) | (c.aligning ? 2u : 0u) |
                                     (c.mag_disturbed ? 4u : 0u));
    for (std::size_t k = 0; k < Datagram::kMaxImus; ++k)
      x[1 + k] = static_cast<std::uint8_t>((c.accel_source[k] & 0x0F) | (c.mag_source[k] << 4));
    le::put_i64(x + 4, c.heading_unaided_since_ns);
    le::put_i64(x + 12, c.no_output_since_ns);
    le::put_i64(x + 20, c.aligning_since_ns);
    for (std::size_t k = 28; k < 32; ++k) x[k] = 0;  // reserved
  }
  const std::size_t crc_at = size - 4;
  le::put_u32(p + crc_at, crc32_ieee(std::span<const std::uint8_t>(p, crc_at)));
  return size;
}

// Version 1 (264 bytes), as every release before version 2 wrote it.
inline void encode(const Datagram& d, std::span<std::uint8_t, Datagram::kSize> out) {
  encode(d, 1, std::span<std::uint8_t>(out));
}

// Checks, in this order: header length, magic, version, size, CRC, field
// ranges. `error` (optional) receives the reason when nullopt is returned.
inline std::optional<Datagram> decode_datagram(std::span<const std::uint8_t> in,
                                               DatagramError* error = nullptr) {
  auto fail = [&](DatagramError e) -> std::optional<Datagram> {
    if (error != nullptr) *error = e;
    return std::nullopt;
  };
  if (error != nullptr) *error = DatagramError::none;
  if (in.size() < 8) return fail(DatagramError::bad_size);
  const std::uint8_t* p = in.data();
  for (std::size_t i = 0; i < 4; ++i) {
    if (p[i] != Datagram::kMagic[i]) return fail(DatagramError::bad_magic);
  }
  const std::uint16_t version = le::get_u16(p + 4);
  const std::size_t size = Datagram::size_of(version);
  if (size == 0) return fail(DatagramError::unsupported_version);
  if (le::get_u16(p + 6) != size || in.size() != size) return fail(DatagramError::bad_size);
  const std::size_t crc_at = size - 4;
  if (le::get_u32(p + crc_at) != crc32_ieee(std::span<const std::uint8_t>(p, crc_at)))
    return fail(DatagramError::bad_crc);

  // A CRC-valid datagram with an out-of-range enumeration comes from a
  // producer that disagrees with this version of the protocol: refuse it
  // rather than hand the controller a value it cannot switch on.
  auto state_ok = [](std::uint8_t v) { return v <= 5; };
  if (p[12] > 2 || p[13] > 4 || p[15] < 1 || p[15] > Datagram::kMaxImus || (p[14] & 0xF8) != 0 ||
      !state_ok(p[136]) || !state_ok(p[137]) || !state_ok(p[138]) || !state_ok(p[139])) {
    return fail(DatagramError::bad_field);
  }

  Datagram d;
  d.version = version;
  d.sequence = le::get_u32(p + 8);
  d.status = static_cast<Datagram::SystemStatus>(p[12]);
  d.source = static_cast<Datagram::Source>(p[13]);
  d.faulty_mask = p[14];
  d.imu_count = p[15];
  d.sample_time_ns = le::get_i64(p + 16);
  d.publish_time_ns = le::get_i64(p + 24);
  for (std::size_t i = 0; i < 4; ++i) d.q[i] = le::get_f64(p + 32 + 8 * i);
  for (std::size_t i = 0; i < 3; ++i) {
    d.euler[i] = le::get_f64(p + 64 + 8 * i);
    d.rates[i] = le::get_f64(p + 88 + 8 * i);
    d.specific_force[i] = le::get_f64(p + 112 + 8 * i);
  }
  d.accel_state = static_cast<Datagram::AutomatonState>(p[136]);
  d.gyro_state = static_cast<Datagram::AutomatonState>(p[137]);
  d.mag_state = static_cast<Datagram::AutomatonState>(p[138]);
  d.link_state = static_cast<Datagram::AutomatonState>(p[139]);
  d.reset_counter = le::get_u32(p + 140);
  for (std::size_t i = 0; i < 4; ++i) d.delta_q_reset[i] = le::get_f64(p + 144 + 8 * i);
  for (std::size_t k = 0; k < Datagram::kMaxImus; ++k) {
    const std::uint8_t* r = p + Datagram::kImuRecordOffset + Datagram::kImuRecordSize * k;
    if (r[0] > 1 || r[1] > 1) return fail(DatagramError::bad_field);
    DatagramImuHealth& h = d.imu[k];
    h.present = r[0] == 1;
    h.healthy = r[1] == 1;
    h.rejected = le::get_u16(r + 2);
    h.frames = le::get_u32(r + 4);
    h.crc_errors = le::get_u32(r + 8);
    h.resync_bytes = le::get_u32(r + 12);
    h.sequence_gaps = le::get_u32(r + 16);
    h.last_sample_age_ns = le::get_i64(r + 20);
  }
  if (version == 2) {
    // Bits 2-7 of the flags and the reserved bytes are left for later additions to
    // version 2 and ignored here; a source out of range is a producer that disagrees.
    const std::uint8_t* x = p + Datagram::kConditionOffset;
    DatagramCondition& c = d.condition;
    auto source_ok = [](unsigned v) { return v <= 3 || v == DatagramCondition::kNone; };
    c.heading_unaided = (x[0] & 1u) != 0;
    for (std::size_t k = 0; k < Datagram::kMaxImus; ++k) {
      const unsigned a = x[1 + k] & 0x0Fu, m = x[1 + k] >> 4;
      if (!source_ok(a) || !source_ok(m)) return fail(DatagramError::bad_field);
      c.accel_source[k] = static_cast<std::uint8_t>(a);
      c.mag_source[k] = static_cast<std::uint8_t>(m);
    }
    c.heading_unaided_since_ns = le::get_i64(x + 4);
    c.no_output_since_ns = le::get_i64(x + 12);
    c.aligning = (x[0] & 2u) != 0;
    c.mag_disturbed = (x[0] & 4u) != 0;
    c.aligning_since_ns = le::get_i64(x + 20);
  }
  return d;
}

static_assert(Datagram::kImuRecordOffset + Datagram::kMaxImus * Datagram::kImuRecordSize ==
                  Datagram::kCrcOffset,
              "the per-IMU records end where version 1's CRC begins");
static_assert(Datagram::kConditionOffset + 32 + 4 == Datagram::kSizeV2,
              "version 2: the condition block (32 bytes) and the CRC");

}  // namespace ftimu
