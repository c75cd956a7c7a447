// The shipped configuration files and docs/CONFIG.md, generated from the rows of
// the config structs (core/setting.hpp), so that the file a user edits, the
// reference they read and the code that checks them cannot drift apart.
// `ftimu-config --write DIR` writes them; a test compares the committed files.
#pragma once

#include <string>
#include <vector>

namespace ftimu {
struct Config;
}

namespace ftimu::io {

struct GeneratedFile {
  std::string path;  // relative to the source tree: "config/ftimu.yaml"
  std::string text;
};

// config/ftimu.yaml (every section at its defaults), config/ftimud.yaml (the daemon
// section of a real two-IMU installation) and docs/CONFIG.md.
std::vector<GeneratedFile> generated_config_files();

// The SCHED_FIFO priority config/ftimud.yaml gives the readers and the voter (the
// built-in default is 0, normal scheduling): the priority docs/BENCHMARKS.md §5
// measured under load.
inline constexpr int kFlightPriority = 50;

namespace detail {
// One file each; generated_config_files() assembles them.
std::string config_yaml(const ftimu::Config& values, bool daemon_only, const std::string& header);
std::string config_markdown();
// The rules of setting_checks.hpp that bound `key` (a full key path), as the
// reference writes them: "<= fdir.accel.alert_threshold".
std::vector<std::string> rule_notes(const std::string& key);
}  // namespace detail

// The command that regenerates them, for messages.
inline constexpr const char* kRegenerateConfigCommand =
    "build/release/ftimu-config --write .  (from the source tree)";

}  // namespace ftimu::io
