// Logging from real-time threads: an RT thread posts fixed-size event records
// (a code and a few numbers) into its own lock-free SPSC ring; the
// housekeeping thread drains the rings and does the text formatting and the
// spdlog I/O. So the RT path never formats, allocates or blocks: a full ring
// drops the record and counts the drop instead.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <boost/lockfree/spsc_queue.hpp>

namespace ftimu::io {

enum class RtLogLevel : std::uint8_t { kDebug, kInfo, kWarn, kError };

// What happened; rt_log.cpp holds the one text per code.
enum class RtLogCode : std::uint16_t {
  kThreadStarted,   // a: 1 reader, 2 voter
  kRealtimeFailed,  // imu, a: errno of the scheduling/affinity call, b: 1 reader, 2 voter
  kTuningApplied,   // imu, a: reload generation (a thread applied reloaded tunings)
  kLinkOpened,      // imu
  kLinkOpenFailed,  // imu, a: errno, b: next retry in ms
  kLinkLost,        // imu, a: errno (0: end of file / hang-up)
  kLinkSilent,      // imu, a: ms without a good frame (since the last one or the open)
  kLinkResumed,     // imu: frames again after silence
  kFrameRingFull,   // imu, a: frames dropped so far
  kStampClamped,    // imu, a: times so far (several frames in one read)
  kFilterReset,     // imu, a: initialisations so far
  kTransition,  // imu (1-based, of `to`), a: sensor | unit << 8 | cause << 16, b: from << 8 | to
  kUdpDropped,  // a: endpoint index, b: datagrams dropped so far (buffer full)
  kUdpError,    // a: endpoint index, b: errno
  kIdleOutput,  // a: ms since the last voted sample
  kMavlinkDropped,    // a: MAVLink frames dropped so far (buffer full)
  kMavlinkError,      // a: errno
  kEventsDropped,     // a: automaton transitions not kept so far (more in one step than held)
  kSampleRejected,    // imu, a: SampleVerdict (kAccepted: magnetometer dropped), b: so far
  kClockJumped,       // imu, a: times so far (the board's time stamps went back or leapt)
  kFeedChanged,       // imu: whose filter; a: sensor (0 accel, 2 mag), b: SensorFeed::from
  kRejoin,            // imu: whose filter; a: 1 come back and waiting to agree, 0 rejoined
  kFilterResumed,     // imu, a: ms from the saved state to the first sample (warm restart)
  kFilterNotResumed,  // imu, a: the same, too old (or a state the filter refused)
  kMagDisturbed,      // a: 1 every magnetometer of the output rejects its field, 0 no more
};

struct RtLogRecord {
  std::int64_t t_ns = 0;  // CLOCK_MONOTONIC
  RtLogCode code = RtLogCode::kThreadStarted;
  RtLogLevel level = RtLogLevel::kInfo;
  std::uint8_t imu = 0;  // 0-based IMU index unless the code says otherwise
  std::int64_t a = 0;
  std::int64_t b = 0;
};

// Whether the n-th occurrence (1-based) of a counted event is posted: the 1st,
// 2nd, 4th, 8th ... so that a flood of drops or errors cannot flood the ring.
constexpr bool log_occurrence(std::uint64_t n) noexcept {
  return n != 0 && (n & (n - 1)) == 0;
}

// "imu 2 link lost: Input/output error" — for the housekeeping thread.
// `devices`: the IMUs' device paths (daemon.devices), named beside the IMU's number
// ("imu 2 (/dev/imu2) link lost ..."); empty under --simulate.
std::string format(const RtLogRecord& r, const std::vector<std::string>& devices = {});

// One producer (one RT thread), one consumer (housekeeping).
class RtLogChannel {
 public:
  static constexpr std::size_t kCapacity = 1024;
  // Wait-free; false (and counted) when the ring is full.
  bool post(const RtLogRecord& r) noexcept;
  bool post(RtLogCode code, RtLogLevel level, std::uint8_t imu, std::int64_t a = 0,
            std::int64_t b = 0) noexcept;
  // Consumer side.
  template <typename F>
  std::size_t drain(F&& f) {
    return ring_.consume_all(f);
  }
  std::uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }

 private:
  boost::lockfree::spsc_queue<RtLogRecord, boost::lockfree::capacity<kCapacity>> ring_;
  std::atomic<std::uint64_t> dropped_{0};
};

// The channels of one daemon, created at start-up (one per RT thread).
class RtLog {
 public:
  explicit RtLog(std::size_t channels);
  RtLogChannel& channel(std::size_t i) { return *channels_[i]; }
  std::size_t size() const { return channels_.size(); }
  // Consumer: every pending record of every channel, oldest first per channel.
  template <typename F>
  std::size_t drain(F&& f) {
    std::size_t n = 0;
    for (auto& c : channels_) n += c->drain(f);
    return n;
  }
  std::uint64_t dropped() const;

 private:
  std::vector<std::unique_ptr<RtLogChannel>> channels_;
};

}  // namespace ftimu::io
