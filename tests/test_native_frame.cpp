// Native IMU frame: COBS + CRC-16/CCITT-FALSE, against a frame built by an
// independent Python script (struct.pack, its own COBS and CRC routines).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "ftimu/core/protocol/crc.hpp"
#include "ftimu/core/protocol/native_frame.hpp"

using namespace ftimu;

namespace {

using Bytes = std::vector<std::uint8_t>;

// Python: p = struct.pack('<BBHQ9fB', 0xA1, 0x01, 0x1234, 1_000_000, 0.0, 0.5,
// -9.75, 0.001, -0.002, 0.0, 0.25, 0.0, 0.5, 1); p += struct.pack('<H',
// crc16_ccitt_false(p)); frame = cobs(p) + b'\x00'.
const Bytes kFrame = {0x08, 0xA1, 0x01, 0x34, 0x12, 0x40, 0x42, 0x0F, 0x01, 0x01, 0x01,
                      0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x02, 0x3F, 0x01,
                      0x0B, 0x1C, 0xC1, 0x6F, 0x12, 0x83, 0x3A, 0x6F, 0x12, 0x03, 0xBB,
                      0x01, 0x01, 0x01, 0x01, 0x01, 0x03, 0x80, 0x3E, 0x01, 0x01, 0x01,
                      0x01, 0x01, 0x01, 0x05, 0x3F, 0x01, 0xC5, 0x36, 0x00};

NativeImuFrame reference_frame() {
  NativeImuFrame f;
  f.seq = 0x1234;
  f.device_time_us = 1'000'000;
  f.sample.accel = Vec3(0.0, 0.5, -9.75);
  f.sample.gyro = Vec3(0.001f, -0.002f, 0.0);  // as float32, like the wire
  f.sample.mag = Vec3(0.25, 0.0, 0.5);
  f.sample.mag_valid = true;
  return f;
}

Bytes encode(const NativeImuFrame& f) {
  std::array<std::uint8_t, kNativeWireSize> buf{};
  native_encode(f, buf);
  return Bytes(buf.begin(), buf.end());
}

std::vector<NativeImuFrame> decode_all(NativeFrameDecoder& d, const Bytes& bytes,
                                       std::int64_t t_ns = 0) {
  std::vector<NativeImuFrame> out;
  d.feed(bytes, t_ns, [&](const NativeImuFrame& f) { out.push_back(f); });
  return out;
}

}  // namespace

TEST_CASE("CRC-16/CCITT-FALSE has check value 0x29B1", "[native]") {
  const std::string s = "123456789";
  CHECK(crc16_ccitt_false(std::span<const std::uint8_t>(
            reinterpret_cast<const std::uint8_t*>(s.data()), s.size())) == 0x29B1);
}

TEST_CASE("COBS round-trips zeros, runs of 254 and empty input", "[native]") {
  std::vector<Bytes> inputs{{}, {0x00}, {0x00, 0x00}, {0x11, 0x22, 0x00, 0x33}};
  Bytes run254(254, 0x07);
  Bytes run300(300, 0x09);
  run300[100] = 0;
  inputs.push_back(run254);
  inputs.push_back(run300);
  for (const Bytes& in : inputs) {
    std::array<std::uint8_t, 400> enc{};
    std::array<std::uint8_t, 400> dec{};
    const auto n = cobs_encode(in, enc);
    REQUIRE(n);
    CHECK(std::none_of(enc.begin(), enc.begin() + static_cast<std::ptrdiff_t>(*n),
                       [](std::uint8_t b) { return b == 0; }));
    const auto m = cobs_decode(std::span<const std::uint8_t>(enc.data(), *n), dec);
    REQUIRE(m);
    CHECK(Bytes(dec.begin(), dec.begin() + static_cast<std::ptrdiff_t>(*m)) == in);
  }
  // Known encodings (Cheshire & Baker; Wikipedia "Consistent Overhead Byte Stuffing").
  std::array<std::uint8_t, 8> enc{};
  const Bytes in{0x11, 0x22, 0x00, 0x33};
  REQUIRE(cobs_encode(in, enc) == std::optional<std::size_t>(5));
  CHECK(Bytes(enc.begin(), enc.begin() + 5) == Bytes{0x03, 0x11, 0x22, 0x02, 0x33});
}

TEST_CASE("COBS decoding rejects a zero inside and a code past the end", "[native]") {
  std::array<std::uint8_t, 16> out{};
  CHECK_FALSE(cobs_decode(Bytes{0x03, 0x11, 0x00}, out));
  CHECK_FALSE(cobs_decode(Bytes{0x05, 0x11, 0x22}, out));
}

TEST_CASE("the encoder produces the independently built frame byte for byte", "[native]") {
  CHECK(encode(reference_frame()) == kFrame);
}

TEST_CASE("decoding the reference frame gives SI values, sequence and host time", "[native]") {
  NativeFrameDecoder d;
  const auto frames = decode_all(d, kFrame, 777);
  REQUIRE(frames.size() == 1);
  const NativeImuFrame& f = frames[0];
  CHECK(f.seq == 0x1234);
  CHECK(f.device_time_us == 1'000'000);
  CHECK(f.sample.t_ns == 777);
  CHECK(f.sample.accel.z() == -9.75);
  CHECK(f.sample.gyro.y() == Approx(-0.002));
  CHECK(f.sample.mag.z() == 0.5);
  CHECK(f.sample.mag_valid);
  CHECK(d.counters().frames_ok == 1);
}

TEST_CASE("a corrupted frame counts a CRC error and the next frame decodes", "[native]") {
  Bytes bad = kFrame;
  bad[20] ^= 0x01;  // a data byte (not a COBS code, not the delimiter)
  NativeFrameDecoder d;
  const auto frames = decode_all(d, [&] {
    Bytes b = bad;
    b.insert(b.end(), kFrame.begin(), kFrame.end());
    return b;
  }());
  CHECK(frames.size() == 1);
  CHECK(d.counters().crc_errors == 1);
  CHECK(d.counters().resync_bytes == kNativeEncodedSize);
}

TEST_CASE("a truncated frame is a format error and costs only itself", "[native]") {
  Bytes stream(kFrame.begin(), kFrame.begin() + 20);
  stream.push_back(0x00);  // delimiter arrives early (bytes lost on the line)
  stream.insert(stream.end(), kFrame.begin(), kFrame.end());
  NativeFrameDecoder d;
  CHECK(decode_all(d, stream).size() == 1);
  CHECK(d.counters().format_errors == 1);
  CHECK(d.counters().resync_bytes == 20);
}

TEST_CASE("garbage glued in front of a frame is discarded and the frame kept", "[native]") {
  // No delimiter between garbage and frame: only the frame-sized tail can be a
  // frame, so the garbage is dropped byte by byte.
  Bytes stream{0x00};
  for (int i = 0; i < 100; ++i) stream.push_back(static_cast<std::uint8_t>(1 + (i * 37) % 255));
  stream.insert(stream.end(), kFrame.begin(), kFrame.end());
  // And garbage with zeros in it: short packets, rejected.
  for (const std::uint8_t b : {0x05, 0x00, 0x33, 0x44, 0x00, 0x00}) stream.push_back(b);
  stream.insert(stream.end(), kFrame.begin(), kFrame.end());
  NativeFrameDecoder d;
  CHECK(decode_all(d, stream).size() == 2);
  CHECK(d.counters().resync_bytes == 100 + 3);
  CHECK(d.counters().format_errors == 2);
}

TEST_CASE("wrong magic/version is a format error, unknown type is counted", "[native]") {
  auto with_header = [](std::uint8_t magic, std::uint8_t type) {
    std::array<std::uint8_t, kNativePayloadSize> p{};
    p[0] = magic;
    p[1] = type;
    p[4] = 1;
    le::put_u16(&p[49], crc16_ccitt_false(std::span<const std::uint8_t>(p.data(), 49)));
    std::array<std::uint8_t, kNativeWireSize> w{};
    const auto n = cobs_encode(p, w);
    Bytes b(w.begin(), w.begin() + static_cast<std::ptrdiff_t>(*n));
    b.push_back(0);
    return b;
  };
  NativeFrameDecoder d;
  CHECK(decode_all(d, with_header(0xA2, kNativeTypeImu)).empty());
  CHECK(decode_all(d, with_header(kNativeMagicVersion, 0x7F)).empty());
  CHECK(d.counters().format_errors == 1);
  CHECK(d.counters().unknown_messages == 1);
  CHECK(d.counters().frames_ok == 0);
}

TEST_CASE("native sequence gaps are counted across the 16-bit wrap", "[native]") {
  NativeFrameDecoder d;
  NativeImuFrame f = reference_frame();
  for (const std::uint16_t seq : {65534, 65535, 1, 2, 10}) {  // misses 0 and 3..9
    f.seq = seq;
    CHECK(decode_all(d, encode(f)).size() == 1);
  }
  CHECK(d.counters().sequence_gaps == 2);
  CHECK(d.counters().frames_lost == 8);
}

TEST_CASE("round trip keeps mag_valid false and float32 values", "[native]") {
  NativeImuFrame f = reference_frame();
  f.sample.mag_valid = false;
  f.sample.accel = Vec3(1.5, -2.25, 3.125);
  NativeFrameDecoder d;
  const auto frames = decode_all(d, encode(f));
  REQUIRE(frames.size() == 1);
  CHECK_FALSE(frames[0].sample.mag_valid);
  CHECK(frames[0].sample.accel == f.sample.accel);
}

// Regression (fuzz_native_frame, fuzz/corpus/native_frame/regression-nan-mag-valid):
// a CRC-valid frame flagging a NaN magnetometer as valid came out mag_valid, and
// the voter would have voted on NaN; the MAVLink parser already cleared it.
TEST_CASE("a flagged but non-finite magnetometer is not valid", "[native]") {
  NativeImuFrame f = reference_frame();
  for (const double bad : {std::nan(""), HUGE_VAL}) {
    f.sample.mag = Vec3(0.25, bad, 0.5);  // HUGE_VAL: float32 +inf on the wire
    NativeFrameDecoder d;
    const auto frames = decode_all(d, encode(f));
    REQUIRE(frames.size() == 1);  // the accelerometer and gyro still count
    CHECK_FALSE(frames[0].sample.mag_valid);
  }
}
