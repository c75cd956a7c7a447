// The table of tunables (core/setting.hpp): the shipped files are what the rows
// generate, every shipped config loads, the reload diff follows the rows' flags,
// and the rules between keys (the two link timeouts) are enforced.
#include <catch2/catch.hpp>

#include <fstream>
#include <sstream>
#include <string>

#include "ftimu/core/config/setting_checks.hpp"
#include "ftimu/core/config/setting_diff.hpp"
#include "ftimu/io/formats/config_loader.hpp"
#include "ftimu/io/formats/config_reference.hpp"

using namespace ftimu;

namespace {

std::string read_source(const std::string& path) {
  std::ifstream in(std::string(FTIMU_SOURCE_DIR) + "/" + path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

TEST_CASE("config table: the shipped YAML files and docs/CONFIG.md are the generated ones",
          "[config_table]") {
  for (const io::GeneratedFile& f : io::generated_config_files()) {
    INFO(f.path << " differs from what the rows generate: after editing a row, run "
                << io::kRegenerateConfigCommand << " and commit the result");
    CHECK(read_source(f.path) == f.text);
  }
}

TEST_CASE("config table: every shipped ftimu configuration loads", "[config_table]") {
  // config/sim/ holds simulator scenarios, another format (sim_scenario.hpp). That
  // config/ftimu.yaml names every key: "config loader: the shipped file lists every key".
  CHECK_NOTHROW(io::load_config(std::string(FTIMU_SOURCE_DIR) + "/config/ftimu.yaml"));
  CHECK_NOTHROW(io::load_config(std::string(FTIMU_SOURCE_DIR) + "/config/ftimud.yaml",
                                DeviceRequirement::kRequired));
}

TEST_CASE("config table: a reload applies the live keys and names the others", "[config_table]") {
  const Config running;
  Config next;
  next.fdir.gyro.alert_threshold = 50.0;
  next.filter.unscented.alpha = 0.5;
  next.daemon.sample_rate = 100.0;
  next.daemon.log_level = "debug";
  next.daemon.threads.voter.cpus = {2};
  const std::vector<SettingChange> expected = {{"filter.unscented.alpha", true},
                                               {"fdir.gyro.alert_threshold", true},
                                               {"daemon.sample_rate", false},
                                               {"daemon.threads.voter.cpus", false},
                                               {"daemon.log_level", true}};
  CHECK(setting_changes(running, next) == expected);
  Config applied = running;
  apply_live_settings(applied, next);
  CHECK(applied.fdir == next.fdir);
  CHECK(applied.filter == next.filter);
  CHECK(applied.daemon.log_level == "debug");
  CHECK(applied.daemon.sample_rate == running.daemon.sample_rate);
  CHECK(applied.daemon.threads == running.daemon.threads);
}

TEST_CASE("config table: the voter decides a lost link before the daemon reports it",
          "[config_table]") {
  // fdir.link.timeout <= daemon.link_timeout (config.cpp).
  CHECK_THROWS_WITH(
      io::load_config_text("fdir:\n  link:\n    timeout: 0.2\n", "t.yaml"),
      "t.yaml:3:14: fdir.link.timeout: must be <= daemon.link_timeout (0.1), got 0.2");
  CHECK_NOTHROW(io::load_config_text(
      "fdir:\n  link:\n    timeout: 0.2\ndaemon:\n  link_timeout: 0.2\n", "t.yaml"));
  CHECK_THROWS_WITH(io::load_config_text("daemon:\n  link_timeout: 0.04\n", "t.yaml"),
                    "t.yaml:1:1: fdir.link.timeout: must be <= daemon.link_timeout (0.04), got "
                    "0.05 (key absent: built-in default)");
  CHECK_THROWS_WITH(io::load_config_text("daemon:\n  link_timeout: 20\n", "t.yaml"),
                    "t.yaml:2:17: daemon.link_timeout: must be in [0.001, 10] s, got 20");
}

TEST_CASE("config table: range messages carry the row's unit", "[config_table]") {
  FdirConfig f;
  f.output.readmit_attitude = 4.0;
  f.spread.factor = 60.0;
  const auto issues = validate(f);
  REQUIRE(issues.size() == 2);
  CHECK(issues[0].key == "fdir.spread.factor");
  CHECK(issues[0].message == "must be in [0, 50], got 60");
  CHECK(issues[1].key == "fdir.output.readmit_attitude");
  CHECK(issues[1].message == "must be in (0, pi] rad, got 4");
  CHECK(range_text(in_left_open(0.0, kSettingPi)) == "(0, pi]");
  CHECK(range_text(kPositive) == "> 0");
}
