// Checksums and little-endian byte access shared by the wire codecs (MAVLink,
// native frame, output datagram). Header-only and constexpr so that the
// subscriber client (include/ftimu/client.hpp) needs no library to link.
//
// Byte access goes through shifts rather than memcpy of host values: the wire
// formats are little-endian whatever the host is, and no struct is ever copied
// onto the wire (padding and endianness would leak into the protocol).
#pragma once

#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <span>

namespace ftimu {

// ---- CRC-16 as used by MAVLink ("X.25" in the MAVLink sources; in the CRC
// catalogue it is CRC-16/MCRF4XX: poly 0x1021 reflected, init 0xFFFF, no
// xorout; check value for "123456789" is 0x6F91). One byte at a time because
// MAVLink folds the CRC_EXTRA byte in after the frame bytes.
constexpr std::uint16_t crc16_mcrf4xx_update(std::uint16_t crc, std::uint8_t byte) {
  std::uint8_t tmp = static_cast<std::uint8_t>(byte ^ (crc & 0xFFu));
  tmp = static_cast<std::uint8_t>(tmp ^ (tmp << 4));
  return static_cast<std::uint16_t>((crc >> 8) ^ (tmp << 8) ^ (tmp << 3) ^ (tmp >> 4));
}

constexpr std::uint16_t crc16_mcrf4xx(std::span<const std::uint8_t> data,
                                      std::uint16_t crc = 0xFFFF) {
  for (const std::uint8_t b : data) crc = crc16_mcrf4xx_update(crc, b);
  return crc;
}

// ---- CRC-16/CCITT-FALSE (native IMU frame): poly 0x1021, init 0xFFFF, not
// reflected, no xorout; check value for "123456789" is 0x29B1. Bitwise: the
// frames are ~50 bytes, a table would buy nothing measurable.
constexpr std::uint16_t crc16_ccitt_false_update(std::uint16_t crc, std::uint8_t byte) {
  crc = static_cast<std::uint16_t>(crc ^ (static_cast<std::uint16_t>(byte) << 8));
  for (int i = 0; i < 8; ++i) {
    crc = (crc & 0x8000u) ? static_cast<std::uint16_t>((crc << 1) ^ 0x1021u)
                          : static_cast<std::uint16_t>(crc << 1);
  }
  return crc;
}

constexpr std::uint16_t crc16_ccitt_false(std::span<const std::uint8_t> data) {
  std::uint16_t crc = 0xFFFF;
  for (const std::uint8_t b : data) crc = crc16_ccitt_false_update(crc, b);
  return crc;
}

// ---- CRC-32 (IEEE 802.3 / zlib / Python binascii.crc32): poly 0x04C11DB7
// reflected (0xEDB88320), init and xorout 0xFFFFFFFF; check value 0xCBF43926.
// Chosen for the output datagram because every language has it built in, so a
// third-party decoder needs no custom checksum code.
namespace detail {
constexpr std::array<std::uint32_t, 256> make_crc32_table() {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t n = 0; n < 256; ++n) {
    std::uint32_t c = n;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? (0xEDB88320u ^ (c >> 1)) : (c >> 1);
    table[n] = c;
  }
  return table;
}
inline constexpr std::array<std::uint32_t, 256> kCrc32Table = make_crc32_table();
}  // namespace detail

constexpr std::uint32_t crc32_ieee(std::span<const std::uint8_t> data) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (const std::uint8_t b : data) c = detail::kCrc32Table[(c ^ b) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

// ---- Little-endian field access. `p` must point at `sizeof(T)` valid bytes;
// the callers check lengths once per message, not per field.
namespace le {

constexpr void put_u8(std::uint8_t* p, std::uint8_t v) {
  p[0] = v;
}
constexpr void put_u16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
constexpr void put_u32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
constexpr void put_u64(std::uint8_t* p, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
constexpr void put_i16(std::uint8_t* p, std::int16_t v) {
  put_u16(p, static_cast<std::uint16_t>(v));
}
constexpr void put_i64(std::uint8_t* p, std::int64_t v) {
  put_u64(p, static_cast<std::uint64_t>(v));
}
constexpr void put_f32(std::uint8_t* p, float v) {
  put_u32(p, std::bit_cast<std::uint32_t>(v));
}
constexpr void put_f64(std::uint8_t* p, double v) {
  put_u64(p, std::bit_cast<std::uint64_t>(v));
}

constexpr std::uint8_t get_u8(const std::uint8_t* p) {
  return p[0];
}
constexpr std::uint16_t get_u16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}
constexpr std::uint32_t get_u32(const std::uint8_t* p) {
  std::uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}
constexpr std::uint64_t get_u64(const std::uint8_t* p) {
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}
constexpr std::int16_t get_i16(const std::uint8_t* p) {
  return static_cast<std::int16_t>(get_u16(p));
}
constexpr std::int64_t get_i64(const std::uint8_t* p) {
  return static_cast<std::int64_t>(get_u64(p));
}
constexpr float get_f32(const std::uint8_t* p) {
  return std::bit_cast<float>(get_u32(p));
}
constexpr double get_f64(const std::uint8_t* p) {
  return std::bit_cast<double>(get_u64(p));
}

}  // namespace le
}  // namespace ftimu
