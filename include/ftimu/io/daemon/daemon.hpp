// ftimud's threads, assembled: one reader per IMU, the voter, and the
// housekeeping thread that drains the RT log rings into spdlog, logs the
// counters periodically and talks to systemd (READY=1 once every IMU streams,
// STATUS=, and WATCHDOG=1 only while every real-time thread's heartbeat
// advances), and writes the warm state (warm_state_slots.hpp). Everything is allocated and opened
// in the constructor and start(); after that, only the housekeeping thread and reload() (on the
// caller's thread) allocate or format text.
//
//   Daemon d(config, logger, notifier);  // throws on a bad setup (UDP socket)
//   d.start();
//   d.reload(next);       // SIGHUP: live tunings swapped in, acknowledged
//   d.stop();             // STOPPING=1, joins every thread; well under a second
#pragma once

#include <atomic>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <spdlog/logger.h>

#include "ftimu/core/config/config.hpp"
#include "ftimu/io/daemon/imu_reader.hpp"
#include "ftimu/io/daemon/rings.hpp"
#include "ftimu/io/daemon/rt_log.hpp"
#include "ftimu/io/daemon/sd_notify.hpp"
#include "ftimu/io/daemon/udp_publisher.hpp"
#include "ftimu/io/daemon/voter_loop.hpp"
#include "ftimu/io/daemon/warm_state_slots.hpp"

namespace ftimu::io {

// The voter's part of a Config (pairing and fdir sections, daemon timing).
VoterSetup voter_setup(const Config& config);

// What a reload did. The keys whose rows say kLive (every key of filter:, pairing:,
// fdir: and daemon.log_level / daemon.stats_period) change live; the rest waits for
// a restart.
struct ReloadReport {
  std::uint64_t generation = 0;            // 1 for the first reload
  std::vector<std::string> changed;        // live keys whose values changed
  std::vector<std::string> needs_restart;  // restart-only keys that differ, not applied
  std::vector<std::string> pending;        // threads that had not applied it in time
};

class Daemon {
 public:
  // `config.daemon.devices` must list the mode's IMUs. `logger`: where the
  // housekeeping thread writes (null: spdlog's default logger). `notifier`:
  // systemd notifications (null: none).
  explicit Daemon(const Config& config, std::shared_ptr<spdlog::logger> logger = nullptr,
                  std::shared_ptr<const SdNotifier> notifier = nullptr);
  ~Daemon();
  Daemon(const Daemon&) = delete;
  Daemon& operator=(const Daemon&) = delete;

  void start();
  void stop();  // idempotent
  bool running() const { return running_; }

  // Swaps in the live part of `next` (already validated): posted to every
  // real-time thread by value, applied between two samples, acknowledged.
  // Waits up to `ack_timeout` for the acknowledgements. Call from one thread.
  ReloadReport reload(const Config& next, std::int64_t ack_timeout_ns = 1'000'000'000);
  const Config& config() const { return config_; }

  // Fault injection for the watchdog tests: freezes thread `thread` (0..n-1 the
  // readers, n the voter) once, for `ns`, at its next heartbeat.
  void freeze_thread(int thread, std::int64_t ns);
  // Whether READY=1 has been sent (every IMU has streamed).
  bool ready() const { return ready_.load(); }

  int imu_count() const { return static_cast<int>(readers_.size()); }
  const ImuLinkStatus& link(int imu) const {
    return readers_[static_cast<std::size_t>(imu)]->status();
  }
  const VoterStatus& voter() const { return voter_->status(); }
  const UdpPublisher& publisher() const { return *publisher_; }
  std::uint64_t log_dropped() const { return log_.dropped(); }
  // One line of counters (what the housekeeping thread logs every stats_period).
  std::string stats_line() const;

 private:
  void housekeeping();
  void drain_log();
  void notify_systemd(std::int64_t now);
  std::string status_text(std::int64_t now);
  void check_stream_rates(std::int64_t now);
  // Warm restart: the state file read at construction, written by housekeeping.
  std::optional<WarmState> read_warm_state(int imus);
  void write_warm_state(std::int64_t now);
  // 0..n-1 the readers, n the voter. The health is the threads' shared state
  // (atomics), not the daemon's: a const daemon still hands it out writable.
  ThreadHealth& health(int thread) const;

  Config config_;
  std::vector<std::string> device_names_;  // daemon.devices' paths, for the log lines
  std::shared_ptr<spdlog::logger> logger_;
  std::shared_ptr<const SdNotifier> notifier_;
  std::vector<std::string> grant_warnings_;  // scheduling the system refused
  DaemonThreadConfig housekeeping_thread_;
  std::atomic<std::int64_t> stats_period_ns_{0};  // live: changed by reload()
  std::uint64_t reload_generation_ = 0;
  std::atomic<bool> ready_{false};
  // Housekeeping's view of the heartbeats (that thread only).
  std::vector<std::uint64_t> last_beats_;
  std::vector<std::int64_t> last_beat_ns_;
  std::int64_t next_watchdog_ns_ = 0;
  std::int64_t next_status_ns_ = 0;
  std::int64_t status_time_ns_ = 0;  // when status_frames_ were counted
  std::vector<std::uint64_t> status_frames_;
  std::string last_status_;
  bool watchdog_starved_ = false;
  // check_stream_rates(): each IMU's frames, losses, opens and silences at the
  // window's start.
  std::int64_t rate_window_ns_ = 0;
  std::vector<std::uint64_t> rate_frames_, rate_losses_, rate_opens_, rate_silences_;
  std::vector<bool> rate_off_;  // warned, not yet back in range
  int wake_fd_ = -1;            // readers → voter
  int stop_fd_ = -1;            // main → everyone
  RtLog log_;
  std::vector<std::unique_ptr<FrameRing>> rings_;
  std::unique_ptr<FeedExchange> feeds_;  // before the threads that use it
  std::vector<std::unique_ptr<ImuReader>> readers_;
  std::unique_ptr<UdpPublisher> publisher_;
  std::unique_ptr<UdpPublisher> mavlink_publisher_;  // null unless daemon.mavlink.enabled
  std::unique_ptr<VoterLoop> voter_;
  std::string warm_path_;                 // "" : no warm state
  std::unique_ptr<WarmStateSlots> warm_;  // null with no warm state
  std::vector<std::string> warm_notes_;   // what the start-up read found, logged at start()
  std::int64_t next_warm_ns_ = 0;
  bool warm_write_failed_ = false;
  WarmState warm_last_{};
  std::vector<std::thread> threads_;
  bool running_ = false;
};

}  // namespace ftimu::io
