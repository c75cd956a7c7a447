// ftimu-imu-emu: streams a simulated flight or IMU log files as MAVLink
// (HIGHRES_IMU) or native frames onto serial devices or pseudo-terminals, in
// real time or at a rate factor: for tests, and for bench-testing an
// integration without the IMU boards.
#include <csignal>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "ftimu/io/common/cli.hpp"
#include "ftimu/io/sim/imu_emulator.hpp"
#include "ftimu/io/sim/sim_scenario.hpp"

namespace {

constexpr const char* kUsage =
    "usage: ftimu-imu-emu (--sim | --log FILE [--log FILE...]) (--pty | --device PATH...)\n"
    "                     [--protocol mavlink|native] [--rate-factor F] [--baud N]\n"
    "                     [--link PATH...] [--mag-to-gauss K] [--loop]\n"
    "   source:\n"
    "  --sim             a simulated flight; with --scenario FILE, --profile P, --imus N,\n"
    "                    --rate HZ, --duration S, --seed N, --fault SPEC (as ftimu-sim)\n"
    "  --log FILE        an IMU log (docs/CONVENTIONS.md), one per IMU, in IMU order\n"
    "   destination (one per IMU):\n"
    "  --pty             create a pseudo-terminal pair per IMU; prints 'imuN PATH' per line\n"
    "  --link PATH       with --pty: also make PATH a symlink to IMU N's terminal\n"
    "  --device PATH     write to an existing serial device (raw, --baud bit/s)\n"
    "   options:\n"
    "  --protocol P      mavlink (HIGHRES_IMU, MAVLink 2; default) or native\n"
    "  --rate-factor F   play F times faster than real time (default 1)\n"
    "  --mag-to-gauss K  magnetometer unit of the source to gauss (default 0.01: uT)\n"
    "  --loop            start again at the end (simulated flight only)\n"
    "Stops at the end of the source, or on SIGINT/SIGTERM.\n";

std::atomic<bool> g_stop{false};
void on_signal(int) {
  g_stop = true;
}

int run(ftimu::cli::Args& args) {
  bool use_sim = false, use_pty = false, loop = false;
  std::vector<std::string> logs, devices, symlinks;
  std::string scenario_file, profile;
  ftimu::ImuProtocol protocol = ftimu::ImuProtocol::kMavlink;
  double factor = 1.0, mag_to_gauss = 0.01;
  int baud = 921600, imus = -1;
  double rate = -1, duration = -1;
  long long seed = -1;
  std::vector<ftimu::sim::FaultSpec> faults;
  while (args.next()) {
    if (args.is("--sim"))
      use_sim = true;
    else if (args.is("--log"))
      logs.push_back(args.value());
    else if (args.is("--pty"))
      use_pty = true;
    else if (args.is("--link"))
      symlinks.push_back(args.value());
    else if (args.is("--device"))
      devices.push_back(args.value());
    else if (args.is("--loop"))
      loop = true;
    else if (args.is("--protocol")) {
      const std::string p = args.value();
      if (p == "mavlink")
        protocol = ftimu::ImuProtocol::kMavlink;
      else if (p == "native")
        protocol = ftimu::ImuProtocol::kNative;
      else
        throw ftimu::cli::UsageError("--protocol must be mavlink or native");
    } else if (args.is("--rate-factor"))
      factor = args.number(1e-3, 1000.0);
    else if (args.is("--mag-to-gauss"))
      mag_to_gauss = args.number(-1e9, 1e9);
    else if (args.is("--baud"))
      baud = static_cast<int>(args.integer(50, 100000000));
    else if (args.is("--scenario"))
      scenario_file = args.value();
    else if (args.is("--profile"))
      profile = args.value();
    else if (args.is("--imus"))
      imus = static_cast<int>(args.integer(1, 3));
    else if (args.is("--rate"))
      rate = args.number(1.0, 100000.0);
    else if (args.is("--duration"))
      duration = args.number(1e-3, 1e9);
    else if (args.is("--seed"))
      seed = args.integer(0, (1LL << 53));
    else if (args.is("--fault"))
      faults.push_back(ftimu::sim::parse_fault(args.value()));
    else
      args.unknown();
  }
  if (use_sim == !logs.empty()) throw ftimu::cli::UsageError("give either --sim or --log FILE...");
  if (use_pty == !devices.empty())
    throw ftimu::cli::UsageError("give either --pty or --device PATH...");

  std::unique_ptr<ftimu::io::SampleSource> source;
  if (use_sim) {
    ftimu::sim::Scenario s;
    if (!scenario_file.empty()) s = ftimu::io::load_sim_scenario(scenario_file);
    if (!profile.empty()) {
      const auto kind = ftimu::sim::profile_kind_from_string(profile);
      if (!kind) throw ftimu::cli::UsageError("--profile: unknown profile '" + profile + "'");
      s.profile = ftimu::sim::ProfileSpec{};
      s.profile.kind = *kind;
    }
    if (imus > 0) s.imus = imus;
    if (rate > 0) s.rate = rate;
    if (duration > 0) s.duration = duration;
    if (seed >= 0) s.seed = static_cast<std::uint64_t>(seed);
    s.faults.insert(s.faults.end(), faults.begin(), faults.end());
    source = ftimu::io::make_flight_source(s, loop);
  } else {
    source = ftimu::io::make_log_source(logs);
  }
  const int n = source->imu_count();
  if (!devices.empty() && static_cast<int>(devices.size()) != n)
    throw std::invalid_argument("need one --device per IMU (" + std::to_string(n) + ")");
  if (symlinks.size() > static_cast<std::size_t>(n))
    throw std::invalid_argument("more --link than IMUs");

  std::vector<std::unique_ptr<ftimu::io::EmuLink>> links;
  std::vector<ftimu::io::EmuLink*> raw;
  std::vector<ftimu::io::ImuFrameEncoderOptions> enc;
  for (int i = 0; i < n; ++i) {
    const auto u = static_cast<std::size_t>(i);
    links.push_back(use_pty
                        ? ftimu::io::EmuLink::pty(u < symlinks.size() ? symlinks[u] : std::string{})
                        : ftimu::io::EmuLink::device(devices[u], baud));
    raw.push_back(links.back().get());
    ftimu::io::ImuFrameEncoderOptions o;
    o.protocol = protocol;
    o.sysid = 1;
    o.compid = static_cast<std::uint8_t>(1 + i);
    o.imu_id = static_cast<std::uint8_t>(i);
    o.mag_to_gauss = mag_to_gauss;
    enc.push_back(o);
    std::printf("imu%d %s\n", i + 1, links.back()->path().c_str());
  }
  std::fflush(stdout);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  ftimu::io::ImuEmulator emu(*source, raw, enc, factor);
  const ftimu::io::EmulatorStats st = emu.run(g_stop);
  std::fprintf(stderr, "ftimu-imu-emu: %lld steps, worst lateness %.3f ms",
               static_cast<long long>(st.steps), static_cast<double>(st.max_lateness_ns) * 1e-6);
  for (int i = 0; i < n; ++i)
    std::fprintf(
        stderr, ", imu%d %llu frames (%llu bytes dropped)", i + 1,
        static_cast<unsigned long long>(st.frames[static_cast<std::size_t>(i)]),
        static_cast<unsigned long long>(links[static_cast<std::size_t>(i)]->bytes_dropped()));
  std::fprintf(stderr, "\n");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return ftimu::cli::run_tool("ftimu-imu-emu", kUsage, argc, argv, run);
}
