#include "ftimu/io/daemon.hpp"

#include <sys/eventfd.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <system_error>

#include <spdlog/spdlog.h>

#include "ftimu/io/clock.hpp"

namespace ftimu::io {

VoterSetup voter_setup(const Config& c) {
  VoterSetup v;
  v.imu_count = imu_count(c.daemon.mode);
  v.mode = vote_mode(c.daemon.mode);
  v.fdir = c.fdir;
  v.pairing = c.pairing;
  v.sample_rate = c.daemon.sample_rate;
  v.link_timeout = c.daemon.link_timeout;
  v.idle_output_period = c.daemon.idle_output_period;
  v.realtime_priority = c.daemon.realtime_priority;
  v.mavlink = c.daemon.mavlink;
  return v;
}

namespace {
int make_eventfd() {
  const int fd = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  if (fd < 0) throw std::system_error(errno, std::generic_category(), "eventfd");
  return fd;
}

spdlog::level::level_enum to_spdlog(RtLogLevel l) {
  switch (l) {
    case RtLogLevel::kDebug:
      return spdlog::level::debug;
    case RtLogLevel::kInfo:
      return spdlog::level::info;
    case RtLogLevel::kWarn:
      return spdlog::level::warn;
    case RtLogLevel::kError:
      return spdlog::level::err;
  }
  return spdlog::level::info;
}
}  // namespace

Daemon::Daemon(const Config& config, std::shared_ptr<spdlog::logger> logger)
    : config_(config),
      logger_(logger ? std::move(logger) : spdlog::default_logger()),
      log_(static_cast<std::size_t>(ftimu::imu_count(config.daemon.mode)) + 1) {
  const DaemonConfig& d = config_.daemon;
  const int n = ftimu::imu_count(d.mode);
  if (static_cast<int>(d.devices.size()) != n)
    throw std::invalid_argument("daemon.devices: the mode needs " + std::to_string(n) +
                                " devices, got " + std::to_string(d.devices.size()));
  wake_fd_ = make_eventfd();
  stop_fd_ = make_eventfd();
  publisher_ = std::make_unique<UdpPublisher>(d.outputs);
  if (d.mavlink.enabled) {
    DaemonEndpointConfig e;  // multicast options at their defaults
    e.address = d.mavlink.address;
    e.port = d.mavlink.port;
    mavlink_publisher_ = std::make_unique<UdpPublisher>(std::vector<DaemonEndpointConfig>{e});
  }
  std::vector<FrameRing*> rings;
  std::vector<const ImuLinkStatus*> links;
  for (int i = 0; i < n; ++i) {
    rings_.push_back(std::make_unique<FrameRing>());
    ImuReaderSetup s;
    s.index = i;
    s.device = d.devices[static_cast<std::size_t>(i)];
    s.filter = config_.filter;
    s.link_timeout = d.link_timeout;
    s.backoff_min = d.reopen_backoff_min;
    s.backoff_max = d.reopen_backoff_max;
    s.realtime_priority = d.realtime_priority;
    readers_.push_back(std::make_unique<ImuReader>(
        s, *rings_.back(), log_.channel(static_cast<std::size_t>(i)), wake_fd_, stop_fd_));
    rings.push_back(rings_.back().get());
    links.push_back(&readers_.back()->status());
  }
  voter_ = std::make_unique<VoterLoop>(voter_setup(config_), rings, links, *publisher_,
                                       log_.channel(static_cast<std::size_t>(n)), wake_fd_,
                                       stop_fd_, mavlink_publisher_.get());
}

Daemon::~Daemon() {
  stop();
  if (wake_fd_ >= 0) ::close(wake_fd_);
  if (stop_fd_ >= 0) ::close(stop_fd_);
}

void Daemon::start() {
  if (running_) return;
  if (config_.daemon.lock_memory && ::mlockall(MCL_CURRENT | MCL_FUTURE) != 0)
    logger_->warn("mlockall failed ({}); pages may fault in later", std::strerror(errno));
  running_ = true;
  for (auto& r : readers_) threads_.emplace_back([p = r.get()] { p->run(); });
  threads_.emplace_back([this] { voter_->run(); });
  threads_.emplace_back([this] { housekeeping(); });
  logger_->info("ftimud running: {} IMU(s), {} UDP output(s)", readers_.size(), publisher_->size());
  if (mavlink_publisher_)
    logger_->info(
        "mavlink output to {}:{} (sysid {}, compid {}, v{}): attitude {} Hz, heartbeat {} Hz",
        config_.daemon.mavlink.address, config_.daemon.mavlink.port, config_.daemon.mavlink.sysid,
        config_.daemon.mavlink.compid, config_.daemon.mavlink.version, config_.daemon.mavlink.rate,
        config_.daemon.mavlink.heartbeat_rate);
}

void Daemon::stop() {
  if (!running_) return;
  const std::uint64_t one = 1;
  (void)::write(stop_fd_, &one, sizeof one);  // readable from now on: every thread sees it
  for (auto& t : threads_) t.join();
  threads_.clear();
  running_ = false;
  drain_log();
  logger_->info("ftimud stopped: {}", stats_line());
}

void Daemon::drain_log() {
  log_.drain([this](const RtLogRecord& r) { logger_->log(to_spdlog(r.level), "{}", format(r)); });
}

std::string Daemon::stats_line() const {
  const auto r = std::memory_order_relaxed;
  std::string s = "datagrams " + std::to_string(voter().datagrams.load(r)) + " (idle " +
                  std::to_string(voter().idle_datagrams.load(r)) + ", udp dropped " +
                  std::to_string(voter().udp_dropped.load(r)) + ", udp errors " +
                  std::to_string(voter().udp_errors.load(r)) + ")";
  if (mavlink_publisher_)
    s += "; mavlink frames " + std::to_string(voter().mavlink_frames.load(r)) + " (dropped " +
         std::to_string(voter().mavlink_dropped.load(r)) + ", errors " +
         std::to_string(voter().mavlink_errors.load(r)) + ")";
  for (int i = 0; i < imu_count(); ++i) {
    const ImuLinkStatus& l = link(i);
    s += "; imu " + std::to_string(i + 1) + (l.open.load(r) ? " open" : " closed") + ": frames " +
         std::to_string(l.frames.load(r)) + ", crc " + std::to_string(l.crc_errors.load(r)) +
         ", format " + std::to_string(l.format_errors.load(r)) + ", resync bytes " +
         std::to_string(l.resync_bytes.load(r)) + ", seq gaps " +
         std::to_string(l.sequence_gaps.load(r)) + ", lost links " +
         std::to_string(l.losses.load(r)) + ", ring full " + std::to_string(l.ring_full.load(r));
  }
  if (const auto d = log_.dropped(); d > 0) s += "; log records dropped " + std::to_string(d);
  return s;
}

void Daemon::housekeeping() {
  const std::int64_t stats_ns = seconds_to_ns(config_.daemon.stats_period);
  std::int64_t next_stats = monotonic_ns() + stats_ns;
  // 20 ms: log lines appear promptly, and the rings (1024 records) cannot fill
  // in that time unless something floods them, which they count.
  while (!wait_readable(stop_fd_, 20'000'000)) {
    drain_log();
    if (stats_ns > 0 && monotonic_ns() >= next_stats) {
      logger_->info("{}", stats_line());
      next_stats += stats_ns;
    }
  }
}

}  // namespace ftimu::io
