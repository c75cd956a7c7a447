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

#include "ftimu/io/imu_emulator.hpp"
#include "ftimu/io/sim_scenario.hpp"

namespace {

constexpr const char* kUsage =
    "usage: ftimu-imu-emu (--sim | --log FILE [--log FILE...]) (--pty | --device PATH...)\n"
    "                     [--protocol mavlink|native] [--rate-factor F] [--baud N]\n"
    "                     [--link PATH...] [--mag-to-gauss K] [--loop]\n"
    "   source:\n"
    "  --sim             a simulated flight; with --scenario FILE, --profile P, --imus N,\n"
    "                    --rate HZ, --duration S, --seed N, --fault SPEC (as ftimu-sim)\n"
    "  --log FILE        an IMU log (CONVENTIONS.md), one per IMU, in IMU order\n"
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

double number(const std::string& opt, const std::string& v) {
  char* end = nullptr;
  const double d = std::strtod(v.c_str(), &end);
  if (v.empty() || end != v.c_str() + v.size())
    throw std::invalid_argument(opt + ": '" + v + "' is not a number");
  return d;
}

int run(int argc, char** argv) {
  bool use_sim = false, use_pty = false, loop = false;
  std::vector<std::string> logs, devices, symlinks;
  std::string scenario_file, profile;
  ftimu::ImuProtocol protocol = ftimu::ImuProtocol::kMavlink;
  double factor = 1.0, mag_to_gauss = 0.01;
  int baud = 921600, imus = -1;
  double rate = -1, duration = -1;
  long long seed = -1;
  std::vector<ftimu::sim::FaultSpec> faults;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument(a + " needs a value");
      return argv[++i];
    };
    if (a == "--help" || a == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (a == "--sim")
      use_sim = true;
    else if (a == "--log")
      logs.push_back(value());
    else if (a == "--pty")
      use_pty = true;
    else if (a == "--link")
      symlinks.push_back(value());
    else if (a == "--device")
      devices.push_back(value());
    else if (a == "--loop")
      loop = true;
    else if (a == "--protocol") {
      const std::string p = value();
      if (p == "mavlink")
        protocol = ftimu::ImuProtocol::kMavlink;
      else if (p == "native")
        protocol = ftimu::ImuProtocol::kNative;
      else
        throw std::invalid_argument("--protocol must be mavlink or native");
    } else if (a == "--rate-factor") {
      factor = number(a, value());
      if (!(factor > 0 && factor <= 1000))
        throw std::invalid_argument("--rate-factor must be in (0, 1000]");
    } else if (a == "--mag-to-gauss")
      mag_to_gauss = number(a, value());
    else if (a == "--baud")
      baud = static_cast<int>(number(a, value()));
    else if (a == "--scenario")
      scenario_file = value();
    else if (a == "--profile")
      profile = value();
    else if (a == "--imus")
      imus = static_cast<int>(number(a, value()));
    else if (a == "--rate")
      rate = number(a, value());
    else if (a == "--duration")
      duration = number(a, value());
    else if (a == "--seed")
      seed = static_cast<long long>(number(a, value()));
    else if (a == "--fault")
      faults.push_back(ftimu::sim::parse_fault(value()));
    else
      throw std::invalid_argument("unknown option '" + a + "'");
  }
  if (use_sim == !logs.empty()) throw std::invalid_argument("give either --sim or --log FILE...");
  if (use_pty == !devices.empty())
    throw std::invalid_argument("give either --pty or --device PATH...");

  std::unique_ptr<ftimu::io::SampleSource> source;
  if (use_sim) {
    ftimu::sim::Scenario s;
    if (!scenario_file.empty()) s = ftimu::io::load_sim_scenario(scenario_file);
    if (!profile.empty()) {
      const auto kind = ftimu::sim::profile_kind_from_string(profile);
      if (!kind) throw std::invalid_argument("--profile: unknown profile '" + profile + "'");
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
  try {
    return run(argc, argv);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "ftimu-imu-emu: %s\n%s", e.what(), kUsage);
    return 64;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ftimu-imu-emu: %s\n", e.what());
    return 1;
  }
}
