#include "ftimu/core/config/config.hpp"

#include "ftimu/core/config/setting_checks.hpp"

namespace ftimu {
namespace {

// "Link lost" has two knobs: the voter's stall fault (fdir.link.timeout) isolates a
// silent IMU, the daemon's daemon.link_timeout reports it not healthy (datagram,
// status, readiness) and the reader gives up on the device. The voter must decide
// first: with a longer fault timeout the datagram would call an IMU unhealthy that
// the voter still blends (its last frames, held).
const SettingRule kConfigRules[] = {
    {"fdir.link.timeout", SettingRule::Relation::kNotAbove, "daemon.link_timeout",
     "the voter isolates a stalled IMU no later than the daemon calls it not healthy"},
};

}  // namespace

std::span<const SettingRule> config_rules() {
  return kConfigRules;
}

std::vector<ConfigIssue> validate(const Config& config, DeviceRequirement devices) {
  std::vector<ConfigIssue> issues;
  // One append per section; the prefix is the section's key in the YAML file.
  auto append = [&issues](std::vector<ConfigIssue> more) {
    issues.insert(issues.end(), more.begin(), more.end());
  };
  append(validate(config.filter, "filter"));
  append(validate(config.pairing, "pairing"));
  append(validate(config.fdir, "fdir"));
  append(validate(config.daemon, "daemon", devices));
  check_rules(issues, "", setting_numbers(config), config_rules());
  return issues;
}

}  // namespace ftimu
