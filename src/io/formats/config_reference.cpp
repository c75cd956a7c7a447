// The generated files: which ones, their headers, and the rules as the comments and
// the reference write them.
#include "ftimu/io/formats/config_reference.hpp"

#include "ftimu/core/config/config.hpp"

namespace ftimu::io {
namespace detail {

std::vector<std::string> rule_notes(const std::string& key) {
  std::vector<std::string> notes;
  auto scan = [&](const std::string& prefix, std::span<const SettingRule> rules) {
    for (const SettingRule& r : rules)
      if (prefix + std::string(r.key) == key)
        notes.push_back((r.relation == SettingRule::Relation::kNotAbove ? "<= " : "> ") + prefix +
                        std::string(r.other));
  };
  scan("filter.", filter_rules());
  scan("fdir.", fdir_rules());
  scan("daemon.", daemon_rules());
  scan("", config_rules());
  return notes;
}

}  // namespace detail

namespace {

constexpr const char* kGenerated =
    "# Generated from the rows of include/ftimu/core/*/*_config.hpp by `ftimu-config --write .`:\n"
    "# edit the rows, not this file (a test fails when the two disagree). docs/CONFIG.md\n"
    "# lists every key with unit, range, reload behaviour and meaning.\n";

constexpr const char* kFtimuHeader =
    "# ftimu configuration: the shipped defaults.\n"
    "#\n"
    "# Every key is listed with its built-in default, unit, range and meaning; an absent\n"
    "# key keeps that default, an unknown or misspelt key is an error.\n"
    "# Tools check a file with `--check-config FILE`: exit status 78 (EX_CONFIG) on error.\n";

constexpr const char* kFtimudHeader =
    "# ftimud configuration: a complete, working example for two IMUs on USB.\n"
    "#\n"
    "# One file holds every section the daemon uses: `filter:` (per-IMU attitude\n"
    "# UKF), `pairing:` and `fdir:` (fault monitor and voter), all documented in\n"
    "# config/ftimu.yaml, and `daemon:` below. Sections and keys left out keep their\n"
    "# built-in defaults; unknown or misspelt keys are errors.\n"
    "# Check a file with `ftimud --config FILE --check-config` (exit 78 on error).\n"
    "#\n"
    "# Reload (SIGHUP, `systemctl reload ftimud`): the file is read and validated\n"
    "# again; on any error the running settings stay and every error is logged. The\n"
    "# `filter:`, `pairing:` and `fdir:` sections and daemon.log_level and\n"
    "# daemon.stats_period change live; every other daemon key needs a restart, and a\n"
    "# reload that changes one names it in the log.\n"
    "#\n"
    "# Unlike the built-in defaults, this file runs the readers and the voter real-time\n"
    "# (SCHED_FIFO 50, daemon.threads), so that other work on the computer cannot starve\n"
    "# them: with more runnable threads than cores, normal scheduling lost a third of the\n"
    "# frame sets at a 99th-percentile latency of 105 ms, SCHED_FIFO none at 0.8 ms\n"
    "# (docs/BENCHMARKS.md §5). ftimud.service grants it (LimitRTPRIO=90); where it is\n"
    "# refused, one warning says why and the daemon runs on at normal priority.\n";

// The installation config/ftimud.yaml describes: two IMUs on USB, by-id names, the
// readers and the voter at SCHED_FIFO 50. The built-in default stays normal
// scheduling: tools, tests and replays that build a daemon do not ask for real time,
// the flight computer's service does.
Config flight_installation() {
  Config c;
  for (const char* path :
       {"/dev/serial/by-id/usb-ftimu_imu1-if00", "/dev/serial/by-id/usb-ftimu_imu2-if00"}) {
    DaemonDeviceConfig d;
    d.path = path;
    c.daemon.devices.push_back(d);
  }
  c.daemon.threads.readers.priority = kFlightPriority;
  c.daemon.threads.voter.priority = kFlightPriority;
  return c;
}

}  // namespace

std::vector<GeneratedFile> generated_config_files() {
  return {
      {"config/ftimu.yaml",
       detail::config_yaml(Config{}, false, std::string(kFtimuHeader) + "#\n" + kGenerated)},
      {"config/ftimud.yaml", detail::config_yaml(flight_installation(), true,
                                                 std::string(kFtimudHeader) + "#\n" + kGenerated)},
      {"docs/CONFIG.md", detail::config_markdown()},
  };
}

}  // namespace ftimu::io
