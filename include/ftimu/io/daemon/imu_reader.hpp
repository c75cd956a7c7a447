// The reader thread of one IMU: serial bytes → frame parser (time-stamped with
// CLOCK_MONOTONIC when the read returned) → that IMU's attitude UKF → ImuFrame
// into the SPSC ring to the voter, which it then wakes.
//
// A lost device (hang-up, EOF, EIO) is closed and reopened with a doubling
// backoff; meanwhile the IMU sends nothing, so the voter's link automaton
// declares it faulted and re-admits it after its probation once frames flow
// again. Nothing here throws or allocates after start(): errors are counted
// and posted to the RT log ring.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <string>

#include "ftimu/core/config/daemon_config.hpp"
#include "ftimu/core/estimation/attitude_filter.hpp"
#include "ftimu/core/protocol/mavlink.hpp"
#include "ftimu/core/protocol/native_frame.hpp"
#include "ftimu/core/protocol/read_stamps.hpp"
#include "ftimu/io/daemon/feed_exchange.hpp"
#include "ftimu/io/daemon/rings.hpp"
#include "ftimu/io/daemon/rt_log.hpp"
#include "ftimu/io/daemon/serial_port.hpp"
#include "ftimu/io/daemon/thread_health.hpp"
#include "ftimu/io/daemon/warm_state_slots.hpp"

namespace ftimu::io {

// Written by the reader thread only, read by anyone (relaxed atomics: each
// value is a counter or a flag on its own, no cross-field invariant).
struct ImuLinkStatus {
  std::atomic<bool> open{false};
  std::atomic<std::int64_t> last_frame_ns{-1};  // receive time of the last good frame
  std::atomic<std::uint64_t> frames{0};         // good frames (parser frames_ok)
  std::atomic<std::uint64_t> crc_errors{0};
  std::atomic<std::uint64_t> format_errors{0};  // MAVLink header errors / native format errors
  std::atomic<std::uint64_t> resync_bytes{0};
  std::atomic<std::uint64_t> sequence_gaps{0};
  std::atomic<std::uint64_t> frames_lost{0};
  std::atomic<std::uint64_t> filtered_out{0};  // MAVLink frames of another sysid/compid/kind
  std::atomic<std::uint64_t> bytes{0};
  std::atomic<std::uint64_t> opens{0};
  std::atomic<std::uint64_t> losses{0};
  std::atomic<std::uint64_t> silences{0};   // open, but no frame for link_timeout ("silent")
  std::atomic<std::uint64_t> ring_full{0};  // frames the voter could not take
  std::atomic<std::uint64_t> stamps_clamped{0};
  // The board's clock went back, or jumped ahead by more than a read can span (a board
  // that restarted): its offset to the host clock was measured afresh (read_stamps.hpp).
  std::atomic<std::uint64_t> clock_jumps{0};
  std::atomic<std::uint64_t> filter_resets{0};
  // Samples the ingress checks refused (sample_gate.hpp), by reason, and readings
  // kept without their magnetometer.
  std::atomic<std::uint64_t> rejected_not_finite{0};
  std::atomic<std::uint64_t> rejected_range{0};
  std::atomic<std::uint64_t> rejected_gyro_step{0};
  std::atomic<std::uint64_t> mag_dropped{0};
  std::uint64_t rejected() const {
    const auto r = std::memory_order_relaxed;
    return rejected_not_finite.load(r) + rejected_range.load(r) + rejected_gyro_step.load(r);
  }
};

struct ImuReaderSetup {
  int index = 0;  // 0-based IMU
  DaemonDeviceConfig device;
  FilterConfig filter;
  double link_timeout = 0.1;
  double backoff_min = 0.1;
  double backoff_max = 2.0;
  DaemonThreadConfig thread;  // what the system granted of daemon.threads.readers
  // Warm restart (warm_state_slots.hpp): where the filter's state is published every
  // `warm_period` s of samples (null: not kept), and the saved state its filter goes on
  // from at the first sample, if that sample is at most `resume_max_age` s after it.
  WarmStateSlots* warm = nullptr;
  double warm_period = 0.1;
  bool resume_valid = false;
  AttitudeFilterState resume;
  double resume_max_age = 0.0;
  double sample_rate = 200.0;  // Hz: the resumed filter's last sample is one period back
};

class ImuReader {
 public:
  // `wake_voter`: eventfd written after every push; `stop`: eventfd that, once
  // readable, ends run().
  // `feeds`: where it publishes its IMU's newest samples and takes its filter's feeds
  // (sensor-level reconfiguration, feed_exchange.hpp).
  ImuReader(const ImuReaderSetup& setup, FrameRing& ring, RtLogChannel& log, int wake_voter,
            int stop, FeedExchange& feeds);
  void run();  // the thread body
  const ImuLinkStatus& status() const { return status_; }
  ThreadHealth& health() { return health_; }
  const ThreadHealth& health() const { return health_; }
  // The main thread's end of the reload path (filter tunings).
  TuningRing<ReaderTuning>& tunings() { return tunings_; }

  // The thread never sleeps longer than this between heartbeats (waiting for
  // bytes, or between retries to open a lost device).
  static constexpr std::int64_t kMaxSleepNs = 50'000'000;

 private:
  void collect(const ImuSample& sample, std::uint64_t device_time_us, std::int64_t read_ns);
  void flush_chunk(std::int64_t read_ns);
  void on_sample(const ImuSample& s, std::int64_t read_ns);
  void process(std::span<const std::uint8_t> bytes, std::int64_t t_ns);
  void publish_counters();
  void reset_parsers();
  void note_ingress(const IngressCounters& before);
  const FeedInput* take_feeds();          // the voter's feeds for this sample (null: own sensors)
  bool wait(std::int64_t ns);             // false when stopping; beats meanwhile
  void beat();                            // heartbeat, freeze injection, pending tunings
  void resume_filter(std::int64_t t_ns);  // the warm restart, at the first sample

  ImuReaderSetup setup_;
  FrameRing& ring_;
  RtLogChannel& log_;
  int wake_voter_;
  int stop_;
  SerialPort port_;
  MavlinkImuStream mavlink_;
  NativeFrameDecoder native_;
  AttitudeFilter filter_;
  SampleGate gate_;
  ImuFrame frame_;
  ImuLinkStatus status_;
  ThreadHealth health_;
  TuningRing<ReaderTuning> tunings_;
  // Sensor-level reconfiguration: the exchange, this filter's feeds as last taken, and
  // the other IMUs' newest readings as last read.
  FeedExchange& exchange_;
  std::uint32_t feeds_version_ = 0;
  FilterFeeds feeds_;
  double max_source_age_s_ = 0.05;
  SensorFeeder feeder_;
  std::uint32_t seeded_ = 0;       // the generation of the last seed applied
  bool resume_pending_ = false;    // setup_.resume waits for the first sample
  std::int64_t next_warm_ns_ = 0;  // sample time of the next state published
  std::array<SourceSample, kMaxImus> sources_{};
  FeedInput feed_input_;
  // Totals of the parsers before the current connection (they restart on reopen).
  MavlinkCounters mav_base_{};
  NativeCounters nat_base_{};
  std::uint64_t filtered_base_ = 0;
  ReadClock clock_;  // this link's board clock against the host's
  // The samples of the read being processed (a 1 KiB read holds at most ~20 frames).
  std::array<ReadSample, 64> chunk_{};
  std::size_t chunk_size_ = 0;
  std::int64_t opened_ns_ = 0;
  bool silent_ = false;
};

MavlinkImuFilter mavlink_filter(const DaemonDeviceConfig& d);

}  // namespace ftimu::io
