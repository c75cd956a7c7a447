// MAVLink v1/v2 framing and the few messages ftimu speaks: IMU input
// (HIGHRES_IMU, SCALED_IMU, SCALED_IMU2, SCALED_IMU3) and attitude output
// (ATTITUDE_QUATERNION, HEARTBEAT).
//
// Pure core code: no I/O, no threads, no heap. The parser keeps one candidate
// frame in a fixed buffer so that, when a candidate turns out to be garbage
// (bad length, unknown incompat flag, bad CRC), it can restart the search at
// the byte after the false STX: a good frame that begins inside the false
// candidate is still found.
//
// Wire layouts follow the generated C headers (fields sorted by type size,
// extensions appended in XML order); see the table in mavlink.cpp.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

#include "ftimu/core/estimation/imu_sample.hpp"

namespace ftimu {

inline constexpr std::uint8_t kMavlinkStxV1 = 0xFE;
inline constexpr std::uint8_t kMavlinkStxV2 = 0xFD;
inline constexpr std::uint8_t kMavlinkIncompatSigned = 0x01;  // the only incompat flag defined
inline constexpr std::size_t kMavlinkHeaderV1 = 6;            // STX len seq sys comp msgid
inline constexpr std::size_t kMavlinkHeaderV2 = 10;  // STX len incompat compat seq sys comp id×3
inline constexpr std::size_t kMavlinkMaxPayload = 255;
inline constexpr std::size_t kMavlinkSignatureLen = 13;
inline constexpr std::size_t kMavlinkMaxFrame =
    kMavlinkHeaderV2 + kMavlinkMaxPayload + 2 + kMavlinkSignatureLen;  // 280

// Message ids (common.xml).
inline constexpr std::uint32_t kMavMsgHeartbeat = 0;
inline constexpr std::uint32_t kMavMsgScaledImu = 26;
inline constexpr std::uint32_t kMavMsgAttitudeQuaternion = 31;
inline constexpr std::uint32_t kMavMsgHighresImu = 105;
inline constexpr std::uint32_t kMavMsgScaledImu2 = 116;
inline constexpr std::uint32_t kMavMsgScaledImu3 = 129;

// What the parser needs to know about a message: CRC_EXTRA (a hash of the
// message's name and base fields, folded into the CRC so that sender and
// receiver disagreeing on the layout is caught) and the payload lengths.
struct MavlinkMessageInfo {
  std::uint32_t msgid;
  std::uint8_t crc_extra;
  std::uint8_t min_len;  // base fields only: a MAVLink 1 frame carries exactly these
  std::uint8_t max_len;  // with the extension fields we know of
};

// nullptr when the id is not one of ours.
const MavlinkMessageInfo* mavlink_message_info(std::uint32_t msgid);

// One frame whose CRC was verified. The payload is zero-padded to its full
// buffer: MAVLink 2 senders strip trailing zero bytes, and this restores them.
struct MavlinkFrame {
  std::uint8_t version = 2;  // 1 or 2
  std::uint8_t incompat_flags = 0;
  std::uint8_t compat_flags = 0;
  std::uint8_t seq = 0;
  std::uint8_t sysid = 0;
  std::uint8_t compid = 0;
  std::uint32_t msgid = 0;
  std::uint8_t len = 0;    // payload bytes as received (before zero padding)
  bool is_signed = false;  // carried a signature; not verified (we hold no key)
  std::array<std::uint8_t, kMavlinkMaxPayload> payload{};
};

struct MavlinkCounters {
  std::uint64_t frames_ok = 0;         // known id, CRC good
  std::uint64_t crc_errors = 0;        // known id, CRC bad
  std::uint64_t header_errors = 0;     // impossible length for the id, or unknown incompat flag
  std::uint64_t unknown_messages = 0;  // id we cannot CRC-check: skipped by its length
  std::uint64_t resync_bytes = 0;      // bytes discarded while hunting for a frame start
  std::uint64_t sequence_gaps = 0;     // times the seq byte skipped ahead
  std::uint64_t frames_lost = 0;       // sum of the skips (frames the sender sent, we missed)
};

class MavlinkParser {
 public:
  // Appends one byte and calls on_frame(const MavlinkFrame&) for every frame it
  // completes. One byte can complete more than one frame: a good frame may be
  // found whole inside a false candidate that has just failed.
  template <typename OnFrame>
  void push(std::uint8_t byte, OnFrame&& on_frame) {
    append(byte);
    while (const MavlinkFrame* f = next_frame()) on_frame(*f);
  }

  template <typename OnFrame>
  void feed(std::span<const std::uint8_t> bytes, OnFrame&& on_frame) {
    for (const std::uint8_t b : bytes) push(b, on_frame);
  }

  const MavlinkCounters& counters() const { return counters_; }
  // Bytes held in the candidate buffer (not yet a frame nor discarded).
  std::size_t pending() const { return n_; }

 private:
  void append(std::uint8_t byte);
  const MavlinkFrame* next_frame();
  void reject_candidate();  // drop the false STX; the search restarts after it
  void consume(std::size_t n);
  void track_sequence(std::uint8_t seq);
  // Whether a complete, CRC-valid frame of a known id starts in [from, to).
  bool contains_known_frame(std::size_t from, std::size_t to) const;
  // Whether a CRC-valid frame of a known id, lying inside the pending
  // candidate, has just been completed by the newest byte.
  bool inner_frame_completes_now() const;

  // A frame plus one byte: an unknown message is only skipped by its length
  // once the byte after it is seen to be an STX (see next_frame()).
  std::array<std::uint8_t, kMavlinkMaxFrame + 1> buf_{};
  std::size_t n_ = 0;
  MavlinkFrame frame_{};
  MavlinkCounters counters_{};
  bool have_seq_ = false;
  std::uint8_t last_seq_ = 0;
};

// ---- Messages, as on the wire (MAVLink units). ----

struct MavHighresImu {
  std::uint64_t time_usec = 0;
  std::array<float, 3> acc{};   // m/s²
  std::array<float, 3> gyro{};  // rad/s
  std::array<float, 3> mag{};   // gauss
  float abs_pressure = 0;       // hPa
  float diff_pressure = 0;      // hPa
  float pressure_alt = 0;       // m
  float temperature = 0;        // °C
  std::uint16_t fields_updated = 0;
  std::uint8_t id = 0;  // extension: IMU instance (0-based)
};

// HIGHRES_IMU_UPDATED_FLAGS bits.
inline constexpr std::uint16_t kHighresAccelBits = 0x0007;
inline constexpr std::uint16_t kHighresGyroBits = 0x0038;
inline constexpr std::uint16_t kHighresMagBits = 0x01C0;

// SCALED_IMU, SCALED_IMU2 and SCALED_IMU3 share one layout.
struct MavScaledImu {
  std::uint32_t time_boot_ms = 0;
  std::array<std::int16_t, 3> acc{};   // mG
  std::array<std::int16_t, 3> gyro{};  // mrad/s
  std::array<std::int16_t, 3> mag{};   // mgauss
  std::int16_t temperature = 0;        // extension, cdegC (0: not provided)
};

struct MavAttitudeQuaternion {
  std::uint32_t time_boot_ms = 0;
  std::array<float, 4> q{1, 0, 0, 0};  // w, x, y, z; body FRD to NED (same as ours)
  float rollspeed = 0;                 // rad/s
  float pitchspeed = 0;
  float yawspeed = 0;
  std::array<float, 4> repr_offset_q{};  // extension; all zero = no offset
};

struct MavHeartbeat {
  std::uint32_t custom_mode = 0;
  std::uint8_t type = 0;       // MAV_TYPE
  std::uint8_t autopilot = 8;  // MAV_AUTOPILOT_INVALID: we are not a flight controller
  std::uint8_t base_mode = 0;
  std::uint8_t system_status = 0;  // MAV_STATE
  std::uint8_t mavlink_version = 3;
};

// Payload decoders: nullopt when the frame is another message.
std::optional<MavHighresImu> decode_highres_imu(const MavlinkFrame& f);
std::optional<MavScaledImu> decode_scaled_imu(const MavlinkFrame& f);  // 26, 116 or 129
std::optional<MavAttitudeQuaternion> decode_attitude_quaternion(const MavlinkFrame& f);
std::optional<MavHeartbeat> decode_heartbeat(const MavlinkFrame& f);

// ---- IMU readings in ftimu units. ----

enum class MavImuKind : std::uint8_t { highres = 0, scaled = 1, scaled2 = 2, scaled3 = 3 };

struct MavlinkImuReading {
  ImuSample sample;                  // t_ns = host time passed in; SI units, mag in gauss
  std::uint64_t device_time_us = 0;  // time_usec, or time_boot_ms × 1000
  std::uint8_t sysid = 0;
  std::uint8_t compid = 0;
  MavImuKind kind = MavImuKind::highres;
  // HIGHRES_IMU only (all bits set for SCALED_IMU*): lets the caller see that
  // a message carries, e.g., only a new magnetometer reading.
  std::uint16_t fields_updated = 0xFFFF;
};

// Converts an IMU frame; nullopt for any other message.
std::optional<MavlinkImuReading> to_imu_reading(const MavlinkFrame& f, std::int64_t t_ns);

// Picks one IMU out of a board that sends several (sysid/compid, message kind).
struct MavlinkImuFilter {
  std::optional<std::uint8_t> sysid;   // nullopt: any
  std::optional<std::uint8_t> compid;  // nullopt: any
  std::uint8_t kinds = 0x0F;           // bit (1 << MavImuKind)
  bool accepts(const MavlinkImuReading& r) const {
    return (!sysid || *sysid == r.sysid) && (!compid || *compid == r.compid) &&
           (kinds & (1u << static_cast<unsigned>(r.kind))) != 0;
  }
};

// Parser + conversion + filter: the daemon's view of one MAVLink serial link.
class MavlinkImuStream {
 public:
  explicit MavlinkImuStream(MavlinkImuFilter filter = {}) : filter_(filter) {}

  // `t_ns`: CLOCK_MONOTONIC when the last byte of `bytes` was read.
  template <typename OnReading>
  void feed(std::span<const std::uint8_t> bytes, std::int64_t t_ns, OnReading&& on_reading) {
    parser_.feed(bytes, [&](const MavlinkFrame& f) {
      if (auto r = to_imu_reading(f, t_ns)) {
        if (filter_.accepts(*r)) {
          on_reading(*r);
        } else {
          ++filtered_out_;
        }
      }
    });
  }

  const MavlinkCounters& counters() const { return parser_.counters(); }
  std::uint64_t filtered_out() const { return filtered_out_; }

 private:
  MavlinkParser parser_;
  MavlinkImuFilter filter_;
  std::uint64_t filtered_out_ = 0;
};

// ---- Encoder: MAVLink 2 frames (MAVLink 1 on request, for tests and old
// receivers), unsigned, trailing zero bytes of the payload truncated as the
// MAVLink 2 specification asks. Returns the frame length; 0 if `out` is too
// small or the message cannot be framed (v1 with an id above 255).
struct MavlinkHeader {
  std::uint8_t seq = 0;
  std::uint8_t sysid = 1;
  std::uint8_t compid = 1;
  std::uint8_t version = 2;
};

std::size_t mavlink_encode_frame(const MavlinkHeader& h, std::uint32_t msgid,
                                 std::span<const std::uint8_t> payload,
                                 std::span<std::uint8_t> out);

std::size_t mavlink_encode(const MavlinkHeader& h, const MavHighresImu& m,
                           std::span<std::uint8_t> out);
// `kind` picks SCALED_IMU, SCALED_IMU2 or SCALED_IMU3 (not highres).
std::size_t mavlink_encode(const MavlinkHeader& h, MavImuKind kind, const MavScaledImu& m,
                           std::span<std::uint8_t> out);
std::size_t mavlink_encode(const MavlinkHeader& h, const MavAttitudeQuaternion& m,
                           std::span<std::uint8_t> out);
std::size_t mavlink_encode(const MavlinkHeader& h, const MavHeartbeat& m,
                           std::span<std::uint8_t> out);

}  // namespace ftimu
