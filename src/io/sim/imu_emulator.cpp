#include "ftimu/io/sim/imu_emulator.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <stdexcept>
#include <system_error>

#include "ftimu/io/common/clock.hpp"
#include "ftimu/io/formats/csv.hpp"

namespace ftimu::io {

std::unique_ptr<EmuLink> EmuLink::pty(const std::string& link) {
  std::unique_ptr<EmuLink> l(new EmuLink);
  l->pty_ = std::make_unique<PtyPair>(link);
  l->path_ = l->pty_->path();
  return l;
}

std::unique_ptr<EmuLink> EmuLink::device(const std::string& path, int baud) {
  std::unique_ptr<EmuLink> l(new EmuLink);
  l->port_ = std::make_unique<SerialPort>();
  if (auto e = l->port_->open(path, baud)) throw std::system_error(e, "open " + path);
  l->path_ = path;
  return l;
}

const std::string& EmuLink::path() const {
  return path_;
}

bool EmuLink::connected() const {
  return pty_ ? pty_->is_open() : port_->is_open();
}

std::size_t EmuLink::write(std::span<const std::uint8_t> bytes) {
  std::size_t n = 0;
  if (pty_ && pty_->is_open()) {
    const ssize_t w = ::write(pty_->master(), bytes.data(), bytes.size());
    n = w > 0 ? static_cast<std::size_t>(w) : 0;
  } else if (port_) {
    n = port_->write_some(bytes);
  }
  written_ += n;
  dropped_ += bytes.size() - n;
  return n;
}

void EmuLink::unplug() {
  if (pty_) pty_->close();
}

void EmuLink::replug() {
  if (!pty_) return;
  pty_->reopen();
  path_ = pty_->path();
}

namespace {

class FlightSource final : public SampleSource {
 public:
  FlightSource(const sim::Scenario& s, bool loop) : flight_(s), loop_(loop) {}
  bool next(SourceStep& out) override {
    if (!flight_.next(step_)) {
      if (!loop_) return false;
      // Time goes on across the restart, one sample period after the last one.
      offset_ns_ += flight_.time_ns(flight_.sample_count());
      flight_.reset();
      if (!flight_.next(step_)) return false;
    }
    out.t_ns = step_.truth.t_ns + offset_ns_;
    for (std::size_t i = 0; i < kMaxImus; ++i) {
      out.imu[i] = step_.imu[i];
      if (out.imu[i]) out.imu[i]->t_ns += offset_ns_;
    }
    return true;
  }
  int imu_count() const override { return flight_.imu_count(); }

 private:
  sim::Flight flight_;
  sim::FlightStep step_;
  bool loop_;
  std::int64_t offset_ns_ = 0;
};

class LogSource final : public SampleSource {
 public:
  explicit LogSource(const std::vector<std::string>& paths) {
    if (paths.empty() || paths.size() > kMaxImus) throw std::invalid_argument("need 1 to 3 logs");
    for (const std::string& p : paths) logs_.push_back(read_imu_log(p));
    // Half the smallest sample interval of the first log pairs rows of one instant.
    std::int64_t dt = 1'000'000'000;
    const auto& first = logs_.front();
    for (std::size_t i = 1; i < first.size(); ++i)
      dt = std::min(dt, first[i].t_ns - first[i - 1].t_ns);
    tolerance_ns_ = std::max<std::int64_t>(dt / 2, 1);
    pos_.assign(logs_.size(), 0);
  }
  bool next(SourceStep& out) override {
    std::int64_t t = INT64_MAX;
    for (std::size_t i = 0; i < logs_.size(); ++i)
      if (pos_[i] < logs_[i].size()) t = std::min(t, logs_[i][pos_[i]].t_ns);
    if (t == INT64_MAX) return false;
    out.t_ns = t;
    for (std::size_t i = 0; i < kMaxImus; ++i) {
      out.imu[i].reset();
      if (i < logs_.size() && pos_[i] < logs_[i].size() &&
          logs_[i][pos_[i]].t_ns - t < tolerance_ns_)
        out.imu[i] = logs_[i][pos_[i]++];
    }
    return true;
  }
  int imu_count() const override { return static_cast<int>(logs_.size()); }

 private:
  std::vector<std::vector<ImuSample>> logs_;
  std::vector<std::size_t> pos_;
  std::int64_t tolerance_ns_ = 1;
};

}  // namespace

std::unique_ptr<SampleSource> make_flight_source(const sim::Scenario& scenario, bool loop) {
  return std::make_unique<FlightSource>(scenario, loop);
}

std::unique_ptr<SampleSource> make_log_source(const std::vector<std::string>& paths) {
  return std::make_unique<LogSource>(paths);
}

ImuEmulator::ImuEmulator(SampleSource& source, std::vector<EmuLink*> links,
                         std::vector<ImuFrameEncoderOptions> encoders, double rate_factor)
    : source_(source), links_(std::move(links)), factor_(rate_factor) {
  if (links_.size() != encoders.size() || links_.empty() || links_.size() > kMaxImus)
    throw std::invalid_argument("one link and one encoder per IMU (1 to 3)");
  if (!(rate_factor > 0.0 && std::isfinite(rate_factor)))
    throw std::invalid_argument("rate factor must be > 0");
  for (const auto& e : encoders) encoders_.emplace_back(e);
}

EmulatorStats ImuEmulator::run(const std::atomic<bool>& stop, std::int64_t max_steps,
                               const Before& before, const After& after) {
  EmulatorStats stats;
  auto step = std::make_unique<EmuStep>();  // ~3 KiB: not on the stack
  SourceStep src;
  std::int64_t start_host = 0, start_src = 0;
  while (!stop.load(std::memory_order_relaxed) && (max_steps < 0 || stats.steps < max_steps) &&
         source_.next(src)) {
    if (stats.steps == 0) {
      start_host = monotonic_ns();
      start_src = src.t_ns;
    }
    step->k = stats.steps;
    step->t_ns = src.t_ns;
    for (std::size_t i = 0; i < links_.size(); ++i) {
      step->len[i] = 0;
      step->has_frame[i] = src.imu[i].has_value();
      if (!src.imu[i]) continue;
      // The board's clock runs at playback speed (the daemon trusts its spacing).
      const auto device_us =
          static_cast<std::uint64_t>(static_cast<double>(src.imu[i]->t_ns) / factor_ / 1000.0);
      step->len[i] = encoders_[i].encode(
          *src.imu[i], device_us,
          std::span<std::uint8_t, kMaxImuWireFrame>(step->bytes[i].data(), kMaxImuWireFrame));
    }
    if (before) before(*step);
    const std::int64_t due =
        start_host + std::llround(static_cast<double>(src.t_ns - start_src) / factor_);
    sleep_until_ns(due);
    for (std::size_t i = 0; i < links_.size(); ++i) {
      if (step->len[i] == 0) continue;
      const std::size_t n = links_[i]->write({step->bytes[i].data(), step->len[i]});
      if (n == step->len[i] && step->has_frame[i]) ++stats.frames[i];
    }
    const std::int64_t written = monotonic_ns();
    stats.max_lateness_ns = std::max(stats.max_lateness_ns, written - due);
    if (after) after(*step, written);
    ++stats.steps;
  }
  return stats;
}

}  // namespace ftimu::io
