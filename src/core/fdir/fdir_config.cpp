// Validation of PairingConfig and FdirConfig: the ranges are in the rows of
// fdir_config.hpp and fdir_sensor_config.hpp, the rules between keys here.
#include "ftimu/core/fdir/fdir_config.hpp"

#include "ftimu/core/config/setting_checks.hpp"

namespace ftimu {
namespace {

using R = SettingRule::Relation;

// The hysteresis of every automaton (eqs. 24-35): a clear bound above the alert
// bound, or a "looks healthy" bound above the fault bound, would let one reading
// both raise and clear the state.
const SettingRule kFdirRules[] = {
    {"accel.clear_threshold", R::kNotAbove, "accel.alert_threshold", "delta_A2 <= delta_A1"},
    {"accel.recover_threshold", R::kNotAbove, "accel.fault_threshold", "delta_A4 <= delta_A3"},
    {"gyro.clear_threshold", R::kNotAbove, "gyro.alert_threshold", "delta_G2 <= delta_G1"},
    {"gyro.recover_threshold", R::kNotAbove, "gyro.fault_threshold", "delta_G4 <= delta_G3"},
    {"mag.clear_threshold", R::kNotAbove, "mag.alert_threshold", "delta_M2 <= delta_M1"},
    {"mag.recover_threshold", R::kNotAbove, "mag.fault_threshold", "delta_M4 <= delta_M3"},
    {"mag.norm_recover_threshold", R::kNotAbove, "mag.norm_fault_threshold",
     "re-admission (eq. 31) inside the fault bound (eq. 30)"},
};

}  // namespace

std::span<const SettingRule> fdir_rules() {
  return kFdirRules;
}

std::vector<ConfigIssue> validate(const PairingConfig& p, const std::string& prefix) {
  return check_settings(p, prefix);
}

std::vector<ConfigIssue> validate(const FdirConfig& f, const std::string& prefix) {
  return check_settings(f, prefix, fdir_rules());
}

}  // namespace ftimu
