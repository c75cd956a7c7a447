// ftimud: the real-time daemon. Reads 2 or 3 IMUs over serial/USB (or, with
// --simulate, virtual IMUs played from the simulator into pseudo-terminals),
// runs one UKF per IMU, the fault monitor and voter, and publishes the voted
// attitude over UDP (docs/PROTOCOL.md).
//
// Signals: SIGHUP reloads the configuration file (the live part is swapped in,
// the rest named in the log; on any error the running settings stay);
// SIGINT/SIGTERM stop cleanly. Under systemd (Type=notify) it reports
// READY=1, STATUS=, RELOADING=1 and STOPPING=1, and feeds the watchdog.
#include <signal.h>

#include <cstdio>
#include <exception>
#include <memory>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>

#include "ftimu/io/common/cli.hpp"
#include "ftimu/io/common/logging.hpp"
#include "ftimu/io/daemon/daemon.hpp"
#include "ftimu/io/daemon/sd_notify.hpp"
#include "ftimu/io/formats/config_loader.hpp"
#include "ftimu/io/sim/sim_imus.hpp"
#include "ftimu/io/sim/sim_scenario.hpp"
#include "ftimu/sim/fault.hpp"

namespace {

constexpr const char* kUsage =
    "usage: ftimud --config FILE [--simulate [--fault SPEC]...] [--check-config]\n"
    "  --config FILE   YAML configuration (config/ftimud.yaml documents the daemon: section)\n"
    "  --simulate      no hardware: simulated IMUs (the mode's count) played in real time\n"
    "                  into private pseudo-terminals; daemon.devices may be left out\n"
    "  --fault SPEC    with --simulate: a scheduled fault, as ftimu-sim's --fault, e.g.\n"
    "                  \"imu=2,sensor=gyro,axis=x,type=bias,t=10,value=1.74\" (t: s after start)\n"
    "  --check-config  validate the configuration and exit (0 ok, 78 invalid)\n"
    "signals: SIGHUP reloads FILE, SIGINT/SIGTERM stop\n";

// SIGHUP: read and validate the file again (on this, the main thread: the
// real-time threads only ever see a finished, valid set), then hand the live
// part to the daemon. Any error keeps the running configuration.
void reload(const std::string& path, ftimu::io::Daemon& daemon, const ftimu::io::SdNotifier& sd,
            bool simulate) {
  sd.reloading();
  spdlog::info("SIGHUP: reloading {}", path);
  try {
    // Judged as at start-up and as --check-config judges it: without --simulate an
    // empty or partial file (no devices) is refused, not applied as "all defaults".
    ftimu::Config next = ftimu::io::load_config(
        path, simulate ? ftimu::DeviceRequirement::kOptional : ftimu::DeviceRequirement::kRequired);
    // --simulate supplies the devices: the file's (usually none) are not a change.
    if (simulate) next.daemon.devices = daemon.config().daemon.devices;
    const ftimu::io::ReloadReport r = daemon.reload(next);
    if (r.changed.empty()) {
      spdlog::info("reload {}: no live setting changed", r.generation);
    } else {
      std::string keys;
      for (const std::string& k : r.changed) keys += (keys.empty() ? "" : ", ") + k;
      spdlog::info("reload {}: applied {}", r.generation, keys);
    }
    for (const std::string& k : r.needs_restart)
      spdlog::warn("reload {}: {} changed but cannot change while running: restart to apply",
                   r.generation, k);
    for (const std::string& t : r.pending)
      spdlog::error("reload {}: the {} has not applied it yet", r.generation, t);
  } catch (const ftimu::io::ConfigError& e) {
    for (const auto& d : e.diagnostics())
      spdlog::error("reload refused, running configuration kept: {}", d.to_string());
  } catch (const std::exception& e) {
    spdlog::error("reload refused, running configuration kept: {}", e.what());
  }
  if (daemon.ready()) sd.ready();
}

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

  ftimu::Config config =
      ftimu::io::load_config(config_path, simulate ? ftimu::DeviceRequirement::kOptional
                                                   : ftimu::DeviceRequirement::kRequired);
  if (check) {
    std::printf("%s: ok\n", config_path.c_str());
    return 0;
  }

  ftimu::io::configure_logging(config.daemon.log_level);

  // Signals go to the main thread only: block them before any thread starts
  // (threads inherit the mask), then wait for them synchronously.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGHUP);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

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

  auto sd = std::make_shared<ftimu::io::SdNotifier>(ftimu::io::SdNotifier::from_environment());
  if (sd->enabled())
    spdlog::info("systemd notifications on{}",
                 sd->watchdog_ns() > 0
                     ? ", watchdog " + std::to_string(sd->watchdog_ns() / 1'000'000) + " ms"
                     : std::string());
  ftimu::io::Daemon daemon(config, spdlog::default_logger(), sd);
  daemon.start();
  if (sim) sim->start();
  for (;;) {
    int sig = 0;
    if (sigwait(&signals, &sig) != 0) continue;
    if (sig == SIGHUP) {
      reload(config_path, daemon, *sd, simulate);
      continue;
    }
    spdlog::info("signal {}: stopping", sig == SIGINT ? "SIGINT" : "SIGTERM");
    break;
  }
  if (sim) sim->stop();
  daemon.stop();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return ftimu::cli::run_tool("ftimud", kUsage, argc, argv, run);
}
