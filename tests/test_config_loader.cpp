// load_config: the shipped config/ftimu.yaml is exactly the struct defaults, and
// errors in a real config come out as file:line:col: filter.key: message.
#include <catch2/catch.hpp>

#include <algorithm>
#include <string>

#include "ftimu/core/config/setting_diff.hpp"
#include "ftimu/io/formats/config_loader.hpp"

using namespace ftimu::io;
using ftimu::Config;
using ftimu::FilterConfig;

namespace {

const std::string kShipped = std::string(FTIMU_SOURCE_DIR) + "/config/ftimu.yaml";

std::string error_text(const std::string& text) {
  try {
    load_config_text(text, "c.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST_CASE("config loader: the shipped file holds exactly the struct defaults", "[config_loader]") {
  // Every row of every section (core/setting.hpp), compared key by key.
  const Config loaded = load_config(kShipped);
  std::string differing;
  for (const ftimu::SettingChange& c : ftimu::setting_changes(loaded, Config{}))
    differing += c.key + " ";
  CHECK(differing == "");
  CHECK(loaded == Config{});
}

TEST_CASE("config loader: the shipped file lists every key the loader binds", "[config_loader]") {
  Config config;
  Diagnostics diagnostics;
  const auto doc = YamlDocument::from_file(kShipped);
  Binder binder(doc, diagnostics);
  binder.root([&](MapBinder& root) { bind(root, config); });
  CHECK(diagnostics.empty());
  CHECK(binder.absent_keys() == std::vector<std::string>{});
}

TEST_CASE("config loader: an empty file is all defaults", "[config_loader]") {
  const Config c = load_config_text("# nothing set\n", "empty.yaml");
  CHECK(c.filter.gravity == FilterConfig{}.gravity);
  CHECK(load_config_text("filter:\n  gravity: 9.81\n", "g.yaml").filter.gravity == 9.81);
  CHECK(load_config_text("filter:\n", "null.yaml").filter.gravity == FilterConfig{}.gravity);
}

TEST_CASE("config loader: errors name file, line, column and filter key path", "[config_loader]") {
  CHECK(error_text("filter:\n  unscented:\n    alpha: 1.5\n") ==
        "c.yaml:3:12: filter.unscented.alpha: must be in (0, 1], got 1.5");
  CHECK(error_text("filter:\n  gyro_noise_densty: 1e-3\n") ==
        "c.yaml:2:3: filter.gyro_noise_densty: unknown key (did you mean 'gyro_noise_density'?)");
  CHECK(error_text("filtre:\n  gravity: 9.8\n") ==
        "c.yaml:1:1: filtre: unknown key (did you mean 'filter'?)");
  CHECK(error_text("filter:\n  gravity: 9.8\n  gravity: 9.81\n") ==
        "c.yaml:3:3: filter.gravity: duplicate key (first at line 2:3)");
  CHECK(error_text("filter:\n  gravity: \"9.8\"\n") ==
        "c.yaml:2:12: filter.gravity: expected number, got string \"9.8\"");
  CHECK(error_text("filter:\n  mag_reject_norm: 0.01\n  max_sample_gap: -1\n  gravity: 1\n") ==
        "c.yaml:2:20: filter.mag_reject_norm: must exceed filter.mag_norm_tolerance (0.05), got "
        "0.01\n"
        "c.yaml:3:19: filter.max_sample_gap: must be > 0 and finite, got -1\n"
        "c.yaml:4:12: filter.gravity: must be in [9.7, 9.9] m/s^2, got 1");
  CHECK(error_text("filter: [1, 2]\n") == "c.yaml:1:9: filter: expected mapping, got sequence");
}

TEST_CASE("config loader: file problems are ConfigErrors too", "[config_loader]") {
  const std::string missing = std::string(FTIMU_SOURCE_DIR) + "/config/no-such-file.yaml";
  CHECK_THROWS_WITH(load_config(missing), missing + ": cannot open: No such file or directory");
  const std::string dir = std::string(FTIMU_SOURCE_DIR) + "/config";
  CHECK_THROWS_WITH(load_config(dir), dir + ": cannot read: is a directory");
  // Bytes that are not YAML at all: still only ConfigError.
  CHECK_THROWS_AS(load_config_text(std::string("\x01\x02[{\xff\0:", 7), "junk"), ConfigError);
  CHECK_THROWS_AS(load_config_text("filter: {unscented: [\n", "junk"), ConfigError);
}
