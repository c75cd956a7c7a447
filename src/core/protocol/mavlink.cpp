#include "ftimu/core/protocol/mavlink.hpp"

#include <algorithm>
#include <cmath>

#include "ftimu/core/protocol/crc.hpp"

namespace ftimu {

namespace {

// CRC_EXTRA and lengths, checked against the generated C headers of
// mavlink/c_library_v2 (common/mavlink_msg_<name>.h: MAVLINK_MSG_ID_<NAME>_CRC,
// _MIN_LEN, _LEN) and recomputed from the common.xml field lists by the
// test "CRC_EXTRA values follow from the message definitions":
//   HEARTBEAT            id 0    CRC 50   len 9      (mavlink_msg_heartbeat.h)
//   SCALED_IMU           id 26   CRC 170  len 22..24 (mavlink_msg_scaled_imu.h)
//   ATTITUDE_QUATERNION  id 31   CRC 246  len 32..48 (mavlink_msg_attitude_quaternion.h;
//                                                      extension repr_offset_q float[4])
//   HIGHRES_IMU          id 105  CRC 93   len 62..63 (mavlink_msg_highres_imu.h;
//                                                      extension id uint8)
//   SCALED_IMU2          id 116  CRC 76   len 22..24 (mavlink_msg_scaled_imu2.h)
//   SCALED_IMU3          id 129  CRC 46   len 22..24 (mavlink_msg_scaled_imu3.h)
// SCALED_IMU* gained the extension `temperature` (int16), hence 24.
constexpr std::array<MavlinkMessageInfo, 6> kMessages{{
    {kMavMsgHeartbeat, 50, 9, 9},
    {kMavMsgScaledImu, 170, 22, 24},
    {kMavMsgAttitudeQuaternion, 246, 32, 48},
    {kMavMsgHighresImu, 93, 62, 63},
    {kMavMsgScaledImu2, 76, 22, 24},
    {kMavMsgScaledImu3, 46, 22, 24},
}};

bool is_stx(std::uint8_t b) {
  return b == kMavlinkStxV1 || b == kMavlinkStxV2;
}

// A MAVLink 1 frame carries exactly the base fields (extensions are v2 only);
// accept up to max_len for senders that pad. MAVLink 2 may truncate trailing
// zeros down to one byte, and may carry extensions newer than ours (longer
// than max_len): both are fine, CRC_EXTRA covers the base fields only.
bool length_ok(const MavlinkMessageInfo& info, std::uint8_t version, std::uint8_t len) {
  if (version == 1) return len >= info.min_len && len <= info.max_len;
  return len >= 1;
}

}  // namespace

const MavlinkMessageInfo* mavlink_message_info(std::uint32_t msgid) {
  for (const auto& m : kMessages) {
    if (m.msgid == msgid) return &m;
  }
  return nullptr;
}

// ---------------------------------------------------------------- parser

namespace {

struct Candidate {
  std::uint8_t version = 0;
  std::size_t header = 0;
  std::uint8_t len = 0;
  std::uint32_t msgid = 0;
  std::uint8_t seq = 0;
  bool is_signed = false;
  std::size_t crc_at = 0;
  std::size_t total = 0;  // whole frame, signature included
  const MavlinkMessageInfo* info = nullptr;
};

enum class HeaderStatus { need_more, bad, ok };

// Reads the header of the candidate starting at p[0] (an STX). Rejects as
// early as the bytes allow, so that a false STX costs little waiting.
HeaderStatus parse_header(const std::uint8_t* p, std::size_t avail, Candidate& c) {
  c.version = p[0] == kMavlinkStxV2 ? 2 : 1;
  c.header = c.version == 2 ? kMavlinkHeaderV2 : kMavlinkHeaderV1;
  // A receiver must drop frames with incompat flags it does not understand.
  if (c.version == 2 && avail >= 3 && (p[2] & ~kMavlinkIncompatSigned) != 0) {
    return HeaderStatus::bad;
  }
  if (avail < c.header) return HeaderStatus::need_more;
  c.len = p[1];
  if (c.version == 2) {
    c.is_signed = (p[2] & kMavlinkIncompatSigned) != 0;
    c.seq = p[4];
    c.msgid = static_cast<std::uint32_t>(p[7]) | (static_cast<std::uint32_t>(p[8]) << 8) |
              (static_cast<std::uint32_t>(p[9]) << 16);
  } else {
    c.is_signed = false;
    c.seq = p[2];
    c.msgid = p[5];
  }
  c.info = mavlink_message_info(c.msgid);
  if (c.info != nullptr && !length_ok(*c.info, c.version, c.len)) return HeaderStatus::bad;
  c.crc_at = c.header + c.len;
  c.total = c.crc_at + 2 + (c.is_signed ? kMavlinkSignatureLen : 0);
  return HeaderStatus::ok;
}

// Known id only; p must hold c.crc_at + 2 bytes.
bool crc_ok(const std::uint8_t* p, const Candidate& c) {
  std::uint16_t crc = crc16_mcrf4xx(std::span<const std::uint8_t>(p + 1, c.crc_at - 1));
  crc = crc16_mcrf4xx_update(crc, c.info->crc_extra);
  return crc == le::get_u16(p + c.crc_at);
}

}  // namespace

void MavlinkParser::append(std::uint8_t byte) {
  // next_frame() always leaves n_ below the length it waits for, which is at
  // most buf_.size(); this guard only protects against misuse.
  if (n_ == buf_.size()) reject_candidate();
  buf_[n_++] = byte;
}

void MavlinkParser::consume(std::size_t n) {
  std::copy(buf_.begin() + static_cast<std::ptrdiff_t>(n),
            buf_.begin() + static_cast<std::ptrdiff_t>(n_), buf_.begin());
  n_ -= n;
}

void MavlinkParser::reject_candidate() {
  ++counters_.resync_bytes;
  consume(1);
}

void MavlinkParser::track_sequence(std::uint8_t seq) {
  if (have_seq_) {
    const auto skipped = static_cast<std::uint8_t>(seq - static_cast<std::uint8_t>(last_seq_ + 1));
    if (skipped != 0) {
      ++counters_.sequence_gaps;
      counters_.frames_lost += skipped;
    }
  }
  have_seq_ = true;
  last_seq_ = seq;
}

bool MavlinkParser::contains_known_frame(std::size_t from, std::size_t to) const {
  for (std::size_t pos = from; pos < to; ++pos) {
    if (!is_stx(buf_[pos])) continue;
    Candidate c;
    if (parse_header(buf_.data() + pos, n_ - pos, c) == HeaderStatus::ok && c.info != nullptr &&
        pos + c.crc_at + 2 <= n_ && crc_ok(buf_.data() + pos, c)) {
      return true;
    }
  }
  return false;
}

bool MavlinkParser::inner_frame_completes_now() const {
  // Only frames whose last byte is the newest byte need checking: any other
  // complete inner frame was checked when its own last byte arrived. So this
  // costs one header look per buffered STX and rarely a CRC.
  for (std::size_t pos = 1; pos < n_; ++pos) {
    if (!is_stx(buf_[pos])) continue;
    Candidate c;
    if (parse_header(buf_.data() + pos, n_ - pos, c) == HeaderStatus::ok && c.info != nullptr &&
        pos + c.total == n_ && crc_ok(buf_.data() + pos, c)) {
      return true;
    }
  }
  return false;
}

const MavlinkFrame* MavlinkParser::next_frame() {
  for (;;) {
    // Hunt for a start byte; everything before it is garbage.
    std::size_t skip = 0;
    while (skip < n_ && !is_stx(buf_[skip])) ++skip;
    if (skip > 0) {
      counters_.resync_bytes += skip;
      consume(skip);
    }
    if (n_ == 0) return nullptr;

    Candidate c;
    const HeaderStatus status = parse_header(buf_.data(), n_, c);
    if (status == HeaderStatus::need_more) return nullptr;
    if (status == HeaderStatus::bad) {
      ++counters_.header_errors;
      reject_candidate();
      continue;
    }

    if (c.info == nullptr) {
      // Without CRC_EXTRA the CRC cannot be checked, and skipping by the
      // length field alone would let one false STX in garbage swallow up to
      // 280 bytes of good frames. So the skip is taken only when the byte
      // after the would-be frame is a start byte and no CRC-valid frame of
      // ours lies inside it; otherwise the STX was false.
      if (n_ < c.total + 1) {
        if (!inner_frame_completes_now()) return nullptr;
        reject_candidate();
        continue;
      }
      if (is_stx(buf_[c.total]) && !contains_known_frame(1, c.total)) {
        ++counters_.unknown_messages;
        track_sequence(c.seq);
        consume(c.total);
      } else {
        reject_candidate();
      }
      continue;
    }

    if (n_ < c.total) {
      // Latency: a false STX would otherwise hold back the good frames behind
      // it until its claimed length (up to 280 bytes) has arrived.
      if (!inner_frame_completes_now()) return nullptr;
      ++counters_.crc_errors;  // it cannot be a frame: a good one lies inside it
      reject_candidate();
      continue;
    }
    if (!crc_ok(buf_.data(), c)) {
      ++counters_.crc_errors;
      reject_candidate();
      continue;
    }

    frame_.version = c.version;
    frame_.incompat_flags = c.version == 2 ? buf_[2] : 0;
    frame_.compat_flags = c.version == 2 ? buf_[3] : 0;
    frame_.seq = c.seq;
    frame_.sysid = c.version == 2 ? buf_[5] : buf_[3];
    frame_.compid = c.version == 2 ? buf_[6] : buf_[4];
    frame_.msgid = c.msgid;
    frame_.len = c.len;
    frame_.is_signed = c.is_signed;
    std::copy_n(buf_.begin() + static_cast<std::ptrdiff_t>(c.header), c.len,
                frame_.payload.begin());
    std::fill(frame_.payload.begin() + c.len, frame_.payload.end(), std::uint8_t{0});
    ++counters_.frames_ok;
    track_sequence(c.seq);
    consume(c.total);
    return &frame_;
  }
}

// ---------------------------------------------------------------- payloads
//
// Offsets are those of the generated C headers: base fields sorted by type
// size (8-byte, then 4, 2, 1; stable within a size), then extensions in XML
// order.

std::optional<MavHighresImu> decode_highres_imu(const MavlinkFrame& f) {
  if (f.msgid != kMavMsgHighresImu) return std::nullopt;
  const std::uint8_t* p = f.payload.data();
  MavHighresImu m;
  m.time_usec = le::get_u64(p + 0);
  for (int i = 0; i < 3; ++i) {
    m.acc[i] = le::get_f32(p + 8 + 4 * i);
    m.gyro[i] = le::get_f32(p + 20 + 4 * i);
    m.mag[i] = le::get_f32(p + 32 + 4 * i);
  }
  m.abs_pressure = le::get_f32(p + 44);
  m.diff_pressure = le::get_f32(p + 48);
  m.pressure_alt = le::get_f32(p + 52);
  m.temperature = le::get_f32(p + 56);
  m.fields_updated = le::get_u16(p + 60);
  m.id = p[62];
  return m;
}

std::optional<MavScaledImu> decode_scaled_imu(const MavlinkFrame& f) {
  if (f.msgid != kMavMsgScaledImu && f.msgid != kMavMsgScaledImu2 && f.msgid != kMavMsgScaledImu3) {
    return std::nullopt;
  }
  const std::uint8_t* p = f.payload.data();
  MavScaledImu m;
  m.time_boot_ms = le::get_u32(p + 0);
  for (int i = 0; i < 3; ++i) {
    m.acc[i] = le::get_i16(p + 4 + 2 * i);
    m.gyro[i] = le::get_i16(p + 10 + 2 * i);
    m.mag[i] = le::get_i16(p + 16 + 2 * i);
  }
  m.temperature = le::get_i16(p + 22);
  return m;
}

std::optional<MavAttitudeQuaternion> decode_attitude_quaternion(const MavlinkFrame& f) {
  if (f.msgid != kMavMsgAttitudeQuaternion) return std::nullopt;
  const std::uint8_t* p = f.payload.data();
  MavAttitudeQuaternion m;
  m.time_boot_ms = le::get_u32(p + 0);
  for (int i = 0; i < 4; ++i) m.q[i] = le::get_f32(p + 4 + 4 * i);
  m.rollspeed = le::get_f32(p + 20);
  m.pitchspeed = le::get_f32(p + 24);
  m.yawspeed = le::get_f32(p + 28);
  for (int i = 0; i < 4; ++i) m.repr_offset_q[i] = le::get_f32(p + 32 + 4 * i);
  return m;
}

std::optional<MavHeartbeat> decode_heartbeat(const MavlinkFrame& f) {
  if (f.msgid != kMavMsgHeartbeat) return std::nullopt;
  const std::uint8_t* p = f.payload.data();
  MavHeartbeat m;
  m.custom_mode = le::get_u32(p + 0);
  m.type = p[4];
  m.autopilot = p[5];
  m.base_mode = p[6];
  m.system_status = p[7];
  m.mavlink_version = p[8];
  return m;
}

// ---------------------------------------------------------------- readings

std::optional<MavlinkImuReading> to_imu_reading(const MavlinkFrame& f, std::int64_t t_ns) {
  MavlinkImuReading r;
  r.sample.t_ns = t_ns;
  r.sysid = f.sysid;
  r.compid = f.compid;
  if (auto h = decode_highres_imu(f)) {
    r.kind = MavImuKind::highres;
    r.device_time_us = h->time_usec;
    r.fields_updated = h->fields_updated;
    r.sample.accel = Vec3(h->acc[0], h->acc[1], h->acc[2]);
    r.sample.gyro = Vec3(h->gyro[0], h->gyro[1], h->gyro[2]);
    r.sample.mag = Vec3(h->mag[0], h->mag[1], h->mag[2]);
    r.sample.mag_valid =
        (h->fields_updated & kHighresMagBits) == kHighresMagBits && r.sample.mag.allFinite();
    return r;
  }
  if (auto s = decode_scaled_imu(f)) {
    r.kind = f.msgid == kMavMsgScaledImu    ? MavImuKind::scaled
             : f.msgid == kMavMsgScaledImu2 ? MavImuKind::scaled2
                                            : MavImuKind::scaled3;
    r.device_time_us = static_cast<std::uint64_t>(s->time_boot_ms) * 1000u;
    constexpr double kMilliG = 1e-3 * kStandardGravity;  // mG → m/s²
    for (int i = 0; i < 3; ++i) {
      r.sample.accel[i] = s->acc[i] * kMilliG;
      r.sample.gyro[i] = s->gyro[i] * 1e-3;  // mrad/s → rad/s
      r.sample.mag[i] = s->mag[i] * 1e-3;    // mgauss → gauss
    }
    // SCALED_IMU has no "updated" bits; autopilots without a compass send
    // zeros. The Earth's field is never below ~0.2 gauss, so an exact zero
    // vector means "no magnetometer", not a reading.
    r.sample.mag_valid = s->mag[0] != 0 || s->mag[1] != 0 || s->mag[2] != 0;
    return r;
  }
  return std::nullopt;
}

// ---------------------------------------------------------------- encoder

std::size_t mavlink_encode_frame(const MavlinkHeader& h, std::uint32_t msgid,
                                 std::span<const std::uint8_t> payload,
                                 std::span<std::uint8_t> out) {
  const MavlinkMessageInfo* info = mavlink_message_info(msgid);
  if (info == nullptr || payload.size() > kMavlinkMaxPayload) return 0;
  std::size_t len = payload.size();
  std::size_t header = kMavlinkHeaderV2;
  if (h.version == 1) {
    if (msgid > 0xFF) return 0;
    header = kMavlinkHeaderV1;
    len = std::min<std::size_t>(len, info->min_len);  // v1 carries no extensions
  } else {
    // MAVLink 2 payload truncation: trailing zeros go, the first byte stays.
    while (len > 1 && payload[len - 1] == 0) --len;
  }
  const std::size_t total = header + len + 2;
  if (out.size() < total) return 0;

  std::uint8_t* p = out.data();
  if (h.version == 1) {
    p[0] = kMavlinkStxV1;
    p[1] = static_cast<std::uint8_t>(len);
    p[2] = h.seq;
    p[3] = h.sysid;
    p[4] = h.compid;
    p[5] = static_cast<std::uint8_t>(msgid);
  } else {
    p[0] = kMavlinkStxV2;
    p[1] = static_cast<std::uint8_t>(len);
    p[2] = 0;  // incompat flags: unsigned
    p[3] = 0;  // compat flags
    p[4] = h.seq;
    p[5] = h.sysid;
    p[6] = h.compid;
    p[7] = static_cast<std::uint8_t>(msgid);
    p[8] = static_cast<std::uint8_t>(msgid >> 8);
    p[9] = static_cast<std::uint8_t>(msgid >> 16);
  }
  std::copy_n(payload.begin(), len, p + header);
  std::uint16_t crc = crc16_mcrf4xx(std::span<const std::uint8_t>(p + 1, header + len - 1));
  crc = crc16_mcrf4xx_update(crc, info->crc_extra);
  le::put_u16(p + header + len, crc);
  return total;
}

std::size_t mavlink_encode(const MavlinkHeader& h, const MavHighresImu& m,
                           std::span<std::uint8_t> out) {
  std::array<std::uint8_t, 63> b{};
  std::uint8_t* p = b.data();
  le::put_u64(p + 0, m.time_usec);
  for (int i = 0; i < 3; ++i) {
    le::put_f32(p + 8 + 4 * i, m.acc[i]);
    le::put_f32(p + 20 + 4 * i, m.gyro[i]);
    le::put_f32(p + 32 + 4 * i, m.mag[i]);
  }
  le::put_f32(p + 44, m.abs_pressure);
  le::put_f32(p + 48, m.diff_pressure);
  le::put_f32(p + 52, m.pressure_alt);
  le::put_f32(p + 56, m.temperature);
  le::put_u16(p + 60, m.fields_updated);
  p[62] = m.id;
  return mavlink_encode_frame(h, kMavMsgHighresImu, b, out);
}

std::size_t mavlink_encode(const MavlinkHeader& h, MavImuKind kind, const MavScaledImu& m,
                           std::span<std::uint8_t> out) {
  std::uint32_t msgid = 0;
  switch (kind) {
    case MavImuKind::scaled:
      msgid = kMavMsgScaledImu;
      break;
    case MavImuKind::scaled2:
      msgid = kMavMsgScaledImu2;
      break;
    case MavImuKind::scaled3:
      msgid = kMavMsgScaledImu3;
      break;
    case MavImuKind::highres:
      return 0;  // different layout: use the MavHighresImu overload
  }
  std::array<std::uint8_t, 24> b{};
  std::uint8_t* p = b.data();
  le::put_u32(p + 0, m.time_boot_ms);
  for (int i = 0; i < 3; ++i) {
    le::put_i16(p + 4 + 2 * i, m.acc[i]);
    le::put_i16(p + 10 + 2 * i, m.gyro[i]);
    le::put_i16(p + 16 + 2 * i, m.mag[i]);
  }
  le::put_i16(p + 22, m.temperature);
  return mavlink_encode_frame(h, msgid, b, out);
}

std::size_t mavlink_encode(const MavlinkHeader& h, const MavAttitudeQuaternion& m,
                           std::span<std::uint8_t> out) {
  std::array<std::uint8_t, 48> b{};
  std::uint8_t* p = b.data();
  le::put_u32(p + 0, m.time_boot_ms);
  for (int i = 0; i < 4; ++i) le::put_f32(p + 4 + 4 * i, m.q[i]);
  le::put_f32(p + 20, m.rollspeed);
  le::put_f32(p + 24, m.pitchspeed);
  le::put_f32(p + 28, m.yawspeed);
  for (int i = 0; i < 4; ++i) le::put_f32(p + 32 + 4 * i, m.repr_offset_q[i]);
  return mavlink_encode_frame(h, kMavMsgAttitudeQuaternion, b, out);
}

std::size_t mavlink_encode(const MavlinkHeader& h, const MavHeartbeat& m,
                           std::span<std::uint8_t> out) {
  std::array<std::uint8_t, 9> b{};
  std::uint8_t* p = b.data();
  le::put_u32(p + 0, m.custom_mode);
  p[4] = m.type;
  p[5] = m.autopilot;
  p[6] = m.base_mode;
  p[7] = m.system_status;
  p[8] = m.mavlink_version;
  return mavlink_encode_frame(h, kMavMsgHeartbeat, b, out);
}

}  // namespace ftimu
