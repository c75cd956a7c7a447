// End-to-end harness: emulated IMUs on pseudo-terminals → the daemon
// (in-process, its real threads) → a loopback subscriber. The emulator runs on
// the test's thread; every datagram is kept with its receive time.
#pragma once

#include <pthread.h>
#include <sched.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <vector>

#include <spdlog/logger.h>
#include <spdlog/sinks/ostream_sink.h>

#include "ftimu/client.hpp"
#include "ftimu/io/common/clock.hpp"
#include "ftimu/io/daemon/daemon.hpp"
#include "ftimu/io/sim/imu_emulator.hpp"
#include "ftimu/sim/fault.hpp"
#include "temp_dir.hpp"

namespace ftimu::test {

// The emulator stands for independent IMU boards: a parallel build must not
// delay one IMU's frame behind another's on this thread either. Best effort.
class RealtimeScope {
 public:
  explicit RealtimeScope(int priority) {
    ::pthread_getschedparam(::pthread_self(), &policy_, &saved_);
    sched_param p{};
    p.sched_priority = priority;
    active_ = ::pthread_setschedparam(::pthread_self(), SCHED_FIFO, &p) == 0;
  }
  ~RealtimeScope() {
    if (active_) ::pthread_setschedparam(::pthread_self(), policy_, &saved_);
  }
  RealtimeScope(const RealtimeScope&) = delete;
  RealtimeScope& operator=(const RealtimeScope&) = delete;

 private:
  int policy_ = SCHED_OTHER;
  sched_param saved_{};
  bool active_ = false;
};

struct Received {
  Datagram d;
  std::int64_t recv_ns = 0;
};

class DaemonHarness {
 public:
  DaemonHarness(VoteMode mode, ImuProtocol protocol, sim::Scenario scenario)
      : scenario_(std::move(scenario)),
        sub_(io_, client::SubscriberOptions{"127.0.0.1", 0, "", "0.0.0.0"}) {
    const int n = imu_count(mode);
    scenario_.imus = n;
    config_.daemon.mode = mode;
    config_.daemon.outputs.front().port = sub_.local_port();
    config_.daemon.reopen_backoff_min = 0.05;
    config_.daemon.reopen_backoff_max = 0.2;
    config_.daemon.stats_period = 0;
    // The readers and the voter must not starve behind a parallel build: the test
    // asserts timing-dependent outcomes. Without the privilege the daemon logs and goes on.
    config_.daemon.threads.readers.priority = 10;
    config_.daemon.threads.voter.priority = 10;
    for (int i = 0; i < n; ++i) {
      links_.push_back(io::EmuLink::pty(dir_.file("imu" + std::to_string(i + 1))));
      DaemonDeviceConfig d;
      d.path = links_.back()->path();
      d.protocol = protocol;
      config_.daemon.devices.push_back(d);
      io::ImuFrameEncoderOptions o;
      o.protocol = protocol;
      o.compid = static_cast<std::uint8_t>(1 + i);
      o.imu_id = static_cast<std::uint8_t>(i);
      encoders_.push_back(o);
    }
  }

  Config& config() { return config_; }
  const Config& config() const { return config_; }
  const sim::Scenario& scenario() const { return scenario_; }
  const TempDir& dir() const { return dir_; }
  io::EmuLink& link(int i) { return *links_[static_cast<std::size_t>(i)]; }
  io::Daemon& daemon() { return *daemon_; }
  // systemd notifications of the next run() (none by default).
  void set_notifier(std::shared_ptr<const io::SdNotifier> n) { notifier_ = std::move(n); }
  std::string log_text() const { return log_.str(); }

  // Plays the flight (at `factor` × real time) through the daemon. The
  // write time of every step is kept (write_ns()).
  io::EmulatorStats run(double factor = 1.0, const io::ImuEmulator::Before& before = {},
                        const io::ImuEmulator::After& after = {}) {
    auto sink = std::make_shared<spdlog::sinks::ostream_sink_mt>(log_);
    auto logger = std::make_shared<spdlog::logger>("e2e", sink);
    logger->set_level(spdlog::level::debug);
    daemon_ = std::make_unique<io::Daemon>(config_, logger, notifier_);
    daemon_->start();
    // Frames written before the daemon has the port open would be flushed, so wait.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    for (int i = 0; i < daemon_->imu_count(); ++i)
      while (!daemon_->link(i).open.load() && std::chrono::steady_clock::now() < deadline)
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    for (int i = 0; i < daemon_->imu_count(); ++i)
      if (!daemon_->link(i).open.load()) throw std::runtime_error("daemon did not open the ptys");

    std::atomic<bool> stop_rx{false};
    std::thread rx([&] {
      const RealtimeScope rt(9);
      while (!stop_rx.load()) {
        if (auto r = sub_.receive(std::chrono::milliseconds(20))) {
          std::lock_guard<std::mutex> g(mutex_);
          received_.push_back({r->datagram, io::monotonic_ns()});
        }
      }
    });
    auto source = io::make_flight_source(scenario_, false);
    std::vector<io::EmuLink*> raw;
    for (auto& l : links_) raw.push_back(l.get());
    io::ImuEmulator emu(*source, raw, encoders_, factor);
    std::atomic<bool> stop{false};
    const RealtimeScope rt(11);
    write_ns_.clear();
    const io::EmulatorStats st =
        emu.run(stop, -1, before, [&](const io::EmuStep& s, std::int64_t w) {
          write_ns_.push_back(w);
          if (after) after(s, w);
        });
    std::this_thread::sleep_for(std::chrono::milliseconds(150));  // the last sets drain
    stop_rx = true;
    rx.join();
    const auto t0 = std::chrono::steady_clock::now();
    daemon_->stop();
    stop_time_ = std::chrono::steady_clock::now() - t0;
    return st;
  }

  std::vector<Received> received() {
    std::lock_guard<std::mutex> g(mutex_);
    return received_;
  }
  const std::vector<std::int64_t>& write_ns() const { return write_ns_; }
  std::chrono::steady_clock::duration stop_time() const { return stop_time_; }

  // The emulator step whose frames a datagram's sample belongs to (the last one
  // written before its sample time), or -1.
  std::int64_t step_of(const Datagram& d) const {
    auto it = std::upper_bound(write_ns_.begin(), write_ns_.end(), d.sample_time_ns);
    return it == write_ns_.begin() ? -1 : (it - write_ns_.begin()) - 1;
  }

 private:
  TempDir dir_;
  sim::Scenario scenario_;
  boost::asio::io_context io_;
  client::Subscriber sub_;
  Config config_;
  std::vector<std::unique_ptr<io::EmuLink>> links_;
  std::vector<io::ImuFrameEncoderOptions> encoders_;
  std::shared_ptr<const io::SdNotifier> notifier_;
  std::unique_ptr<io::Daemon> daemon_;
  std::ostringstream log_;
  std::mutex mutex_;
  std::vector<Received> received_;
  std::vector<std::int64_t> write_ns_;
  std::chrono::steady_clock::duration stop_time_{};
};

}  // namespace ftimu::test
