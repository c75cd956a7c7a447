// Plays IMU samples (a simulated flight or IMU log files) as wire frames onto
// serial devices or pseudo-terminals, paced in real time (or at a rate
// factor). The library of tools/ftimu-imu-emu, of ftimud --simulate, of the
// end-to-end tests and of the latency benchmark.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ftimu/core/fdir/fdir_types.hpp"
#include "ftimu/io/daemon/serial_port.hpp"
#include "ftimu/io/sim/imu_frame_encoder.hpp"
#include "ftimu/io/sim/pty.hpp"
#include "ftimu/sim/flight.hpp"
#include "ftimu/sim/scenario.hpp"

namespace ftimu::io {

// Where the frames of one emulated IMU go: a pseudo-terminal pair this process
// owns, or an existing serial device. Writes never block: what the device
// cannot take now is dropped and counted (a lossy wire, not a stalled clock).
class EmuLink {
 public:
  // Throws std::system_error.
  static std::unique_ptr<EmuLink> pty(const std::string& link = {});
  static std::unique_ptr<EmuLink> device(const std::string& path, int baud);

  const std::string& path() const;  // what the daemon opens
  std::size_t write(std::span<const std::uint8_t> bytes);
  // Pseudo-terminal only: "unplug" closes the master; "replug" makes a new pair
  // behind the same link. Call them from the thread that writes.
  void unplug();
  void replug();
  bool connected() const;

  std::uint64_t bytes_written() const { return written_; }
  std::uint64_t bytes_dropped() const { return dropped_; }

 private:
  EmuLink() = default;
  std::unique_ptr<PtyPair> pty_;
  std::unique_ptr<SerialPort> port_;
  std::string path_;
  std::uint64_t written_ = 0;
  std::uint64_t dropped_ = 0;
};

// One instant of the source: a sample per IMU (empty: that IMU sends nothing).
struct SourceStep {
  std::int64_t t_ns = 0;  // source time
  std::array<std::optional<ImuSample>, kMaxImus> imu;
};

class SampleSource {
 public:
  virtual ~SampleSource() = default;
  virtual bool next(SourceStep& out) = 0;
  virtual int imu_count() const = 0;
};

// A simulated flight; `loop`: start again when it ends (time keeps going).
std::unique_ptr<SampleSource> make_flight_source(const sim::Scenario& scenario, bool loop);
// IMU logs of docs/CONVENTIONS.md, one per IMU, rows merged by time (within half a
// sample period). Throws InputError.
std::unique_ptr<SampleSource> make_log_source(const std::vector<std::string>& paths);

// What one step writes; the `before` hook of run() may change it (tests insert
// garbage or corrupt a frame there).
struct EmuStep {
  std::int64_t k = 0;     // step index
  std::int64_t t_ns = 0;  // source time
  static constexpr std::size_t kCapacity = kMaxImuWireFrame + 1024;
  std::array<std::array<std::uint8_t, kCapacity>, kMaxImus> bytes{};
  std::array<std::size_t, kMaxImus> len{};
  std::array<bool, kMaxImus> has_frame{};  // a sample was encoded (before any hook)
};

struct EmulatorStats {
  std::int64_t steps = 0;
  std::array<std::uint64_t, kMaxImus> frames{};  // frames written whole
  std::int64_t max_lateness_ns = 0;              // worst write time behind schedule
};

class ImuEmulator {
 public:
  using Before = std::function<void(EmuStep&)>;
  // `written_ns`: CLOCK_MONOTONIC just after the last byte of the step was written.
  using After = std::function<void(const EmuStep&, std::int64_t written_ns)>;

  // `links[i]` and `encoders[i]` for IMU i; both must outlive the emulator.
  ImuEmulator(SampleSource& source, std::vector<EmuLink*> links,
              std::vector<ImuFrameEncoderOptions> encoders, double rate_factor = 1.0);

  // Plays until the source ends, `max_steps` (< 0: no limit) or `stop`.
  EmulatorStats run(const std::atomic<bool>& stop, std::int64_t max_steps = -1,
                    const Before& before = {}, const After& after = {});

 private:
  SampleSource& source_;
  std::vector<EmuLink*> links_;
  std::vector<ImuFrameEncoder> encoders_;
  double factor_;
};

}  // namespace ftimu::io
