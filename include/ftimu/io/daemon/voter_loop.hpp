// The voter thread: drains the readers' rings into the FramePairer, runs the
// FaultTolerantVoter on every time-aligned set and publishes one datagram per
// set to every UDP endpoint. It sleeps in ppoll() on the readers' wake-up
// eventfd with a timeout of half a sample period, so a set that waits for a
// silent IMU is still released by the pairer's max_wait, at full rate. With
// daemon.mavlink enabled, MavlinkOutput picks the MAVLink frames due after each
// datagram and a second UdpPublisher sends them, one frame per UDP datagram.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <span>

#include "ftimu/core/fdir/voter.hpp"
#include "ftimu/core/protocol/datagram.hpp"
#include "ftimu/core/protocol/mavlink_output.hpp"
#include "ftimu/io/daemon/feed_exchange.hpp"
#include "ftimu/io/daemon/imu_reader.hpp"
#include "ftimu/io/daemon/rings.hpp"
#include "ftimu/io/daemon/rt_log.hpp"
#include "ftimu/io/daemon/thread_health.hpp"
#include "ftimu/io/daemon/udp_publisher.hpp"
#include "ftimu/io/daemon/warm_state_slots.hpp"

namespace ftimu::io {

struct VoterSetup {
  int imu_count = 2;
  VoteMode mode = VoteMode::kDuplex;
  FdirConfig fdir;
  PairingConfig pairing;
  double sample_rate = 200.0;       // Hz
  double link_timeout = 0.1;        // s
  double idle_output_period = 0.1;  // s
  DaemonThreadConfig thread;        // what the system granted of daemon.threads.voter
  MavlinkOutputConfig mavlink;      // its `enabled` is the daemon's business (the publisher)
  // Warm restart (warm_state_slots.hpp): where the learned alignments are published every
  // `warm_period` s of sets (null: not kept), and those restored before the first set.
  WarmStateSlots* warm = nullptr;
  double warm_period = 0.1;
  std::array<AlignmentSnapshot, kMaxImus> restored_alignment{};
  LearningSnapshot restored_learning;  // the monitor's learning (voter_learning.cpp)
};

struct VoterStatus {
  std::atomic<std::uint64_t> datagrams{0};       // published (voted or idle)
  std::atomic<std::uint64_t> idle_datagrams{0};  // "no valid output" for lack of samples
  std::atomic<std::uint64_t> udp_dropped{0};
  std::atomic<std::uint64_t> udp_errors{0};
  std::atomic<std::uint64_t> mavlink_frames{0};   // MAVLink frames sent
  std::atomic<std::uint64_t> mavlink_dropped{0};  // socket buffer full
  std::atomic<std::uint64_t> mavlink_errors{0};   // any other send failure
  std::atomic<std::uint64_t> pair_rejected{0};    // frames the pairer refused (too old, full)
  std::atomic<std::uint8_t> faulty_mask{0};
  std::atomic<std::uint8_t> status{2};  // Datagram::SystemStatus of the last datagram
  std::atomic<std::uint8_t> source{0};
};

class VoterLoop {
 public:
  // `feeds`: where it publishes each filter's feeds for the reader threads.
  VoterLoop(const VoterSetup& setup, std::span<FrameRing* const> rings,
            std::span<const ImuLinkStatus* const> links, UdpPublisher& out, RtLogChannel& log,
            int wake, int stop, FeedExchange& feeds, UdpPublisher* mavlink_out = nullptr);
  void run();  // the thread body
  const VoterStatus& status() const { return status_; }
  ThreadHealth& health() { return health_; }
  const ThreadHealth& health() const { return health_; }
  // The main thread's end of the reload path (fdir thresholds, pairing).
  TuningRing<VoterTuning>& tunings() { return tunings_; }

  // The longest sleep between heartbeats, whatever the sample rate.
  static constexpr std::int64_t kMaxSleepNs = 50'000'000;

 private:
  void publish(const VotedAttitude* v, std::int64_t now);
  void fill_health(std::int64_t now);
  void beat();  // heartbeat, freeze injection, pending tunings
  void publish_mavlink(std::int64_t now);
  void publish_warm(std::int64_t t_ns);  // the alignments, every warm_period

  VoterSetup setup_;
  std::array<FrameRing*, kMaxImus> rings_{};
  std::array<const ImuLinkStatus*, kMaxImus> links_{};
  UdpPublisher& out_;
  RtLogChannel& log_;
  int wake_;
  int stop_;
  FramePairer pairer_;
  FaultTolerantVoter voter_;
  FeedExchange& feeds_;
  std::array<FilterFeeds, kMaxImus> logged_feeds_{};  // the feeds last logged
  ImuSet logged_rejoining_;                           // the filters last logged waiting
  bool logged_mag_disturbed_ = false;                 // VotedAttitude::mag_disturbed, last logged
  void publish_feeds(const VotedAttitude& v);
  void fill_condition(const VotedAttitude& v);
  ImuFrame scratch_;
  Datagram datagram_;
  std::array<std::uint8_t, Datagram::kSize> wire_{};     // version 1
  std::array<std::uint8_t, Datagram::kSizeV2> wire2_{};  // version 2, when an output wants it
  UdpPublisher* mavlink_out_;                            // null: MAVLink output off
  MavlinkOutput mavlink_;
  MavlinkFrames mavlink_frames_;
  std::int64_t last_publish_ns_ = 0;
  std::int64_t last_voted_ns_ = 0;
  std::int64_t next_warm_ns_ = 0;     // sample time of the next alignments published
  LearningSnapshot learning_;         // publish_warm's scratch
  std::uint64_t events_dropped_ = 0;  // voter_.events_dropped() last logged
  bool idle_ = false;
  VoterStatus status_;
  ThreadHealth health_;
  TuningRing<VoterTuning> tunings_;
};

}  // namespace ftimu::io
