// Loads config/ftimu.yaml-style files into ftimu::Config. Every problem (syntax,
// unknown or duplicate key, wrong type, out of range) is collected and thrown as
// one ConfigError; nothing else escapes. A tool's `--check-config` is:
//
//   try { io::load_config(path); } catch (const io::ConfigError& e) {
//     std::cerr << e.what() << '\n';
//     return io::ConfigError::exit_code;
//   }
#pragma once

#include <string>

#include "ftimu/core/config.hpp"
#include "ftimu/io/yaml_config.hpp"

namespace ftimu::io {

// `devices`: kRequired for ftimud without --simulate (no devices is then one more error).
Config load_config(const std::string& path,
                   DeviceRequirement devices = DeviceRequirement::kOptional);
// `name` stands in for the file name in diagnostics.
Config load_config_text(const std::string& text, const std::string& name,
                        DeviceRequirement devices = DeviceRequirement::kOptional);
Config load_config(const YamlDocument& doc,
                   DeviceRequirement devices = DeviceRequirement::kOptional);

// The bindings, one per section struct: the keys of a section are the field names.
// Exposed so that a tool can bind a section on its own, and tests can inspect
// Binder::absent_keys().
void bind(MapBinder& section, UnscentedConfig& config);
void bind(MapBinder& section, FilterConfig& config);
void bind(MapBinder& section, PairingConfig& config);
void bind(MapBinder& section, SensorFdirConfig& config);
void bind(MapBinder& section, MagFdirConfig& config);
void bind(MapBinder& section, FdirConfig& config);
void bind(MapBinder& section, DaemonDeviceConfig& config);
void bind(MapBinder& section, DaemonEndpointConfig& config);
void bind(MapBinder& section, DaemonThreadConfig& config);
void bind(MapBinder& section, DaemonThreadsConfig& config);
void bind(MapBinder& section, MavlinkOutputConfig& config);
void bind(MapBinder& section, DaemonConfig& config);
void bind(MapBinder& root, Config& config);

}  // namespace ftimu::io
