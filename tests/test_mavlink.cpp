// MAVLink parser/encoder against frames built independently of our encoder:
// published test vectors and frames computed by a separate Python script
// (struct.pack + its own X.25 routine; see each vector's comment).
#include <catch2/catch.hpp>

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "ftimu/core/protocol/crc.hpp"
#include "ftimu/core/protocol/mavlink.hpp"

using namespace ftimu;

namespace {

using Bytes = std::vector<std::uint8_t>;

std::vector<MavlinkFrame> parse_all(MavlinkParser& p, const Bytes& bytes) {
  std::vector<MavlinkFrame> out;
  p.feed(bytes, [&](const MavlinkFrame& f) { out.push_back(f); });
  return out;
}

Bytes cat(std::initializer_list<Bytes> parts) {
  Bytes out;
  for (const auto& p : parts) out.insert(out.end(), p.begin(), p.end());
  return out;
}

// Published vectors: mavlink/rust-mavlink, tests/v2_encode_decode_tests.rs
// (HEARTBEAT_V2) and tests/v1_encode_decode_tests.rs (HEARTBEAT_V1): seq 239,
// sys 1, comp 1, custom_mode 5, type 2, autopilot 3, base_mode 0x59,
// system_status 3, mavlink_version 3.
const Bytes kRustHeartbeatV2 = {0xFD, 0x09, 0x00, 0x00, 0xEF, 0x01, 0x01, 0x00, 0x00, 0x00, 0x05,
                                0x00, 0x00, 0x00, 0x02, 0x03, 0x59, 0x03, 0x03, 0x10, 0xF0};
const Bytes kRustHeartbeatV1 = {0xFE, 0x09, 0xEF, 0x01, 0x01, 0x00, 0x05, 0x00, 0x00,
                                0x00, 0x02, 0x03, 0x59, 0x03, 0x03, 0xF1, 0xD7};
// Published on https://brucebotstudio.com/single-post/2015/10/17/mavlink
// ("Pack example (Heartbeat)"): seq 0x4E, type 2, autopilot 3, base_mode 0x51,
// system_status 4.
const Bytes kBlogHeartbeatV1 = {0xFE, 0x09, 0x4E, 0x01, 0x01, 0x00, 0x00, 0x00, 0x00,
                                0x00, 0x02, 0x03, 0x51, 0x04, 0x03, 0x1C, 0x7F};

// Python: struct.pack('<Q13fHB', 123456789012, 0.25, -0.5, -9.75, 0.01, -0.02,
// 0.03, 0.21, -0.04, 0.42, 1013.25, 0.5, 120.0, 25.5, 0x1FFF, 2), v2, seq 7,
// sys 1, comp 200, CRC_EXTRA 93.
const Bytes kHighresV2 = {
    0xFD, 0x3F, 0x00, 0x00, 0x07, 0x01, 0xC8, 0x69, 0x00, 0x00, 0x14, 0x1A, 0x99, 0xBE, 0x1C,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x80, 0x3E, 0x00, 0x00, 0x00, 0xBF, 0x00, 0x00, 0x1C, 0xC1,
    0x0A, 0xD7, 0x23, 0x3C, 0x0A, 0xD7, 0xA3, 0xBC, 0x8F, 0xC2, 0xF5, 0x3C, 0x3D, 0x0A, 0x57,
    0x3E, 0x0A, 0xD7, 0x23, 0xBD, 0x3D, 0x0A, 0xD7, 0x3E, 0x00, 0x50, 0x7D, 0x44, 0x00, 0x00,
    0x00, 0x3F, 0x00, 0x00, 0xF0, 0x42, 0x00, 0x00, 0xCC, 0x41, 0xFF, 0x1F, 0x02, 0xBA, 0xEB};
// Same script: time 5000, accel (0,0,-9.80665), mag (0.2,0,0.4), everything
// else 0, fields_updated 0x003F (accel and gyro only), id 0: zero-truncated to
// 61 bytes, seq 8.
const Bytes kHighresNoMagV2 = {
    0xFD, 0x3D, 0x00, 0x00, 0x08, 0x01, 0xC8, 0x69, 0x00, 0x00, 0x88, 0x13, 0x00, 0x00, 0x00,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x0A, 0xE8, 0x1C, 0xC1,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xCD, 0xCC, 0x4C,
    0x3E, 0x00, 0x00, 0x00, 0x00, 0xCD, 0xCC, 0xCC, 0x3E, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x3F, 0xC0, 0x37};
// SCALED_IMU2 as MAVLink 1: struct.pack('<I9h', 4242, 10, -20, -1000, 5, -6,
// 7, 210, -40, 420), seq 200, sys 3, comp 1, CRC_EXTRA 76.
const Bytes kScaledImu2V1 = {0xFE, 0x16, 0xC8, 0x03, 0x01, 0x74, 0x92, 0x10, 0x00, 0x00,
                             0x0A, 0x00, 0xEC, 0xFF, 0x18, 0xFC, 0x05, 0x00, 0xFA, 0xFF,
                             0x07, 0x00, 0xD2, 0x00, 0xD8, 0xFF, 0xA4, 0x01, 0xD2, 0xA6};
// SCALED_IMU3, v2, signed (incompat 0x01): struct.pack('<I10h', 99, 1, 2,
// -1001, 3, 4, 5, 100, 200, 300, 2500), seq 9, then a 13-byte signature that
// deliberately contains 0xFD and 0xFE.
const Bytes kScaledImu3SignedV2 = {0xFD, 0x18, 0x01, 0x00, 0x09, 0x01, 0x01, 0x81, 0x00, 0x00,
                                   0x63, 0x00, 0x00, 0x00, 0x01, 0x00, 0x02, 0x00, 0x17, 0xFC,
                                   0x03, 0x00, 0x04, 0x00, 0x05, 0x00, 0x64, 0x00, 0xC8, 0x00,
                                   0x2C, 0x01, 0xC4, 0x09, 0x57, 0xC9, 0x01, 0x87, 0xD6, 0x12,
                                   0x00, 0x00, 0x00, 0xA5, 0x5A, 0x00, 0xFD, 0xFE, 0x11};
// SCALED_IMU, v2: struct.pack('<I10h', 77, 100, -200, -980, 11, -12, 13, 250,
// 256, 0, 0): zmag and temperature zero, so the payload is cut to 20 bytes.
const Bytes kScaledImuTruncatedV2 = {
    0xFD, 0x14, 0x00, 0x00, 0x0A, 0x01, 0x01, 0x1A, 0x00, 0x00, 0x4D, 0x00, 0x00, 0x00, 0x64, 0x00,
    0x38, 0xFF, 0x2C, 0xFC, 0x0B, 0x00, 0xF4, 0xFF, 0x0D, 0x00, 0xFA, 0x00, 0x00, 0x01, 0x9F, 0x33};

// CRC_EXTRA as mavgen computes it: X.25 over "NAME " then "type name " for
// each base field in wire order (extensions excluded), folded to one byte.
std::uint8_t crc_extra_of(const std::string& name,
                          const std::vector<std::pair<std::string, std::string>>& fields) {
  std::string s = name + " ";
  for (const auto& [type, field] : fields) s += type + " " + field + " ";
  const std::uint16_t crc = crc16_mcrf4xx(
      std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(s.data()), s.size()));
  return static_cast<std::uint8_t>((crc & 0xFF) ^ (crc >> 8));
}

}  // namespace

TEST_CASE("MAVLink checksum is CRC-16/MCRF4XX with check value 0x6F91", "[mavlink]") {
  const std::string s = "123456789";
  CHECK(crc16_mcrf4xx(std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(s.data()),
                                                    s.size())) == 0x6F91);
}

TEST_CASE("CRC_EXTRA values follow from the common.xml message definitions", "[mavlink]") {
  using F = std::vector<std::pair<std::string, std::string>>;
  F scaled{{"uint32_t", "time_boot_ms"}};
  F highres{{"uint64_t", "time_usec"}};
  for (const char* q : {"acc", "gyro", "mag"}) {
    for (const char* a : {"x", "y", "z"}) {
      scaled.emplace_back("int16_t", std::string(a) + q);
      highres.emplace_back("float", std::string(a) + q);
    }
  }
  for (const char* f : {"abs_pressure", "diff_pressure", "pressure_alt", "temperature"}) {
    highres.emplace_back("float", f);
  }
  highres.emplace_back("uint16_t", "fields_updated");
  // Wire order, not XML order: custom_mode (uint32) moves ahead of the uint8s.
  const F heartbeat{{"uint32_t", "custom_mode"},  {"uint8_t", "type"},
                    {"uint8_t", "autopilot"},     {"uint8_t", "base_mode"},
                    {"uint8_t", "system_status"}, {"uint8_t", "mavlink_version"}};
  const F attitude{{"uint32_t", "time_boot_ms"},
                   {"float", "q1"},
                   {"float", "q2"},
                   {"float", "q3"},
                   {"float", "q4"},
                   {"float", "rollspeed"},
                   {"float", "pitchspeed"},
                   {"float", "yawspeed"}};

  struct Expect {
    std::uint32_t id;
    std::uint8_t crc_extra;  // MAVLINK_MSG_ID_<NAME>_CRC in mavlink/c_library_v2
    std::uint8_t computed;
  };
  const std::vector<Expect> cases{
      {0, 50, crc_extra_of("HEARTBEAT", heartbeat)},
      {26, 170, crc_extra_of("SCALED_IMU", scaled)},
      {31, 246, crc_extra_of("ATTITUDE_QUATERNION", attitude)},
      {105, 93, crc_extra_of("HIGHRES_IMU", highres)},
      {116, 76, crc_extra_of("SCALED_IMU2", scaled)},
      {129, 46, crc_extra_of("SCALED_IMU3", scaled)},
  };
  for (const auto& c : cases) {
    INFO("msgid " << c.id);
    const MavlinkMessageInfo* info = mavlink_message_info(c.id);
    REQUIRE(info != nullptr);
    CHECK(c.computed == c.crc_extra);
    CHECK(info->crc_extra == c.crc_extra);
  }
  CHECK(mavlink_message_info(76) == nullptr);
}

TEST_CASE("published HEARTBEAT frames (v1 and v2) parse with the right fields", "[mavlink]") {
  for (const Bytes* frame : {&kRustHeartbeatV2, &kRustHeartbeatV1, &kBlogHeartbeatV1}) {
    MavlinkParser p;
    const auto frames = parse_all(p, *frame);
    REQUIRE(frames.size() == 1);
    CHECK(frames[0].version == ((*frame)[0] == 0xFD ? 2 : 1));
    CHECK(frames[0].sysid == 1);
    CHECK(frames[0].compid == 1);
    const auto hb = decode_heartbeat(frames[0]);
    REQUIRE(hb);
    CHECK(hb->type == 2);
    CHECK(hb->autopilot == 3);
    CHECK(hb->mavlink_version == 3);
    CHECK(p.counters().frames_ok == 1);
    CHECK(p.counters().resync_bytes == 0);
  }
  MavlinkParser p;
  const auto hb = decode_heartbeat(parse_all(p, kRustHeartbeatV2).at(0));
  CHECK(hb->custom_mode == 5);
  CHECK(hb->base_mode == 0x59);
  CHECK(hb->system_status == 3);
}

TEST_CASE("encoder reproduces the published HEARTBEAT frames byte for byte", "[mavlink]") {
  MavHeartbeat hb;
  hb.custom_mode = 5;
  hb.type = 2;
  hb.autopilot = 3;
  hb.base_mode = 0x59;
  hb.system_status = 3;
  std::array<std::uint8_t, kMavlinkMaxFrame> buf{};
  const std::size_t n2 = mavlink_encode({.seq = 239, .sysid = 1, .compid = 1}, hb, buf);
  CHECK(Bytes(buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(n2)) == kRustHeartbeatV2);
  const std::size_t n1 =
      mavlink_encode({.seq = 239, .sysid = 1, .compid = 1, .version = 1}, hb, buf);
  CHECK(Bytes(buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(n1)) == kRustHeartbeatV1);
}

TEST_CASE("encoder output matches independently built IMU frames", "[mavlink]") {
  std::array<std::uint8_t, kMavlinkMaxFrame> buf{};
  auto bytes = [&](std::size_t n) {
    return Bytes(buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(n));
  };

  MavHighresImu h;
  h.time_usec = 123456789012ULL;
  h.acc = {0.25f, -0.5f, -9.75f};
  h.gyro = {0.01f, -0.02f, 0.03f};
  h.mag = {0.21f, -0.04f, 0.42f};
  h.abs_pressure = 1013.25f;
  h.diff_pressure = 0.5f;
  h.pressure_alt = 120.0f;
  h.temperature = 25.5f;
  h.fields_updated = 0x1FFF;
  h.id = 2;
  CHECK(bytes(mavlink_encode({.seq = 7, .sysid = 1, .compid = 200}, h, buf)) == kHighresV2);

  MavScaledImu s;
  s.time_boot_ms = 4242;
  s.acc = {10, -20, -1000};
  s.gyro = {5, -6, 7};
  s.mag = {210, -40, 420};
  CHECK(bytes(mavlink_encode({.seq = 200, .sysid = 3, .compid = 1, .version = 1},
                             MavImuKind::scaled2, s, buf)) == kScaledImu2V1);

  // Zero-truncation: zmag and temperature are 0, so 4 bytes go.
  MavScaledImu t;
  t.time_boot_ms = 77;
  t.acc = {100, -200, -980};
  t.gyro = {11, -12, 13};
  t.mag = {250, 256, 0};
  CHECK(bytes(mavlink_encode({.seq = 10, .sysid = 1, .compid = 1}, MavImuKind::scaled, t, buf)) ==
        kScaledImuTruncatedV2);
}

TEST_CASE("HIGHRES_IMU decodes to an SI sample and mag_valid follows fields_updated", "[mavlink]") {
  MavlinkImuStream stream;
  std::vector<MavlinkImuReading> got;
  stream.feed(cat({kHighresV2, kHighresNoMagV2}), 42'000, [&](const auto& r) { got.push_back(r); });
  REQUIRE(got.size() == 2);
  const MavlinkImuReading& a = got[0];
  CHECK(a.kind == MavImuKind::highres);
  CHECK(a.sample.t_ns == 42'000);
  CHECK(a.device_time_us == 123456789012ULL);
  CHECK(a.sysid == 1);
  CHECK(a.compid == 200);
  CHECK(a.sample.accel.z() == Approx(-9.75));
  CHECK(a.sample.gyro.y() == Approx(-0.02));
  CHECK(a.sample.mag.z() == Approx(0.42));  // gauss, kept as is
  CHECK(a.sample.mag_valid);
  CHECK(a.fields_updated == 0x1FFF);

  const MavlinkImuReading& b = got[1];
  CHECK(b.device_time_us == 5000);
  CHECK(b.sample.accel.z() == Approx(-9.80665));
  CHECK_FALSE(b.sample.mag_valid);  // mag bits not set: not a new reading
  CHECK(stream.counters().frames_ok == 2);
  CHECK(stream.counters().sequence_gaps == 0);
}

TEST_CASE("SCALED_IMU2 in a MAVLink 1 frame converts mG, mrad/s, mgauss to SI", "[mavlink]") {
  MavlinkParser p;
  const auto frames = parse_all(p, kScaledImu2V1);
  REQUIRE(frames.size() == 1);
  CHECK(frames[0].version == 1);
  const auto r = to_imu_reading(frames[0], 7);
  REQUIRE(r);
  CHECK(r->kind == MavImuKind::scaled2);
  CHECK(r->sysid == 3);
  CHECK(r->device_time_us == 4'242'000);
  CHECK(r->sample.accel.x() == Approx(0.010 * 9.80665));
  CHECK(r->sample.accel.z() == Approx(-9.80665));
  CHECK(r->sample.gyro.y() == Approx(-0.006));
  CHECK(r->sample.mag.x() == Approx(0.210));
  CHECK(r->sample.mag_valid);
}

TEST_CASE("signed MAVLink 2 frame: signature skipped, the next frame still parses", "[mavlink]") {
  MavlinkParser p;
  const auto frames = parse_all(p, cat({kScaledImu3SignedV2, kHighresV2}));
  REQUIRE(frames.size() == 2);
  CHECK(frames[0].is_signed);
  CHECK(frames[0].msgid == kMavMsgScaledImu3);
  const auto s = decode_scaled_imu(frames[0]);
  CHECK(s->temperature == 2500);
  CHECK(s->acc[2] == -1001);
  CHECK(frames[1].msgid == kMavMsgHighresImu);
  CHECK(p.counters().resync_bytes == 0);  // the 0xFD/0xFE in the signature were not hunted
  CHECK(p.counters().crc_errors == 0);
}

TEST_CASE("zero-truncated MAVLink 2 payload is padded with zeros", "[mavlink]") {
  MavlinkParser p;
  const auto frames = parse_all(p, kScaledImuTruncatedV2);
  REQUIRE(frames.size() == 1);
  CHECK(frames[0].len == 20);
  const auto s = decode_scaled_imu(frames[0]);
  REQUIRE(s);
  CHECK(s->mag[1] == 256);
  CHECK(s->mag[2] == 0);
  CHECK(s->temperature == 0);
  CHECK(std::all_of(frames[0].payload.begin() + 20, frames[0].payload.end(),
                    [](std::uint8_t b) { return b == 0; }));
}

TEST_CASE("a corrupted frame counts a CRC error and costs only itself", "[mavlink]") {
  Bytes bad = kHighresV2;
  bad[30] ^= 0x04;
  MavlinkParser p;
  const auto frames = parse_all(p, cat({bad, kScaledImu2V1, kHighresNoMagV2}));
  REQUIRE(frames.size() == 2);
  CHECK(frames[0].msgid == kMavMsgScaledImu2);
  CHECK(frames[1].msgid == kMavMsgHighresImu);
  CHECK(p.counters().crc_errors == 1);
  CHECK(p.counters().resync_bytes == bad.size());
}

TEST_CASE("a frame cut short does not swallow the good frame that follows", "[mavlink]") {
  const Bytes cut(kHighresV2.begin(), kHighresV2.begin() + 30);
  MavlinkParser p;
  const auto frames = parse_all(p, cat({cut, kHighresV2}));
  REQUIRE(frames.size() == 1);
  CHECK(frames[0].seq == 7);
  CHECK(p.counters().crc_errors == 1);
  CHECK(p.counters().resync_bytes == cut.size());
  CHECK(p.pending() == 0);
}

TEST_CASE("a false STX whose length spans good frames is rejected and they are found",
          "[mavlink]") {
  // A v1 header claiming HIGHRES_IMU (len 62): 70 bytes of candidate that
  // swallow the start of the next frames. Then a v2 header with an unknown
  // incompat flag.
  const Bytes false_v1 = {0xFE, 0x3E, 0x00, 0x01, 0x01, 0x69};
  const Bytes false_v2 = {0xFD, 0x10, 0x80};
  MavlinkParser p;
  const auto frames = parse_all(p, cat({false_v1, kScaledImu2V1, false_v2, kHighresV2}));
  REQUIRE(frames.size() == 2);
  CHECK(frames[0].msgid == kMavMsgScaledImu2);
  CHECK(frames[1].msgid == kMavMsgHighresImu);
  CHECK(p.counters().crc_errors == 1);
  CHECK(p.counters().header_errors == 1);
  CHECK(p.counters().resync_bytes == false_v1.size() + false_v2.size());
}

TEST_CASE("random garbage between frames: counted, no good frame lost", "[mavlink]") {
  std::mt19937 rng(12345);
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_int_distribution<int> glen(0, 40);
  const std::vector<const Bytes*> good{&kHighresV2, &kScaledImu2V1, &kScaledImu3SignedV2,
                                       &kScaledImuTruncatedV2, &kRustHeartbeatV2};
  Bytes stream;
  std::vector<std::size_t> ends;  // index one past each good frame
  std::size_t garbage = 0;
  for (int i = 0; i < 400; ++i) {
    const int n = glen(rng);
    for (int k = 0; k < n; ++k) {
      // Plenty of false start bytes: one in four garbage bytes is an STX.
      const int b = byte(rng);
      stream.push_back(b < 32 ? 0xFD : b < 64 ? 0xFE : static_cast<std::uint8_t>(b));
    }
    garbage += static_cast<std::size_t>(n);
    const Bytes& f = *good[static_cast<std::size_t>(i) % good.size()];
    stream.insert(stream.end(), f.begin(), f.end());
    ends.push_back(stream.size());
  }
  MavlinkParser p;
  std::size_t found = 0;
  std::size_t late = 0;  // frames not delivered when their last byte arrived
  std::size_t next_end = 0;
  for (std::size_t at = 0; at < stream.size(); ++at) {
    p.push(stream[at], [&](const MavlinkFrame&) { ++found; });
    if (next_end < ends.size() && at + 1 == ends[next_end]) {
      if (found < next_end + 1) ++late;
      ++next_end;
    }
  }
  CHECK(found == ends.size());
  CHECK(late == 0);
  CHECK(p.counters().frames_ok == ends.size());
  CHECK(p.pending() == 0);
  // Every garbage byte is discarded, unless skipped as an "unknown message"
  // that happens to end where a start byte follows; no good byte is.
  CHECK(p.counters().resync_bytes <= garbage);
  if (p.counters().unknown_messages == 0) CHECK(p.counters().resync_bytes == garbage);
  CHECK(p.counters().resync_bytes > garbage / 2);
}

TEST_CASE("an unknown message id is counted and skipped by its length", "[mavlink]") {
  // mavlink/rust-mavlink tests/v2_encode_decode_tests.rs,
  // COMMAND_LONG_TRUNCATED_V2: id 76, which we do not decode.
  Bytes command_long = {0xFD, 30, 0, 0, 0, 0, 50, 76, 0, 0, 0, 0, 230, 66, 0, 64, 156, 69};
  command_long.insert(command_long.end(), 20, 0x00);
  for (const std::uint8_t b : {255, 1, 188, 195}) command_long.push_back(b);
  MavlinkParser p;
  const auto frames = parse_all(p, cat({command_long, kHighresV2, command_long, kHighresV2}));
  CHECK(frames.size() == 2);
  CHECK(p.counters().unknown_messages == 2);
  CHECK(p.counters().resync_bytes == 0);
  CHECK(p.counters().crc_errors == 0);
}

TEST_CASE("sequence gaps are counted from the seq byte", "[mavlink]") {
  std::array<std::uint8_t, kMavlinkMaxFrame> buf{};
  MavlinkParser p;
  std::size_t frames = 0;
  for (const std::uint8_t seq : {250, 251, 252, 255, 0, 3}) {  // misses 253,254 and 1,2
    const std::size_t n = mavlink_encode({.seq = seq}, MavHeartbeat{}, buf);
    p.feed(std::span<const std::uint8_t>(buf.data(), n), [&](const MavlinkFrame&) { ++frames; });
  }
  CHECK(frames == 6);
  CHECK(p.counters().sequence_gaps == 2);
  CHECK(p.counters().frames_lost == 4);
}

TEST_CASE("the IMU filter picks one stream out of a board that sends several", "[mavlink]") {
  MavlinkImuFilter filter;
  filter.sysid = 1;
  filter.kinds = 1u << static_cast<unsigned>(MavImuKind::scaled3);
  MavlinkImuStream stream(filter);
  std::vector<MavlinkImuReading> got;
  stream.feed(cat({kHighresV2, kScaledImu3SignedV2, kScaledImu2V1, kScaledImuTruncatedV2}), 1,
              [&](const auto& r) { got.push_back(r); });
  REQUIRE(got.size() == 1);
  CHECK(got[0].kind == MavImuKind::scaled3);
  CHECK(stream.filtered_out() == 3);
}

TEST_CASE("ATTITUDE_QUATERNION round-trips through encoder and parser", "[mavlink]") {
  MavAttitudeQuaternion a;
  a.time_boot_ms = 123456;
  a.q = {0.5f, 0.5f, -0.5f, 0.5f};
  a.rollspeed = 0.1f;
  a.pitchspeed = -0.2f;
  a.yawspeed = 0.3f;
  std::array<std::uint8_t, kMavlinkMaxFrame> buf{};
  const std::size_t n = mavlink_encode({.seq = 1, .sysid = 42, .compid = 191}, a, buf);
  CHECK(buf[1] == 32);                     // repr_offset_q all zero: truncated away
  CHECK(le::get_u32(&buf[10]) == 123456);  // time_boot_ms first on the wire
  MavlinkParser p;
  const auto frames =
      parse_all(p, Bytes(buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(n)));
  REQUIRE(frames.size() == 1);
  const auto b = decode_attitude_quaternion(frames[0]);
  REQUIRE(b);
  CHECK(b->q == a.q);
  CHECK(b->yawspeed == a.yawspeed);
  CHECK(b->repr_offset_q == std::array<float, 4>{});
  CHECK(frames[0].sysid == 42);
  CHECK(frames[0].compid == 191);
}
