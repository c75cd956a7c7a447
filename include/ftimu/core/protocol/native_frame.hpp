// Native frame for custom IMU boards: one IMU sample per COBS-framed packet,
// 0x00 as the delimiter. Layout of the decoded payload (all little-endian,
// floats IEEE-754 binary32), documented in docs/PROTOCOL.md as well:
//
//   off size type     field
//    0   1   u8       magic/version: 0xA1 (high nibble 0xA = magic, low = version 1)
//    1   1   u8       message type: 0x01 = IMU sample
//    2   2   u16      sequence (wraps)
//    4   8   u64      device timestamp, µs
//   12  12   f32[3]   accel x,y,z, body FRD, m/s² (specific force)
//   24  12   f32[3]   gyro  x,y,z, rad/s
//   36  12   f32[3]   mag   x,y,z, gauss
//   48   1   u8       flags: bit 0 = mag valid (new magnetometer reading); others 0
//   49   2   u16      CRC-16/CCITT-FALSE over bytes 0..48
//
// 51 payload bytes → 52 COBS bytes (+ the 0x00 delimiter) on the wire.
// Pure core code: no I/O, no threads, no heap.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

#include "ftimu/core/estimation/imu_sample.hpp"

namespace ftimu {

inline constexpr std::uint8_t kNativeMagicVersion = 0xA1;
inline constexpr std::uint8_t kNativeTypeImu = 0x01;
inline constexpr std::size_t kNativePayloadSize = 51;
// COBS adds one byte per started block of 254 bytes: exactly one here.
inline constexpr std::size_t kNativeEncodedSize = kNativePayloadSize + 1;
inline constexpr std::size_t kNativeWireSize = kNativeEncodedSize + 1;  // with delimiter
inline constexpr std::uint8_t kNativeFlagMagValid = 0x01;

struct NativeImuFrame {
  std::uint16_t seq = 0;
  std::uint64_t device_time_us = 0;
  ImuSample sample;  // t_ns: host time given to the decoder; mag in gauss
};

struct NativeCounters {
  std::uint64_t frames_ok = 0;
  std::uint64_t crc_errors = 0;
  std::uint64_t format_errors = 0;     // bad COBS, wrong length, bad magic/version
  std::uint64_t unknown_messages = 0;  // good magic/CRC, message type we do not know
  std::uint64_t resync_bytes = 0;      // bytes discarded (rejected packets, overlong runs)
  std::uint64_t sequence_gaps = 0;     // times the sequence skipped ahead
  std::uint64_t frames_lost = 0;       // sum of the skips
};

// COBS (Cheshire & Baker 1999). Both return the output length, or nullopt if
// `out` is too small / the input is not valid COBS (a zero byte inside, or a
// code byte pointing past the end).
std::optional<std::size_t> cobs_encode(std::span<const std::uint8_t> in,
                                       std::span<std::uint8_t> out);
std::optional<std::size_t> cobs_decode(std::span<const std::uint8_t> in,
                                       std::span<std::uint8_t> out);

// Writes kNativeWireSize bytes (COBS data followed by the 0x00 delimiter).
void native_encode(const NativeImuFrame& f, std::span<std::uint8_t, kNativeWireSize> out);

class NativeFrameDecoder {
 public:
  // `t_ns`: CLOCK_MONOTONIC when this byte (or the chunk's last byte) was read.
  // Returns a frame when `byte` is the delimiter that closes a good one.
  std::optional<NativeImuFrame> push(std::uint8_t byte, std::int64_t t_ns);

  template <typename OnFrame>
  void feed(std::span<const std::uint8_t> bytes, std::int64_t t_ns, OnFrame&& on_frame) {
    for (const std::uint8_t b : bytes) {
      if (auto f = push(b, t_ns)) on_frame(*f);
    }
  }

  const NativeCounters& counters() const { return counters_; }

 private:
  std::optional<NativeImuFrame> close_packet(std::int64_t t_ns);

  // The last kNativeEncodedSize bytes since the previous delimiter. Only the
  // tail can be a frame, because every frame has the same encoded length: so
  // garbage glued in front of a frame (no delimiter in between) costs nothing.
  std::array<std::uint8_t, kNativeEncodedSize> window_{};
  std::size_t n_ = 0;      // bytes in window_ (≤ kNativeEncodedSize)
  std::size_t start_ = 0;  // index of the oldest byte (ring buffer)
  NativeCounters counters_{};
  bool have_seq_ = false;
  std::uint16_t last_seq_ = 0;
};

}  // namespace ftimu
