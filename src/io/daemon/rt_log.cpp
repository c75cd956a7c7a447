#include "ftimu/io/daemon/rt_log.hpp"

#include <cstring>

#include "ftimu/core/fdir/fdir_types.hpp"
#include "ftimu/io/common/clock.hpp"

namespace ftimu::io {

namespace {

// The record carries the Sensor's value; one out of range reads "?".
const char* sensor_name(std::int64_t s) {
  return s >= 0 && s < kSensorCount ? to_string(static_cast<Sensor>(s)) : "?";
}

// The record carries the MonitorState's value; one out of range reads "?".
const char* state_text(std::int64_t s) {
  return s >= 0 && s <= 0xFF ? to_string(static_cast<MonitorState>(s)) : "?";
}

std::string err(std::int64_t e) {
  return e == 0 ? "end of file / hang-up" : std::strerror(static_cast<int>(e));
}

}  // namespace

std::string format(const RtLogRecord& r, const std::vector<std::string>& devices) {
  std::string imu = "imu " + std::to_string(r.imu + 1);
  if (r.imu < devices.size() && !devices[r.imu].empty()) imu += " (" + devices[r.imu] + ")";
  const std::string a = std::to_string(r.a);
  switch (r.code) {
    case RtLogCode::kThreadStarted:
      return std::string(r.a == 1 ? "reader thread of " + imu : "voter thread") + " started";
    case RtLogCode::kRealtimeFailed:
      return std::string(r.b == 1 ? "reader thread of " + imu : "voter thread") +
             ": the scheduling granted at start-up failed (" + err(r.a) +
             "); running with what the system gave it";
    case RtLogCode::kTuningApplied:
      return std::string(r.b == 2 ? "voter thread" : "reader thread of " + imu) +
             " applied reload " + std::to_string(r.a);
    case RtLogCode::kLinkOpened:
      return imu + " link open";
    case RtLogCode::kLinkOpenFailed:
      return imu + " cannot open device (" + err(r.a) + "); retry in " + std::to_string(r.b) +
             " ms";
    case RtLogCode::kLinkLost:
      return imu + " link lost (" + err(r.a) + "); reopening";
    case RtLogCode::kLinkSilent:
      return imu + " silent: no good frame for " + a + " ms";
    case RtLogCode::kLinkResumed:
      return imu + " frames arriving again";
    case RtLogCode::kFrameRingFull:
      return imu + " frame ring full: " + a + " frames dropped so far";
    case RtLogCode::kStampClamped:
      return imu + " several frames in one read: time stamps spread (" + a + " so far)";
    case RtLogCode::kFilterReset:
      return imu + " attitude filter (re)initialised (" + a + " times so far)";
    case RtLogCode::kFilterResumed:
      return imu + " attitude filter resumed from the warm state, " + a + " ms after it was saved";
    case RtLogCode::kFilterNotResumed:
      return imu + " warm state not resumed: " + a +
             " ms old at the first sample (daemon.state.max_age), levelling afresh";
    case RtLogCode::kTransition: {
      // a: the sensor, for a link automaton the IMU whose link it watches (<< 8), and
      // the cause (<< 16, EventCause).
      const std::int64_t unit = r.a >> 8 & 0xFF;
      std::string who = std::string("automaton ") + sensor_name(r.a & 0xFF);
      if (unit != 0) who += " of imu " + std::to_string(unit);
      const bool preflight = (r.a >> 16 & 0xFF) == 1;
      return who + ": " + state_text(r.b >> 8) + " -> " + state_text(r.b & 0xFF) +
             (r.imu ? " (imu " + std::to_string(r.imu) + ")" : "") +
             (preflight ? ": preflight check, at rest a part reads beyond its type's tolerance"
                        : "");
    }
    case RtLogCode::kUdpDropped:
      return "udp output " + a + ": socket buffer full, " + std::to_string(r.b) +
             " datagrams dropped so far";
    case RtLogCode::kUdpError:
      return "udp output " + a + ": send failed (" + err(r.b) + ")";
    case RtLogCode::kIdleOutput:
      return "no voted sample for " + a + " ms: publishing 'no valid output'";
    case RtLogCode::kMavlinkDropped:
      return "mavlink output: socket buffer full, " + a + " frames dropped so far";
    case RtLogCode::kMavlinkError:
      return "mavlink output: send failed (" + err(r.a) + ")";
    case RtLogCode::kSampleRejected: {
      static const char* kWhy[] = {
          "magnetometer reading not finite or out of range: the sample is used without it",
          "sample not finite: refused, the filter predicts through it",
          "sample out of range: refused, the filter predicts through it",
          "gyro step faster than a vehicle turns: refused, the filter predicts through it"};
      const char* why = r.a >= 0 && r.a < 4 ? kWhy[r.a] : "?";
      return imu + " ingress check: " + why + " (" + std::to_string(r.b) + " so far)";
    }
    case RtLogCode::kClockJumped:
      return imu +
             " board clock jumped (its time stamps went back, or ahead by more than 1 s): "
             "the board-to-host time offset is measured afresh (" +
             a + " times so far)";
    case RtLogCode::kFeedChanged: {
      const std::string sensor = r.a == 0 ? "accelerometer" : "magnetometer";
      if (r.b == SensorFeed::kOwn) return imu + " filter: back on its own " + sensor;
      if (r.b == SensorFeed::kNone)
        return imu + " filter: no healthy " + sensor + " left, going on without one" +
               (r.a == 0 ? "" : " (heading on the gyros)");
      return imu + " filter: " + sensor + " isolated, fed from imu " + std::to_string(r.b + 1) +
             "'s";
    }
    case RtLogCode::kRejoin:
      return imu + (r.a ? " filter: back, out of the output until it agrees with it"
                        : " filter: agrees with the output, rejoined it");
    case RtLogCode::kMagDisturbed:
      return r.a ? "magnetometers disturbed: every filter of the output rejects its field "
                   "(norm or dip off the learned one; nobody isolated for it), heading on the "
                   "gyros"
                 : "magnetometers' field back: heading aided";
    case RtLogCode::kEventsDropped:
      return "fault monitor: " + a +
             " transitions not logged so far (more in one step than it holds); the datagram's "
             "states are current";
  }
  return "unknown event " + std::to_string(static_cast<int>(r.code));
}

bool RtLogChannel::post(const RtLogRecord& r) noexcept {
  if (ring_.push(r)) return true;
  dropped_.fetch_add(1, std::memory_order_relaxed);
  return false;
}

bool RtLogChannel::post(RtLogCode code, RtLogLevel level, std::uint8_t imu, std::int64_t a,
                        std::int64_t b) noexcept {
  RtLogRecord r;
  r.t_ns = monotonic_ns();
  r.code = code;
  r.level = level;
  r.imu = imu;
  r.a = a;
  r.b = b;
  return post(r);
}

RtLog::RtLog(std::size_t channels) {
  for (std::size_t i = 0; i < channels; ++i) channels_.push_back(std::make_unique<RtLogChannel>());
}

std::uint64_t RtLog::dropped() const {
  std::uint64_t n = 0;
  for (const auto& c : channels_) n += c->dropped();
  return n;
}

}  // namespace ftimu::io
