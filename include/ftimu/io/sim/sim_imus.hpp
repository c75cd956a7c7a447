// ftimud --simulate: virtual IMUs with no hardware. A simulated flight
// (looped, so it lasts as long as the daemon) is played in real time as wire
// frames into private pseudo-terminals, and the daemon reads those exactly as
// it reads serial devices: the whole path from bytes to datagram is the real one.
#pragma once

#include <atomic>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "ftimu/core/config/daemon_config.hpp"
#include "ftimu/io/sim/imu_emulator.hpp"

namespace ftimu::io {

class SimulatedImus {
 public:
  // `imus`: 1 to 3; the scenario's imus are set to it. Throws std::invalid_argument
  // (bad scenario) or std::system_error (no pseudo-terminals).
  SimulatedImus(sim::Scenario scenario, int imus, ImuProtocol protocol);
  ~SimulatedImus();
  const std::vector<std::string>& paths() const { return paths_; }
  void start();
  void stop();

 private:
  std::vector<std::unique_ptr<EmuLink>> links_;
  std::vector<std::string> paths_;
  std::unique_ptr<SampleSource> source_;
  std::unique_ptr<ImuEmulator> emulator_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace ftimu::io
