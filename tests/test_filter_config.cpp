// validate(FilterConfig): every field's range, NaN, and the cross-field rules.
#include <catch2/catch.hpp>

#include <cmath>
#include <functional>
#include <limits>
#include <string>

#include "ftimu/core/config/config.hpp"
#include "ftimu/core/estimation/filter_config.hpp"

using ftimu::ConfigIssue;
using ftimu::FilterConfig;

namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

// The keys of the issues, for "exactly this key complains".
std::vector<std::string> keys(const std::vector<ConfigIssue>& issues) {
  std::vector<std::string> out;
  for (const auto& i : issues) out.push_back(i.key);
  return out;
}

struct Case {
  const char* key;
  std::function<void(FilterConfig&)> set;
};

}  // namespace

TEST_CASE("filter config: the defaults are valid", "[filter_config]") {
  CHECK(ftimu::validate(FilterConfig{}).empty());
  CHECK(ftimu::validate(ftimu::Config{}).empty());
}

TEST_CASE("filter config: each bad value is reported under its own key", "[filter_config]") {
  // Each case breaks one field only, so the issue list must be exactly that key.
  const std::vector<Case> cases = {
      {"filter.unscented.alpha", [](FilterConfig& c) { c.unscented.alpha = 0.0; }},
      {"filter.unscented.alpha", [](FilterConfig& c) { c.unscented.alpha = 1.0001; }},
      {"filter.unscented.alpha", [](FilterConfig& c) { c.unscented.alpha = kNaN; }},
      {"filter.unscented.beta", [](FilterConfig& c) { c.unscented.beta = -0.1; }},
      {"filter.unscented.beta", [](FilterConfig& c) { c.unscented.beta = kInf; }},
      {"filter.unscented.kappa", [](FilterConfig& c) { c.unscented.kappa = -1.0; }},
      {"filter.gyro_noise_density", [](FilterConfig& c) { c.gyro_noise_density = 0.0; }},
      {"filter.gyro_noise_density", [](FilterConfig& c) { c.gyro_noise_density = kNaN; }},
      {"filter.gyro_noise_density", [](FilterConfig& c) { c.gyro_noise_density = kInf; }},
      {"filter.gyro_bias_random_walk", [](FilterConfig& c) { c.gyro_bias_random_walk = 0.0; }},
      {"filter.gyro_bias_time_constant", [](FilterConfig& c) { c.gyro_bias_time_constant = -5.0; }},
      {"filter.accel_filter_time_constant",
       [](FilterConfig& c) { c.accel_filter_time_constant = -1.0; }},
      {"filter.accel_filter_time_constant",
       [](FilterConfig& c) { c.accel_filter_time_constant = kNaN; }},
      {"filter.accel_noise_density", [](FilterConfig& c) { c.accel_noise_density = -0.05; }},
      {"filter.accel_norm_tolerance", [](FilterConfig& c) { c.accel_norm_tolerance = 0.0; }},
      {"filter.accel_gate", [](FilterConfig& c) { c.accel_gate = 0.0; }},
      {"filter.mag_noise_density", [](FilterConfig& c) { c.mag_noise_density = kNaN; }},
      {"filter.mag_norm_tolerance", [](FilterConfig& c) { c.mag_norm_tolerance = 0.0; }},
      {"filter.mag_dip_tolerance", [](FilterConfig& c) { c.mag_dip_tolerance = -0.01; }},
      {"filter.mag_reject_dip", [](FilterConfig& c) { c.mag_reject_dip = 3.2; }},
      {"filter.mag_gate", [](FilterConfig& c) { c.mag_gate = -1.0; }},
      {"filter.mag_relearn_after", [](FilterConfig& c) { c.mag_relearn_after = -1.0; }},
      {"filter.mag_relearn_after", [](FilterConfig& c) { c.mag_relearn_after = kInf; }},
      {"filter.declination", [](FilterConfig& c) { c.declination = 3.15; }},
      {"filter.declination", [](FilterConfig& c) { c.declination = -3.15; }},
      {"filter.declination", [](FilterConfig& c) { c.declination = kNaN; }},
      {"filter.initial_tilt_sigma", [](FilterConfig& c) { c.initial_tilt_sigma = 0.0; }},
      {"filter.initial_tilt_sigma", [](FilterConfig& c) { c.initial_tilt_sigma = 4.0; }},
      {"filter.initial_heading_sigma", [](FilterConfig& c) { c.initial_heading_sigma = -0.2; }},
      {"filter.initial_bias_sigma", [](FilterConfig& c) { c.initial_bias_sigma = 0.0; }},
      {"filter.max_sample_gap", [](FilterConfig& c) { c.max_sample_gap = 0.0; }},
      {"filter.rest_window", [](FilterConfig& c) { c.rest_window = -0.1; }},
      {"filter.rest_window", [](FilterConfig& c) { c.rest_window = 61.0; }},
      {"filter.rest_window", [](FilterConfig& c) { c.rest_window = kNaN; }},
      {"filter.rest_gyro_std", [](FilterConfig& c) { c.rest_gyro_std = 0.0; }},
      {"filter.rest_accel_std", [](FilterConfig& c) { c.rest_accel_std = kInf; }},
      {"filter.rest_max_rate", [](FilterConfig& c) { c.rest_max_rate = -1.0; }},
      {"filter.gravity", [](FilterConfig& c) { c.gravity = 9.69; }},
      {"filter.gravity", [](FilterConfig& c) { c.gravity = 9.91; }},
      {"filter.gravity", [](FilterConfig& c) { c.gravity = 1.0; }},  // g instead of m/s²
  };
  for (const auto& test : cases) {
    FilterConfig config;
    test.set(config);
    const auto issues = ftimu::validate(config);
    INFO("case " << test.key);
    REQUIRE(keys(issues) == std::vector<std::string>{test.key});
    CHECK(!issues[0].message.empty());
  }
}

TEST_CASE("filter config: edges of the ranges are accepted", "[filter_config]") {
  FilterConfig c;
  c.unscented.alpha = 1.0;
  c.unscented.beta = 0.0;
  c.unscented.kappa = 0.0;
  c.mag_relearn_after = 0.0;           // "never"
  c.accel_filter_time_constant = 0.0;  // raw samples
  c.rest_window = 0.0;                 // no zero-rate update
  c.declination = -3.14159;
  c.gravity = 9.7;
  CHECK(ftimu::validate(c).empty());
  c.declination = 3.14159;
  c.gravity = 9.9;
  c.unscented.alpha = 1e-3;
  CHECK(ftimu::validate(c).empty());
}

TEST_CASE("filter config: the message quotes the offending value and the range",
          "[filter_config]") {
  FilterConfig c;
  c.unscented.alpha = 1.5;
  const auto issues = ftimu::validate(c);
  REQUIRE(issues.size() == 1);
  CHECK(issues[0].message == "must be in (0, 1], got 1.5");
}

TEST_CASE("filter config: rejection thresholds must exceed their tolerances", "[filter_config]") {
  FilterConfig c;
  c.mag_reject_norm = 0.05;  // equal to mag_norm_tolerance: no de-weighting band left
  c.mag_reject_dip = 0.04;   // below mag_dip_tolerance
  const auto issues = ftimu::validate(c);
  CHECK(keys(issues) ==
        std::vector<std::string>{"filter.mag_reject_norm", "filter.mag_reject_dip"});
  CHECK_THAT(issues[0].message, Catch::Contains("mag_norm_tolerance"));
}

TEST_CASE("filter config: several problems are all reported, under the given prefix",
          "[filter_config]") {
  FilterConfig c;
  c.unscented.alpha = -1.0;
  c.gravity = 0.0;
  c.max_sample_gap = kNaN;
  const auto issues = ftimu::validate(c, "imu0.filter");
  CHECK(keys(issues) == std::vector<std::string>{"imu0.filter.unscented.alpha",
                                                 "imu0.filter.max_sample_gap",
                                                 "imu0.filter.gravity"});
  CHECK(keys(ftimu::validate(c, "")).front() == "unscented.alpha");
}
