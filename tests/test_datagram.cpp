// Output datagram: layout as documented in docs/PROTOCOL.md, round trip and
// every decode error.
#include <zlib.h>
#include <catch2/catch.hpp>

#include <array>
#include <cstdint>
#include <cstring>
#include <string>

#include "ftimu/core/protocol/datagram.hpp"

using namespace ftimu;

namespace {

using Buffer = std::array<std::uint8_t, Datagram::kSize>;

Datagram sample_datagram() {
  Datagram d;
  d.sequence = 0xA1B2C3D4u;
  d.status = Datagram::SystemStatus::degraded;
  d.source = Datagram::Source::imu2;
  d.faulty_mask = 0b001;
  d.imu_count = 3;
  d.sample_time_ns = 1'234'567'890'123LL;
  d.publish_time_ns = 1'234'568'000'000LL;
  d.q = {0.9238795325112867, 0.0, 0.0, 0.3826834323650898};  // 45° yaw
  d.euler = {0.01, -0.02, 0.7853981633974483};
  d.rates = {0.1, -0.2, 0.3};
  d.specific_force = {0.05, -0.04, -9.80665};
  d.accel_state = Datagram::AutomatonState::fault_on_imu_1;
  d.gyro_state = Datagram::AutomatonState::alert;
  d.mag_state = Datagram::AutomatonState::undecidable;
  d.link_state = Datagram::AutomatonState::fault_on_imu_3;
  d.reset_counter = 2;
  d.delta_q_reset = {0.99, 0.01, -0.02, 0.1};
  d.imu[0] = {true, false, 1000, 3, 17, 2, 5'000'000, 65535};
  d.imu[1] = {true, true, 1001, 0, 0, 0, 1'000'000, 1};
  d.imu[2] = {true, true, 999, 1, 4, 1, -1};
  return d;
}

Buffer encoded(const Datagram& d) {
  Buffer b{};
  encode(d, b);
  return b;
}

void refresh_crc(Buffer& b) {
  le::put_u32(&b[Datagram::kCrcOffset],
              crc32_ieee(std::span<const std::uint8_t>(b.data(), Datagram::kCrcOffset)));
}

DatagramError error_of(std::span<const std::uint8_t> bytes) {
  DatagramError e = DatagramError::none;
  CHECK_FALSE(decode_datagram(bytes, &e));
  return e;
}

}  // namespace

TEST_CASE("CRC-32 has check value 0xCBF43926 and agrees with zlib", "[datagram]") {
  const std::string s = "123456789";
  const auto* p = reinterpret_cast<const std::uint8_t*>(s.data());
  CHECK(crc32_ieee(std::span<const std::uint8_t>(p, s.size())) == 0xCBF43926u);
  const Buffer b = encoded(sample_datagram());
  CHECK(crc32_ieee(std::span<const std::uint8_t>(b.data(), Datagram::kCrcOffset)) ==
        ::crc32(0L, b.data(), static_cast<uInt>(Datagram::kCrcOffset)));
}

TEST_CASE("datagram round trip preserves every field", "[datagram]") {
  const Datagram d = sample_datagram();
  const Buffer b = encoded(d);
  DatagramError e = DatagramError::bad_crc;
  const auto back = decode_datagram(b, &e);
  REQUIRE(back);
  CHECK(e == DatagramError::none);
  CHECK(*back == d);
}

TEST_CASE("datagram bytes sit at the offsets documented in PROTOCOL.md", "[datagram]") {
  const Buffer b = encoded(sample_datagram());
  CHECK(std::memcmp(b.data(), "FTIM", 4) == 0);
  CHECK(b[4] == 0x01);  // version 1, little-endian
  CHECK(b[5] == 0x00);
  CHECK(b[6] == 0x08);  // size 264 = 0x0108
  CHECK(b[7] == 0x01);
  CHECK(b[8] == 0xD4);  // sequence LSB first
  CHECK(b[11] == 0xA1);
  CHECK(b[12] == 1);  // degraded
  CHECK(b[13] == 2);  // IMU 2
  CHECK(b[14] == 0b001);
  CHECK(b[15] == 3);
  CHECK(le::get_i64(&b[16]) == 1'234'567'890'123LL);
  CHECK(le::get_i64(&b[24]) == 1'234'568'000'000LL);
  CHECK(le::get_f64(&b[32]) == 0.9238795325112867);  // q w
  CHECK(le::get_f64(&b[56]) == 0.3826834323650898);  // q z
  CHECK(le::get_f64(&b[80]) == 0.7853981633974483);  // yaw
  CHECK(le::get_f64(&b[88]) == 0.1);                 // p
  CHECK(le::get_f64(&b[128]) == -9.80665);           // specific force z
  CHECK(b[136] == 2);                                // accel: fault on IMU 1
  CHECK(b[137] == 1);                                // gyro: alert
  CHECK(b[138] == 5);                                // mag: undecidable
  CHECK(b[139] == 4);                                // link: fault on IMU 3
  CHECK(le::get_u32(&b[140]) == 2);                  // reset counter
  CHECK(le::get_f64(&b[144]) == 0.99);               // delta q w
  // IMU 1 record at 176, IMU 3 record at 232.
  CHECK(b[176] == 1);
  CHECK(b[177] == 0);
  CHECK(le::get_u32(&b[180]) == 1000);
  CHECK(le::get_u32(&b[184]) == 3);
  CHECK(le::get_u32(&b[188]) == 17);
  CHECK(le::get_u32(&b[192]) == 2);
  CHECK(le::get_i64(&b[196]) == 5'000'000);
  CHECK(le::get_i64(&b[252]) == -1);
  // 1.0 as float64 little-endian: 00 00 00 00 00 00 F0 3F.
  const Buffer unit = encoded(Datagram{});
  CHECK(unit[38] == 0xF0);
  CHECK(unit[39] == 0x3F);
}

TEST_CASE("decode rejects a wrong magic", "[datagram]") {
  Buffer b = encoded(sample_datagram());
  b[0] = 'X';
  refresh_crc(b);
  CHECK(error_of(b) == DatagramError::bad_magic);
}

TEST_CASE("decode rejects an unsupported version", "[datagram]") {
  Buffer b = encoded(sample_datagram());
  for (std::uint16_t v : {0, 3, 0xFFFF}) {
    le::put_u16(&b[4], v);
    refresh_crc(b);
    CHECK(error_of(b) == DatagramError::unsupported_version);
  }
  // A version 1 datagram that says 2 has version 2's size wrong.
  le::put_u16(&b[4], 2);
  refresh_crc(b);
  CHECK(error_of(b) == DatagramError::bad_size);
}

namespace {

using BufferV2 = std::array<std::uint8_t, Datagram::kSizeV2>;

Datagram sample_v2() {
  Datagram d = sample_datagram();
  d.version = 2;
  d.condition.heading_unaided = true;
  d.condition.accel_source = {2, DatagramCondition::kOwn, DatagramCondition::kOwn};
  d.condition.mag_source = {DatagramCondition::kOwn, DatagramCondition::kNone, 1};
  d.condition.heading_unaided_since_ns = 1'200'000'000'000LL;
  d.condition.no_output_since_ns = -1;
  d.condition.aligning = true;
  d.condition.aligning_since_ns = 900'000'000'000LL;
  d.condition.mag_disturbed = true;
  return d;
}

BufferV2 encoded_v2(const Datagram& d) {
  BufferV2 b{};
  REQUIRE(encode(d, 2, b) == Datagram::kSizeV2);
  return b;
}

void refresh_crc_v2(BufferV2& b) {
  const std::size_t at = Datagram::kSizeV2 - 4;
  le::put_u32(&b[at], crc32_ieee(std::span<const std::uint8_t>(b.data(), at)));
}

}  // namespace

TEST_CASE("version 2 carries version 1's fields and the output's condition", "[datagram]") {
  const Datagram d = sample_v2();
  const BufferV2 b = encoded_v2(d);
  CHECK(le::get_u16(&b[4]) == 2);
  CHECK(le::get_u16(&b[6]) == 296);
  // Version 1's bytes 8-259 are the same in both.
  const Buffer v1 = encoded(d);
  CHECK(std::memcmp(b.data() + 8, v1.data() + 8, 252) == 0);
  // The condition block at the offsets of PROTOCOL.md §1.8.
  CHECK(b[260] == 7);     // heading not aided, aligning, magnetometers disturbed
  CHECK(b[261] == 0x02);  // IMU 1: accelerometer from IMU 2, its own magnetometer
  CHECK(b[262] == 0xF0);  // IMU 2: its own accelerometer, no magnetometer
  CHECK(b[263] == 0x10);  // IMU 3: its own accelerometer, IMU 1's magnetometer
  CHECK(le::get_i64(&b[264]) == 1'200'000'000'000LL);
  CHECK(le::get_i64(&b[272]) == -1);
  CHECK(le::get_i64(&b[280]) == 900'000'000'000LL);
  for (std::size_t i = 288; i < 292; ++i) CHECK(b[i] == 0);
  CHECK(le::get_u32(&b[292]) == crc32_ieee(std::span<const std::uint8_t>(b.data(), 292)));
  const auto back = decode_datagram(b);
  REQUIRE(back);
  CHECK(*back == d);
}

TEST_CASE("a version 1 datagram decodes with version 1 and the default condition", "[datagram]") {
  Datagram d = sample_v2();
  const auto back = decode_datagram(encoded(d));
  REQUIRE(back);
  CHECK(back->version == 1);
  CHECK(back->condition == DatagramCondition{});
  d.version = 1;
  d.condition = {};
  CHECK(*back == d);
}

TEST_CASE("version 2: a sensor source out of range is refused, reserved bits are ignored",
          "[datagram]") {
  BufferV2 b = encoded_v2(sample_v2());
  b[262] = 0x04;  // IMU 4
  refresh_crc_v2(b);
  DatagramError e = DatagramError::none;
  CHECK_FALSE(decode_datagram(b, &e));
  CHECK(e == DatagramError::bad_field);
  b = encoded_v2(sample_v2());
  b[260] |= 0xF8;  // flags of a later addition to version 2
  b[289] = 7;      // a reserved byte
  refresh_crc_v2(b);
  const auto d = decode_datagram(b);
  REQUIRE(d);
  CHECK(d->condition == sample_v2().condition);
  // Its size is its own: 264 bytes that say version 2 are refused.
  b = encoded_v2(sample_v2());
  CHECK_FALSE(decode_datagram(std::span<const std::uint8_t>(b.data(), Datagram::kSize), &e));
  CHECK(e == DatagramError::bad_size);
}

TEST_CASE("encode writes nothing for an unknown version or a short buffer", "[datagram]") {
  BufferV2 b{};
  CHECK(encode(sample_v2(), 3, b) == 0);
  CHECK(encode(sample_v2(), 2, std::span<std::uint8_t>(b.data(), Datagram::kSize)) == 0);
  CHECK(encode(sample_v2(), 1, b) == Datagram::kSize);
}

TEST_CASE("decode rejects a wrong size: short, long, or size field", "[datagram]") {
  const Buffer b = encoded(sample_datagram());
  CHECK(error_of(std::span<const std::uint8_t>(b.data(), 4)) == DatagramError::bad_size);
  CHECK(error_of(std::span<const std::uint8_t>(b.data(), Datagram::kSize - 1)) ==
        DatagramError::bad_size);
  std::array<std::uint8_t, Datagram::kSize + 1> longer{};
  std::copy(b.begin(), b.end(), longer.begin());
  CHECK(error_of(longer) == DatagramError::bad_size);
  Buffer c = b;
  le::put_u16(&c[6], 263);
  refresh_crc(c);
  CHECK(error_of(c) == DatagramError::bad_size);
}

TEST_CASE("decode rejects any single corrupted bit by CRC", "[datagram]") {
  const Buffer good = encoded(sample_datagram());
  // Past the header (so the error is not reported as magic/version/size).
  for (std::size_t i = 8; i < Datagram::kSize; i += 13) {
    Buffer b = good;
    b[i] ^= static_cast<std::uint8_t>(1u << (i % 8));
    INFO("byte " << i);
    CHECK(error_of(b) == DatagramError::bad_crc);
  }
}

TEST_CASE("decode rejects out-of-range enumerations and flags", "[datagram]") {
  for (const std::size_t at :
       {std::size_t{12}, std::size_t{13}, std::size_t{14}, std::size_t{15}, std::size_t{136},
        std::size_t{139}, std::size_t{176}, std::size_t{233}}) {
    Buffer b = encoded(sample_datagram());
    b[at] = 0xEE;
    refresh_crc(b);
    INFO("byte " << at);
    CHECK(error_of(b) == DatagramError::bad_field);
  }
}

TEST_CASE("decode rejects an IMU count of 0", "[datagram]") {
  // Section 1.1: 1-3 IMUs are configured; a producer that says 0 disagrees with it.
  Buffer b = encoded(sample_datagram());
  b[15] = 0;
  refresh_crc(b);
  CHECK(error_of(b) == DatagramError::bad_field);
  b[15] = 1;
  refresh_crc(b);
  CHECK(decode_datagram(b));
}
