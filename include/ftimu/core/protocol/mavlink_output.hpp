// The MAVLink view of the voted attitude (docs/PROTOCOL.md, section 4): from each
// output datagram the daemon publishes, decides which MAVLink frames are due —
// HEARTBEAT at heartbeat_rate, ATTITUDE_QUATERNION at rate — and encodes them
// into a caller's fixed buffer. Pure core: no sockets, no clock reads (times come
// in), no heap, so the voter thread can call it and tests can drive it.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "ftimu/core/config/daemon_config.hpp"
#include "ftimu/core/protocol/datagram.hpp"
#include "ftimu/core/protocol/mavlink.hpp"

namespace ftimu {

// MAV_TYPE_GENERIC: QGroundControl makes no vehicle of ONBOARD_CONTROLLER, GIMBAL,
// GCS or ADSB heartbeats, and there is no AHRS type; GENERIC lets it show the
// attitude. The autopilot field stays MAV_AUTOPILOT_INVALID: we fly nothing.
inline constexpr std::uint8_t kMavTypeGeneric = 0;
inline constexpr std::uint8_t kMavAutopilotInvalid = 8;
inline constexpr std::uint8_t kMavStateActive = 4;
inline constexpr std::uint8_t kMavStateCritical = 5;
inline constexpr std::uint8_t kMavStateEmergency = 6;

// ok → ACTIVE, degraded → CRITICAL (one IMU left or undecided), no valid output → EMERGENCY.
std::uint8_t mav_state(Datagram::SystemStatus status);

// The frames due after one datagram: at most a HEARTBEAT and an ATTITUDE_QUATERNION.
struct MavlinkFrames {
  struct Frame {
    std::uint32_t msgid = 0;
    std::size_t size = 0;
    std::array<std::uint8_t, kMavlinkMaxFrame> bytes{};
    std::span<const std::uint8_t> wire() const { return {bytes.data(), size}; }
  };
  std::array<Frame, 2> frame{};
  std::size_t count = 0;
};

// Decides when a periodic message is due on a fixed schedule (t0, t0 + T, ...), so
// the mean rate is exact even when the input (e.g. 200 Hz samples for 60 Hz
// output) is no multiple of it; after a gap longer than a period it restarts.
class RateSchedule {
 public:
  explicit RateSchedule(double rate_hz);
  bool due(std::int64_t t_ns);

 private:
  std::int64_t period_ns_;
  std::int64_t next_ns_ = 0;
  bool started_ = false;
};

class MavlinkOutput {
 public:
  // `config` must have passed validate() (rates > 0, ids and version in range).
  explicit MavlinkOutput(const MavlinkOutputConfig& config);

  // time_boot_ms counts from here (CLOCK_MONOTONIC ns of the daemon's start).
  void set_boot_time(std::int64_t boot_ns) { boot_ns_ = boot_ns; }

  // `d`: the datagram just published (voted or idle). The heartbeat is scheduled
  // by `now_ns` (the publish time, which advances while the IMUs are silent), the
  // attitude by d.sample_time_ns, and only for a new sample with a valid output.
  // Returns out.count; every frame gets the next sequence number.
  std::size_t step(const Datagram& d, std::int64_t now_ns, MavlinkFrames& out);

 private:
  void add(MavlinkFrames& out, std::uint32_t msgid, std::size_t size);

  MavlinkHeader header_;
  RateSchedule attitude_;
  RateSchedule heartbeat_;
  std::int64_t boot_ns_ = 0;
  std::int64_t last_sample_ns_ = 0;
  bool have_sample_ = false;
};

}  // namespace ftimu
