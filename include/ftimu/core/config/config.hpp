// The whole ftimu configuration: one struct per section of config/ftimu.yaml, each
// declared row by row (setting.hpp), so that validation, YAML binding, the reload
// diff, the shipped config files and docs/CONFIG.md all come from the same rows.
//
// Adding a tunable: one row in its section's list (e.g. FTIMU_LINK_FDIR_SETTINGS in
// fdir_config.hpp), then regenerate the shipped files (`ftimu-config --write .`,
// docs/CONFIG.md) and use the field. Adding a section: a struct with its list and
// FTIMU_SETTINGS, one row here, its rules beside it.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "ftimu/core/config/daemon_config.hpp"
#include "ftimu/core/estimation/filter_config.hpp"
#include "ftimu/core/fdir/fdir_config.hpp"

namespace ftimu {

// clang-format off
#define FTIMU_CONFIG_SETTINGS(X)                                                                   \
  X(FilterConfig, filter, "", kAnyValue, kLive,                                                    \
    "Per-IMU attitude UKF (struct FilterConfig, filter_config.hpp).")                              \
  X(PairingConfig, pairing, "", kAnyValue, kLive,                                                  \
    "Time pairing of the IMUs' frames (struct PairingConfig): frames closer than the "             \
    "tolerance form one set; a set waits at most max_wait for a late IMU. Both in sample "         \
    "periods, so they hold at any IMU rate: the period is daemon.sample_rate in ftimud, and "      \
    "the median time step of the first log in ftimu-replay.")                                      \
  X(FdirConfig, fdir, "", kAnyValue, kLive,                                                        \
    "Fault detection, isolation and voting (struct FdirConfig; paper section IV, eqs. "            \
    "24-35; docs/FDIR.md). Windows k of the paper are in seconds: \"for all h in [k - k_Z, "       \
    "k]\" reads \"has held without a break for that long\". Units per automaton: accel "           \
    "m/s^2; gyro rad/s (detection) and fractions of |M_E| (isolation, through the "                \
    "gyro-propagated magnetometer); mag fractions of |M_E|. Per automaton: alert_* = "             \
    "delta_Z1/k_Z1 (Normal -> Alert, eqs. 24/26/28), clear_* = delta_Z2/k_Z2 (Alert -> "           \
    "Normal, eqs. 25/27/29, clear <= alert), fault_* = delta_Z3/k_Z3 (Alert -> Fault on IMU "      \
    "i, eqs. 32/34), recover_threshold = delta_Z4 (<= fault_threshold; the other IMU must "        \
    "stay below it to vouch), probation = k_Z4 (Fault -> Normal once the IMU agrees again, "       \
    "eqs. 31/33/35).")                                                                             \
  X(DaemonConfig, daemon, "", kAnyValue, kRestart,                                                 \
    "The daemon ftimud (struct DaemonConfig); only ftimud reads this section. "                    \
    "config/ftimud.yaml is the example for a real installation.")
// clang-format on

struct Config {
  FTIMU_CONFIG_SETTINGS(FTIMU_SETTING_FIELD)
  bool operator==(const Config&) const = default;
};
FTIMU_SETTINGS(Config, FTIMU_CONFIG_SETTINGS)

// Rules between keys of different sections (key paths from the top of the file).
std::span<const SettingRule> config_rules();

// Every range and cross-field problem of every section; key paths are rooted at
// the top of the file (e.g. "filter.unscented.alpha").
// `devices`: see DaemonConfig's validate().
std::vector<ConfigIssue> validate(const Config& config,
                                  DeviceRequirement devices = DeviceRequirement::kOptional);

}  // namespace ftimu
