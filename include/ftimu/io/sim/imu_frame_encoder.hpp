// ImuSample → wire frame (MAVLink HIGHRES_IMU or the native frame), the
// inverse of what the daemon's parsers do. Used by the IMU emulator, the
// daemon's --simulate and the tests.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "ftimu/core/config/daemon_config.hpp"
#include "ftimu/core/estimation/imu_sample.hpp"
#include "ftimu/core/protocol/mavlink.hpp"

namespace ftimu::io {

inline constexpr std::size_t kMaxImuWireFrame = kMavlinkMaxFrame;

struct ImuFrameEncoderOptions {
  ImuProtocol protocol = ImuProtocol::kMavlink;
  std::uint8_t sysid = 1;
  std::uint8_t compid = 1;
  std::uint8_t mavlink_version = 2;  // 1 or 2
  std::uint8_t imu_id = 0;           // HIGHRES_IMU.id
  // Multiplies the sample's magnetometer to get gauss on the wire. The
  // simulator and the IMU logs of docs/CONVENTIONS.md speak µT: 0.01.
  double mag_to_gauss = 0.01;
};

class ImuFrameEncoder {
 public:
  explicit ImuFrameEncoder(const ImuFrameEncoderOptions& o = {}) : o_(o) {}
  // One frame into `out`; returns its length. Sequence numbers count up by themselves.
  std::size_t encode(const ImuSample& s, std::uint64_t device_time_us,
                     std::span<std::uint8_t, kMaxImuWireFrame> out);
  const ImuFrameEncoderOptions& options() const { return o_; }

 private:
  ImuFrameEncoderOptions o_;
  std::uint16_t seq_ = 0;
};

}  // namespace ftimu::io
