#include "ftimu/io/sim/imu_frame_encoder.hpp"

#include "ftimu/core/protocol/native_frame.hpp"

namespace ftimu::io {

std::size_t ImuFrameEncoder::encode(const ImuSample& s, std::uint64_t device_time_us,
                                    std::span<std::uint8_t, kMaxImuWireFrame> out) {
  const std::uint16_t seq = seq_++;
  if (o_.protocol == ImuProtocol::kNative) {
    NativeImuFrame f;
    f.seq = seq;
    f.device_time_us = device_time_us;
    f.sample = s;
    f.sample.mag = s.mag * o_.mag_to_gauss;
    native_encode(f, out.first<kNativeWireSize>());
    return kNativeWireSize;
  }
  MavHighresImu m;
  m.time_usec = device_time_us;
  for (int i = 0; i < 3; ++i) {
    m.acc[static_cast<std::size_t>(i)] = static_cast<float>(s.accel[i]);
    m.gyro[static_cast<std::size_t>(i)] = static_cast<float>(s.gyro[i]);
    m.mag[static_cast<std::size_t>(i)] = static_cast<float>(s.mag[i] * o_.mag_to_gauss);
  }
  m.fields_updated = static_cast<std::uint16_t>(kHighresAccelBits | kHighresGyroBits |
                                                (s.mag_valid ? kHighresMagBits : 0));
  m.id = o_.imu_id;
  MavlinkHeader h;
  h.seq = static_cast<std::uint8_t>(seq);
  h.sysid = o_.sysid;
  h.compid = o_.compid;
  h.version = o_.mavlink_version;
  return mavlink_encode(h, m, out);
}

}  // namespace ftimu::io
