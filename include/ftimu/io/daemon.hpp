// ftimud's threads, assembled: one reader per IMU, the voter, and the
// housekeeping thread that drains the RT log rings into spdlog and logs the
// counters periodically. Everything is allocated and opened in the
// constructor and start(); after that, only the housekeeping thread
// allocates or formats text.
//
//   Daemon d(config);     // throws on a bad setup (UDP socket, thread start)
//   d.start();
//   ...                   // signals are the caller's business (tools/ftimud)
//   d.stop();             // joins every thread; well under a second
#pragma once

#include <atomic>
#include <memory>
#include <thread>
#include <vector>

#include <spdlog/logger.h>

#include "ftimu/core/config.hpp"
#include "ftimu/io/imu_reader.hpp"
#include "ftimu/io/rings.hpp"
#include "ftimu/io/rt_log.hpp"
#include "ftimu/io/udp_publisher.hpp"
#include "ftimu/io/voter_loop.hpp"

namespace ftimu::io {

// The voter's part of a Config (pairing and fdir sections, daemon timing).
VoterSetup voter_setup(const Config& config);

class Daemon {
 public:
  // `config.daemon.devices` must list the mode's IMUs. `logger`: where the
  // housekeeping thread writes (null: spdlog's default logger).
  explicit Daemon(const Config& config, std::shared_ptr<spdlog::logger> logger = nullptr);
  ~Daemon();
  Daemon(const Daemon&) = delete;
  Daemon& operator=(const Daemon&) = delete;

  void start();
  void stop();  // idempotent
  bool running() const { return running_; }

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

  Config config_;
  std::shared_ptr<spdlog::logger> logger_;
  int wake_fd_ = -1;  // readers → voter
  int stop_fd_ = -1;  // main → everyone
  RtLog log_;
  std::vector<std::unique_ptr<FrameRing>> rings_;
  std::vector<std::unique_ptr<ImuReader>> readers_;
  std::unique_ptr<UdpPublisher> publisher_;
  std::unique_ptr<UdpPublisher> mavlink_publisher_;  // null unless daemon.mavlink.enabled
  std::unique_ptr<VoterLoop> voter_;
  std::vector<std::thread> threads_;
  bool running_ = false;
};

}  // namespace ftimu::io
