#include "ftimu/io/daemon/daemon.hpp"

#include <pthread.h>
#include <sys/eventfd.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <system_error>

#include <spdlog/spdlog.h>

#include "ftimu/core/config/setting_diff.hpp"
#include "ftimu/io/common/clock.hpp"
#include "ftimu/io/daemon/thread_setup.hpp"

namespace ftimu::io {

VoterSetup voter_setup(const Config& c) {
  VoterSetup v;
  v.imu_count = imu_count(c.daemon.mode);
  v.mode = c.daemon.mode;
  v.fdir = c.fdir;
  v.pairing = c.pairing;
  v.sample_rate = c.daemon.sample_rate;
  v.link_timeout = c.daemon.link_timeout;
  v.idle_output_period = c.daemon.idle_output_period;
  v.thread = c.daemon.threads.voter;
  v.mavlink = c.daemon.mavlink;
  return v;
}

namespace {
void name_this_thread(const std::string& name) {
  (void)::pthread_setname_np(::pthread_self(), name.substr(0, 15).c_str());
}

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

Daemon::Daemon(const Config& config, std::shared_ptr<spdlog::logger> logger,
               std::shared_ptr<const SdNotifier> notifier)
    : config_(config),
      logger_(logger ? std::move(logger) : spdlog::default_logger()),
      notifier_(std::move(notifier)),
      log_(static_cast<std::size_t>(ftimu::imu_count(config.daemon.mode)) + 1) {
  const DaemonConfig& d = config_.daemon;
  for (const DaemonDeviceConfig& dev : d.devices) device_names_.push_back(dev.path);
  stats_period_ns_ = seconds_to_ns(d.stats_period);
  // What the system allows, asked once here so that a refusal is one warning
  // with its reason; the threads then apply only what was granted.
  auto grant = [&](const DaemonThreadConfig& t, const char* name) {
    ThreadGrant g = grant_thread_setup(t, name);
    grant_warnings_.insert(grant_warnings_.end(), g.warnings.begin(), g.warnings.end());
    return g.granted;
  };
  const DaemonThreadConfig reader_thread = grant(d.threads.readers, "reader threads");
  const DaemonThreadConfig voter_thread = grant(d.threads.voter, "voter thread");
  housekeeping_thread_ = grant(d.threads.housekeeping, "housekeeping thread");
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
  feeds_ = std::make_unique<FeedExchange>();
  const std::optional<WarmState> restored = read_warm_state(n);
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
    s.thread = reader_thread;
    s.warm = warm_.get();
    s.warm_period = d.state.period;
    s.sample_rate = d.sample_rate;
    if (restored && restored->imu[static_cast<std::size_t>(i)].filter_valid) {
      s.resume_valid = true;
      s.resume = restored->imu[static_cast<std::size_t>(i)].filter;
      s.resume_max_age = d.state.max_age;
    }
    readers_.push_back(std::make_unique<ImuReader>(
        s, *rings_.back(), log_.channel(static_cast<std::size_t>(i)), wake_fd_, stop_fd_, *feeds_));
    rings.push_back(rings_.back().get());
    links.push_back(&readers_.back()->status());
  }
  VoterSetup vs = voter_setup(config_);
  vs.thread = voter_thread;
  vs.warm = warm_.get();
  vs.warm_period = d.state.period;
  if (restored)
    for (int i = 0; i < n; ++i) {
      const WarmImuState& w = restored->imu[static_cast<std::size_t>(i)];
      vs.restored_alignment[static_cast<std::size_t>(i)] = {w.align_valid, w.align};
    }
  if (restored) vs.restored_learning = {restored->learning_valid, restored->learning};
  voter_ = std::make_unique<VoterLoop>(vs, rings, links, *publisher_,
                                       log_.channel(static_cast<std::size_t>(n)), wake_fd_,
                                       stop_fd_, *feeds_, mavlink_publisher_.get());
  last_beats_.assign(static_cast<std::size_t>(n) + 1, 0);
  last_beat_ns_.assign(static_cast<std::size_t>(n) + 1, 0);
  status_frames_.assign(static_cast<std::size_t>(n), 0);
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
  for (const std::string& w : grant_warnings_) logger_->warn("{}", w);
  for (const std::string& w : warm_notes_) logger_->info("{}", w);
  running_ = true;
  const std::int64_t now = monotonic_ns();
  std::fill(last_beat_ns_.begin(), last_beat_ns_.end(), now);
  next_status_ns_ = status_time_ns_ = now;
  // The first heartbeat check comes half a watchdog period after the threads start,
  // as every later one: checked at once, threads not yet scheduled on a loaded
  // machine would read as stalled.
  next_watchdog_ns_ =
      now + (notifier_ ? std::max<std::int64_t>(notifier_->watchdog_ns(), 0) / 2 : 0);
  if (notifier_) notifier_->status("starting: waiting for every IMU to stream");
  // Named (at most 15 characters) for `ps -L`, `top -H`, gdb and perf.
  for (std::size_t i = 0; i < readers_.size(); ++i)
    threads_.emplace_back([p = readers_[i].get(), i] {
      name_this_thread("ftimud-imu" + std::to_string(i + 1));
      p->run();
    });
  threads_.emplace_back([this] {
    name_this_thread("ftimud-voter");
    voter_->run();
  });
  threads_.emplace_back([this] {
    name_this_thread("ftimud-house");
    housekeeping();
  });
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
  if (notifier_) notifier_->stopping();
  const std::uint64_t one = 1;
  (void)::write(stop_fd_, &one, sizeof one);  // readable from now on: every thread sees it
  for (auto& t : threads_) t.join();
  threads_.clear();
  running_ = false;
  drain_log();
  logger_->info("ftimud stopped: {}", stats_line());
}

void Daemon::drain_log() {
  log_.drain([this](const RtLogRecord& r) {
    logger_->log(to_spdlog(r.level), "{}", format(r, device_names_));
  });
}

std::string Daemon::stats_line() const {
  const auto r = std::memory_order_relaxed;
  std::string s = "datagrams " + std::to_string(voter().datagrams.load(r)) + " (idle " +
                  std::to_string(voter().idle_datagrams.load(r)) + ", udp dropped " +
                  std::to_string(voter().udp_dropped.load(r)) + ", udp errors " +
                  std::to_string(voter().udp_errors.load(r)) + "), pairer dropped " +
                  std::to_string(voter().pair_rejected.load(r));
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

ThreadHealth& Daemon::health(int thread) const {
  return thread < imu_count() ? readers_[static_cast<std::size_t>(thread)]->health()
                              : voter_->health();
}

void Daemon::freeze_thread(int thread, std::int64_t ns) {
  health(thread).freeze_request_ns.store(std::max<std::int64_t>(ns, 1));
}

ReloadReport Daemon::reload(const Config& next, std::int64_t ack_timeout_ns) {
  ReloadReport r;
  r.generation = ++reload_generation_;
  // The rows' reload flags decide (core/setting.hpp): live keys are applied, the
  // others named and kept until a restart.
  for (const SettingChange& c : setting_changes(config_, next))
    (c.live ? r.changed : r.needs_restart).push_back(c.key);
  // Only the live fields are written: the restart-only ones (device paths, ...) are
  // read by the housekeeping thread meanwhile.
  apply_live_settings(config_, next);

  // Every thread gets the new set, changed or not, so that the acknowledgement
  // proves each one is taking reloads.
  std::vector<std::pair<std::string, const ThreadHealth*>> waiting;
  for (int i = 0; i < imu_count(); ++i) {
    ImuReader& reader = *readers_[static_cast<std::size_t>(i)];
    if (!reader.tunings().push(ReaderTuning{config_.filter, r.generation}))
      r.pending.push_back("reader thread of imu " + std::to_string(i + 1) + " (queue full)");
    else
      waiting.emplace_back("reader thread of imu " + std::to_string(i + 1), &reader.health());
  }
  if (!voter_->tunings().push(VoterTuning{config_.fdir, config_.pairing, r.generation}))
    r.pending.push_back("voter thread (queue full)");
  else
    waiting.emplace_back("voter thread", &voter_->health());
  logger_->set_level(spdlog::level::from_str(config_.daemon.log_level));
  stats_period_ns_ = seconds_to_ns(config_.daemon.stats_period);

  const std::int64_t deadline = monotonic_ns() + ack_timeout_ns;
  auto acked = [&](const ThreadHealth* h) {
    return h->tuning_generation.load(std::memory_order_acquire) >= r.generation;
  };
  while (
      running_ && monotonic_ns() < deadline &&
      !std::all_of(waiting.begin(), waiting.end(), [&](const auto& w) { return acked(w.second); }))
    sleep_until_ns(monotonic_ns() + 1'000'000);
  for (const auto& [name, h] : waiting)
    if (running_ && !acked(h)) r.pending.push_back(name);
  return r;
}

std::string Daemon::status_text(std::int64_t now) {
  static const char* kStatus[] = {"normal", "degraded", "no valid output"};
  const auto rel = std::memory_order_relaxed;
  const unsigned st = voter().status.load(rel);
  std::string s = ready_ ? std::string(st < 3 ? kStatus[st] : "?") : "starting";
  const unsigned faulty = voter().faulty_mask.load(rel);
  if (faulty != 0) {
    s += " (isolated:";
    for (int i = 0; i < imu_count(); ++i)
      if (faulty & (1u << i)) s += " imu " + std::to_string(i + 1);
    s += ")";
  }
  const double span_s = std::max(static_cast<double>(now - status_time_ns_) * 1e-9, 1e-3);
  status_time_ns_ = now;
  for (int i = 0; i < imu_count(); ++i) {
    const ImuLinkStatus& l = link(i);
    const std::uint64_t frames = l.frames.load(rel);
    const std::int64_t last = l.last_frame_ns.load(rel);
    s += "; imu " + std::to_string(i + 1) + ": ";
    if (!l.open.load(rel))
      s += "no device (" + config_.daemon.devices[static_cast<std::size_t>(i)].path + ")";
    else if (last < 0 || now - last > seconds_to_ns(config_.daemon.link_timeout))
      s += "silent";
    else
      s +=
          std::to_string(static_cast<long>(
              static_cast<double>(frames - status_frames_[static_cast<std::size_t>(i)]) / span_s)) +
          " Hz";
    status_frames_[static_cast<std::size_t>(i)] = frames;
  }
  return s;
}

void Daemon::notify_systemd(std::int64_t now) {
  if (!ready_) {
    const std::int64_t timeout = seconds_to_ns(config_.daemon.link_timeout);
    bool streaming = true;
    for (int i = 0; i < imu_count(); ++i) {
      const std::int64_t last = link(i).last_frame_ns.load(std::memory_order_relaxed);
      streaming = streaming && link(i).open.load() && last >= 0 && now - last <= timeout;
    }
    if (streaming) {
      ready_ = true;
      logger_->info("every IMU streams: ready");
      if (notifier_) notifier_->ready();
      next_status_ns_ = now;
    }
  }
  if (notifier_ && now >= next_status_ns_) {
    next_status_ns_ = now + 1'000'000'000;
    std::string s = status_text(now);
    if (s != last_status_) notifier_->status(s);
    last_status_ = std::move(s);
  }
  // The watchdog is fed only while every real-time thread has gone round its
  // loop since the last ping: a thread stuck in a driver or a livelock stops
  // the pings, and systemd restarts the service (Restart=on-failure).
  if (!notifier_ || notifier_->watchdog_ns() <= 0 || now < next_watchdog_ns_) return;
  next_watchdog_ns_ = now + notifier_->watchdog_ns() / 2;
  std::string stalled;
  for (int t = 0; t <= imu_count(); ++t) {
    const std::uint64_t beats = health(t).beats.load(std::memory_order_relaxed);
    const auto k = static_cast<std::size_t>(t);
    if (beats != last_beats_[k]) {
      last_beats_[k] = beats;
      last_beat_ns_[k] = now;
    } else {
      stalled += (stalled.empty() ? "" : ", ") +
                 (t < imu_count() ? "reader thread of imu " + std::to_string(t + 1)
                                  : std::string("voter thread")) +
                 " (no heartbeat for " + std::to_string((now - last_beat_ns_[k]) / 1'000'000) +
                 " ms)";
    }
  }
  if (stalled.empty()) {
    notifier_->watchdog();
    if (watchdog_starved_) logger_->info("every thread runs again: watchdog fed");
    watchdog_starved_ = false;
  } else if (!watchdog_starved_) {
    watchdog_starved_ = true;
    logger_->error("watchdog not fed: {}", stalled);
  }
}

// Pairing tolerance and wait are in periods of daemon.sample_rate, and the voter's
// wake-ups follow it: an IMU that streams at another rate (a board configured for
// 1 kHz under the default 200 Hz) pairs badly, so say so, naming both rates. Over
// 5 s windows in which the link stayed open; once per episode.
void Daemon::check_stream_rates(std::int64_t now) {
  constexpr std::int64_t kWindow = 5'000'000'000;
  const auto n = static_cast<std::size_t>(imu_count());
  const auto r = std::memory_order_relaxed;
  if (rate_frames_.size() != n) {
    rate_frames_.assign(n, 0);
    rate_losses_.assign(n, 0);
    rate_opens_.assign(n, 0);
    rate_silences_.assign(n, 0);
    rate_off_.assign(n, false);
    rate_window_ns_ = 0;
  }
  if (rate_window_ns_ != 0 && now - rate_window_ns_ < kWindow) return;
  const double seconds = ns_to_seconds(now - rate_window_ns_);
  const double nominal = config_.daemon.sample_rate;
  for (std::size_t i = 0; i < n; ++i) {
    const ImuLinkStatus& l = link(static_cast<int>(i));
    const std::uint64_t frames = l.frames.load(r), losses = l.losses.load(r),
                        opens = l.opens.load(r), silences = l.silences.load(r);
    // Streaming for the whole window: no loss, no (re)open and no stall in it (a
    // 2 s stall with the pty open read as "120 Hz, set daemon.sample_rate"), and
    // frames came. A stall under way at the window's end has cost it less than
    // link_timeout of frames, and keeps the next window from being judged.
    const bool judged = rate_window_ns_ != 0 && losses == rate_losses_[i] &&
                        opens == rate_opens_[i] && silences == rate_silences_[i] &&
                        frames > rate_frames_[i];
    if (judged) {
      const double hz = static_cast<double>(frames - rate_frames_[i]) / seconds;
      // Each IMU is paired and its link judged by its own rate (stream_period.hpp), so a
      // slower board is only named; a faster one outpaces the voter's wake-ups.
      const bool off = hz < 0.8 * nominal || hz > 1.25 * nominal;
      if (off && !rate_off_[i] && hz > nominal)
        logger_->warn(
            "imu {} streams at {:.0f} Hz, daemon.sample_rate is {:.0f} Hz: set it to the fastest "
            "IMU's rate (the voter wakes twice per its period)",
            i + 1, hz, nominal);
      else if (off && !rate_off_[i])
        logger_->info(
            "imu {} streams at {:.0f} Hz, below daemon.sample_rate ({:.0f} Hz): paired at its "
            "own rate",
            i + 1, hz, nominal);
      else if (!off && rate_off_[i])
        logger_->info("imu {} streams at {:.0f} Hz again, as daemon.sample_rate", i + 1, hz);
      rate_off_[i] = off;
    }
    rate_frames_[i] = frames;
    rate_losses_[i] = losses;
    rate_opens_[i] = opens;
    rate_silences_[i] = silences;
  }
  rate_window_ns_ = now;
}

void Daemon::housekeeping() {
  (void)apply_thread_setup(housekeeping_thread_);  // granted at start-up; best effort
  std::int64_t next_stats = monotonic_ns() + stats_period_ns_.load();
  // 20 ms: log lines appear promptly, and the rings (1024 records) cannot fill
  // in that time unless something floods them, which they count.
  while (!wait_readable(stop_fd_, 20'000'000)) {
    drain_log();
    const std::int64_t now = monotonic_ns();
    notify_systemd(now);
    check_stream_rates(now);
    write_warm_state(now);
    const std::int64_t stats_ns = stats_period_ns_.load();
    if (stats_ns > 0 && now >= next_stats) {
      logger_->info("{}", stats_line());
      next_stats = now + stats_ns;
    } else if (stats_ns > 0 && next_stats - now > stats_ns) {
      next_stats = now + stats_ns;  // a reload shortened the period
    }
  }
}

// The warm state of the daemon that stopped (issue 19, item 3), if it is this mode's and
// young enough; what was found goes to the log at start(). Never an error: a missing,
// old, foreign or damaged file is a cold start.
std::optional<WarmState> Daemon::read_warm_state(int imus) {
  const DaemonStateConfig& c = config_.daemon.state;
  warm_path_ = warm_state_path(c.path);
  if (warm_path_.empty()) return std::nullopt;
  warm_ = std::make_unique<WarmStateSlots>();
  const WarmStateRead r = read_warm_state_file(warm_path_);
  if (!r.problem.empty()) {
    warm_notes_.push_back("warm state not restored: " + r.problem + "; a cold start");
    return std::nullopt;
  }
  if (!r.state) return std::nullopt;  // none: the first start since boot
  const double age = ns_to_seconds(monotonic_ns() - r.state->saved_ns);
  char text[256];
  if (r.state->imu_count != imus ||
      r.state->mode != static_cast<std::uint8_t>(config_.daemon.mode)) {
    warm_notes_.push_back("warm state " + warm_path_ +
                          " was saved for another mode or IMU count; a cold start");
    return std::nullopt;
  }
  if (!(age >= 0.0) || age > c.max_age) {
    std::snprintf(text, sizeof text,
                  "warm state %s is %.1f s old (daemon.state.max_age %.1f s); a cold start",
                  warm_path_.c_str(), age, c.max_age);
    warm_notes_.push_back(text);
    return std::nullopt;
  }
  std::snprintf(text, sizeof text,
                "warm state %s, %.2f s old: the filters go on from it at their first sample",
                warm_path_.c_str(), age);
  warm_notes_.push_back(text);
  warm_last_ = *r.state;
  return r.state;
}

// Every daemon.state.period: what the threads last published, to the file. A slot
// caught mid-write keeps its previous copy; a failure is logged once until it clears.
void Daemon::write_warm_state(std::int64_t now) {
  if (!warm_ || now < next_warm_ns_) return;
  next_warm_ns_ = now + seconds_to_ns(config_.daemon.state.period);
  WarmState& s = warm_last_;
  s.saved_ns = now;
  s.imu_count = static_cast<std::uint8_t>(readers_.size());
  s.mode = static_cast<std::uint8_t>(config_.daemon.mode);
  bool any = false;
  for (int i = 0; i < static_cast<int>(readers_.size()); ++i) {
    WarmImuState& m = s.imu[static_cast<std::size_t>(i)];
    if (warm_->filter(i, m.filter)) m.filter_valid = true;
    AlignmentSnapshot a;
    if (warm_->alignment(i, a)) m.align_valid = a.valid, m.align = a.align;
    any = any || m.filter_valid;
  }
  LearningSnapshot l;
  if (warm_->learning(l)) s.learning_valid = l.valid, s.learning = l.bytes;
  if (!any) return;  // nothing has run yet: keep what a previous daemon left
  const std::string e = write_warm_state_file(warm_path_, s);
  if (!e.empty() && !warm_write_failed_) logger_->warn("warm state: {}", e);
  if (e.empty() && warm_write_failed_) logger_->info("warm state written again to {}", warm_path_);
  warm_write_failed_ = !e.empty();
}

}  // namespace ftimu::io
