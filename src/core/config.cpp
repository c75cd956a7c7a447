#include "ftimu/core/config.hpp"

namespace ftimu {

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
  return issues;
}

}  // namespace ftimu
