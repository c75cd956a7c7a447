// ftimud: the real-time daemon. Reads 2 or 3 IMUs over serial/USB (or, with
// --simulate, virtual IMUs played from the simulator into pseudo-terminals),
// runs one UKF per IMU, the fault monitor and voter, and publishes the voted
// attitude over UDP (docs/PROTOCOL.md). SIGINT/SIGTERM stop it cleanly.
#include <signal.h>

#include <cstdio>
#include <exception>
#include <memory>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>

#include "ftimu/io/cli.hpp"
#include "ftimu/io/config_loader.hpp"
#include "ftimu/io/daemon.hpp"
#include "ftimu/io/sim_imus.hpp"
#include "ftimu/io/sim_scenario.hpp"
#include "ftimu/sim/fault.hpp"

namespace {

constexpr const char* kUsage =
    "usage: ftimud --config FILE [--simulate [--fault SPEC]...] [--check-config]\n"
    "  --config FILE   YAML configuration (config/ftimud.yaml documents the daemon: section)\n"
    "  --simulate      no hardware: simulated IMUs (the mode's count) played in real time\n"
    "                  into private pseudo-terminals; daemon.devices may be left out\n"
    "  --fault SPEC    with --simulate: a scheduled fault, as ftimu-sim's --fault, e.g.\n"
    "                  \"imu=2,sensor=gyro,axis=x,type=bias,t=10,value=1.74\" (t: s after start)\n"
    "  --check-config  validate the configuration and exit (0 ok, 78 invalid)\n";

int run(ftimu::cli::Args& args) {
  std::string config_path;
  bool simulate = false, check = false;
  std::vector<ftimu::sim::FaultSpec> faults;
  while (args.next()) {
    if (args.is("--config"))
      config_path = args.value();
    else if (args.is("--simulate"))
      simulate = true;
    else if (args.is("--fault"))
      faults.push_back(ftimu::sim::parse_fault(args.value()));
    else if (args.is("--check-config"))
      check = true;
    else
      args.unknown();
  }
  if (config_path.empty()) throw ftimu::cli::UsageError("--config FILE is required");
  if (!faults.empty() && !simulate) throw ftimu::cli::UsageError("--fault needs --simulate");

  ftimu::Config config = ftimu::io::load_config(config_path);
  if (config.daemon.devices.empty() && !simulate) {
    throw ftimu::io::ConfigError({{config_path, 0, 0, "daemon.devices",
                                   "no IMU devices configured (only --simulate runs without)"}});
  }
  if (check) {
    std::printf("%s: ok\n", config_path.c_str());
    return 0;
  }

  spdlog::set_level(spdlog::level::from_str(config.daemon.log_level));
  spdlog::set_pattern("%Y-%m-%d %H:%M:%S.%e %^%l%$ %v");

  // Signals go to the main thread only: block them before any thread starts
  // (threads inherit the mask), then wait for them synchronously.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

  std::unique_ptr<ftimu::io::SimulatedImus> sim;
  if (simulate) {
    ftimu::sim::Scenario scenario;
    if (!config.daemon.simulate_scenario.empty())
      scenario = ftimu::io::load_sim_scenario(config.daemon.simulate_scenario);
    scenario.faults.insert(scenario.faults.end(), faults.begin(), faults.end());
    const int n = ftimu::imu_count(config.daemon.mode);
    const ftimu::ImuProtocol protocol = config.daemon.devices.empty()
                                            ? ftimu::ImuProtocol::kMavlink
                                            : config.daemon.devices.front().protocol;
    sim = std::make_unique<ftimu::io::SimulatedImus>(scenario, n, protocol);
    if (config.daemon.devices.empty()) config.daemon.devices.resize(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      auto& d = config.daemon.devices[static_cast<std::size_t>(i)];
      d.path = sim->paths()[static_cast<std::size_t>(i)];
      d.protocol = protocol;
      spdlog::info("simulated imu {} on {}", i + 1, d.path);
    }
  }

  ftimu::io::Daemon daemon(config);
  daemon.start();
  if (sim) sim->start();
  int sig = 0;
  while (sigwait(&stop_signals, &sig) != 0) {
  }
  spdlog::info("signal {}: stopping", sig == SIGINT ? "SIGINT" : "SIGTERM");
  if (sim) sim->stop();
  daemon.stop();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return ftimu::cli::run_tool("ftimud", kUsage, argc, argv, run);
}
