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

#include "ftimu/core/config/config.hpp"
#include "ftimu/io/formats/yaml_config.hpp"

namespace ftimu::io {

// `devices`: kRequired for ftimud without --simulate (no devices is then one more error).
Config load_config(const std::string& path,
                   DeviceRequirement devices = DeviceRequirement::kOptional);
// `name` stands in for the file name in diagnostics.
Config load_config_text(const std::string& text, const std::string& name,
                        DeviceRequirement devices = DeviceRequirement::kOptional);
Config load_config(const YamlDocument& doc,
                   DeviceRequirement devices = DeviceRequirement::kOptional);

// Binds every row of every section (core/setting.hpp) below `root`. Exposed so that
// tests can inspect Binder::absent_keys().
void bind(MapBinder& root, Config& config);

}  // namespace ftimu::io
