// Validation of FilterConfig: the ranges are in the rows of filter_config.hpp, the
// rules between its keys here.
#include "ftimu/core/estimation/filter_config.hpp"

#include "ftimu/core/config/setting_checks.hpp"

namespace ftimu {

// Rejecting at or below the point where the variance merely doubles would skip the
// de-weighting band entirely: every mildly disturbed sample would be thrown away.
namespace {
const SettingRule kFilterRules[] = {
    {"mag_reject_norm", SettingRule::Relation::kAbove, "mag_norm_tolerance",
     "a de-weighting band before rejection"},
    {"mag_reject_dip", SettingRule::Relation::kAbove, "mag_dip_tolerance",
     "a de-weighting band before rejection"},
};

}  // namespace

std::span<const SettingRule> filter_rules() {
  return kFilterRules;
}

std::vector<ConfigIssue> validate(const FilterConfig& c, const std::string& prefix) {
  return check_settings(c, prefix, filter_rules());
}

}  // namespace ftimu
