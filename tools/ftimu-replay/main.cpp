// ftimu-replay: the offline pipeline (CONVENTIONS.md). Same core as the daemon.
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "ftimu/io/config_loader.hpp"
#include "ftimu/io/csv.hpp"
#include "ftimu/io/replay.hpp"

namespace {

constexpr const char* kUsage =
    "usage: ftimu-replay --config FILE --imu FILE [--imu FILE [--imu FILE]] --out FILE\n"
    "                    [--events FILE] [--mode single|duplex|triplex|triplex-ukf]\n"
    "       ftimu-replay --check-config FILE\n";

int usage_error(const std::string& message) {
  std::fprintf(stderr, "ftimu-replay: %s\n%s", message.c_str(), kUsage);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  ftimu::io::ReplayOptions options;
  std::string config_path, mode_text;
  bool check_only = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-h" || a == "--help") {
      std::fputs(kUsage, stdout);
      return 0;
    }
    if (i + 1 >= argc) return usage_error(a + " needs a value");
    const std::string v = argv[++i];
    if (a == "--config") config_path = v;
    else if (a == "--check-config") config_path = v, check_only = true;
    else if (a == "--imu") options.imu_paths.push_back(v);
    else if (a == "--out") options.out_path = v;
    else if (a == "--events") options.events_path = v;
    else if (a == "--mode") mode_text = v;
    else return usage_error("unknown option " + a);
  }
  if (config_path.empty()) return usage_error("--config is required");
  try {
    options.config = ftimu::io::load_config(config_path);
  } catch (const ftimu::io::ConfigError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return ftimu::io::ConfigError::exit_code;
  }
  if (check_only) {
    std::printf("%s: ok\n", config_path.c_str());
    return 0;
  }
  if (options.imu_paths.empty()) return usage_error("at least one --imu is required");
  if (options.out_path.empty()) return usage_error("--out is required");
  try {
    options.mode = mode_text.empty() ? ftimu::io::default_replay_mode(options.imu_paths.size())
                                     : ftimu::io::parse_replay_mode(mode_text);
    ftimu::io::run_replay(options);
  } catch (const ftimu::io::InputError& e) {
    std::fprintf(stderr, "ftimu-replay: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    return usage_error(e.what());
  }
  return 0;
}
