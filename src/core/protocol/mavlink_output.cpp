#include "ftimu/core/protocol/mavlink_output.hpp"

#include <algorithm>
#include <cmath>

namespace ftimu {

std::uint8_t mav_state(Datagram::SystemStatus status) {
  switch (status) {
    case Datagram::SystemStatus::ok:
      return kMavStateActive;
    case Datagram::SystemStatus::degraded:
      return kMavStateCritical;
    case Datagram::SystemStatus::no_valid_output:
      return kMavStateEmergency;
  }
  return kMavStateEmergency;
}

RateSchedule::RateSchedule(double rate_hz)
    : period_ns_(std::max<std::int64_t>(std::llround(1e9 / rate_hz), 1)) {}

bool RateSchedule::due(std::int64_t t_ns) {
  if (started_ && t_ns < next_ns_) return false;
  // On schedule: the next slot is one period after this one, not after t_ns, so
  // input jitter does not lower the mean rate. Behind by a period or more (input
  // slower than the rate, or a pause): restart from now, never catch up in bursts.
  next_ns_ = started_ && t_ns - next_ns_ < period_ns_ ? next_ns_ + period_ns_ : t_ns + period_ns_;
  started_ = true;
  return true;
}

MavlinkOutput::MavlinkOutput(const MavlinkOutputConfig& c)
    : attitude_(c.rate), heartbeat_(c.heartbeat_rate) {
  header_.sysid = static_cast<std::uint8_t>(c.sysid);
  header_.compid = static_cast<std::uint8_t>(c.compid);
  header_.version = static_cast<std::uint8_t>(c.version);
}

void MavlinkOutput::add(MavlinkFrames& out, std::uint32_t msgid, std::size_t size) {
  if (size == 0) return;  // cannot happen for our two messages; never send a torn frame
  out.frame[out.count].msgid = msgid;
  out.frame[out.count].size = size;
  ++out.count;
  ++header_.seq;  // wraps at 256, as MAVLink's seq does
}

std::size_t MavlinkOutput::step(const Datagram& d, std::int64_t now_ns, MavlinkFrames& out) {
  out.count = 0;
  if (heartbeat_.due(now_ns)) {
    MavHeartbeat hb;
    hb.type = kMavTypeGeneric;
    hb.autopilot = kMavAutopilotInvalid;
    hb.system_status = mav_state(d.status);
    add(out, kMavMsgHeartbeat, mavlink_encode(header_, hb, out.frame[out.count].bytes));
  }
  const bool new_sample = !have_sample_ || d.sample_time_ns > last_sample_ns_;
  if (d.status != Datagram::SystemStatus::no_valid_output && new_sample &&
      attitude_.due(d.sample_time_ns)) {
    have_sample_ = true;
    last_sample_ns_ = d.sample_time_ns;
    MavAttitudeQuaternion a;
    // u32 ms wraps after 49.7 days, as time_boot_ms does everywhere.
    a.time_boot_ms = static_cast<std::uint32_t>(
        static_cast<std::uint64_t>(std::max<std::int64_t>(d.sample_time_ns - boot_ns_, 0)) /
        1'000'000u);
    for (std::size_t i = 0; i < 4; ++i) a.q[i] = static_cast<float>(d.q[i]);  // q1 = w
    a.rollspeed = static_cast<float>(d.rates[0]);
    a.pitchspeed = static_cast<float>(d.rates[1]);
    a.yawspeed = static_cast<float>(d.rates[2]);
    add(out, kMavMsgAttitudeQuaternion, mavlink_encode(header_, a, out.frame[out.count].bytes));
  }
  return out.count;
}

}  // namespace ftimu
