// The whole ftimu configuration: one struct per section of config/ftimu.yaml.
// Pure core code: defaults live in the section structs, range checks in their
// validate(); the YAML layer (io/config_loader) only maps text onto these.
//
// Adding a section `foo:`: declare `struct FooConfig` with defaults and
// `validate(const FooConfig&, prefix)` in core, add `FooConfig foo;` here, call its
// validate in validate(const Config&), bind it in io/config_loader.cpp, and
// document every key in config/ftimu.yaml.
#pragma once

#include <string>
#include <vector>

#include "ftimu/core/daemon_config.hpp"
#include "ftimu/core/fdir_config.hpp"
#include "ftimu/core/filter_config.hpp"

namespace ftimu {

struct Config {
  FilterConfig filter;    // section `filter:`
  PairingConfig pairing;  // section `pairing:`
  FdirConfig fdir;        // section `fdir:`
  DaemonConfig daemon;    // section `daemon:` (ftimud only; config/ftimud.yaml)
};

// Every range and cross-field problem of every section; key paths are rooted at
// the top of the file (e.g. "filter.unscented.alpha").
// `devices`: see DaemonConfig's validate().
std::vector<ConfigIssue> validate(const Config& config,
                                  DeviceRequirement devices = DeviceRequirement::kOptional);

}  // namespace ftimu
