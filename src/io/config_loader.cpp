#include "ftimu/io/config_loader.hpp"

namespace ftimu::io {

void bind(MapBinder& m, UnscentedConfig& c) {
  m.field("alpha", c.alpha);
  m.field("beta", c.beta);
  m.field("kappa", c.kappa);
}

// Every field of FilterConfig, in declaration order; config/ftimu.yaml documents
// the same keys in the same order.
void bind(MapBinder& m, FilterConfig& c) {
  m.section("unscented", [&](MapBinder& s) { bind(s, c.unscented); });
  m.field("gyro_noise_density", c.gyro_noise_density);
  m.field("gyro_bias_random_walk", c.gyro_bias_random_walk);
  m.field("gyro_bias_time_constant", c.gyro_bias_time_constant);
  m.field("accel_filter_time_constant", c.accel_filter_time_constant);
  m.field("accel_noise_density", c.accel_noise_density);
  m.field("accel_norm_tolerance", c.accel_norm_tolerance);
  m.field("accel_gate", c.accel_gate);
  m.field("mag_noise_density", c.mag_noise_density);
  m.field("mag_norm_tolerance", c.mag_norm_tolerance);
  m.field("mag_dip_tolerance", c.mag_dip_tolerance);
  m.field("mag_reject_norm", c.mag_reject_norm);
  m.field("mag_reject_dip", c.mag_reject_dip);
  m.field("mag_gate", c.mag_gate);
  m.field("mag_relearn_after", c.mag_relearn_after);
  m.field("declination", c.declination);
  m.field("initial_tilt_sigma", c.initial_tilt_sigma);
  m.field("initial_heading_sigma", c.initial_heading_sigma);
  m.field("initial_bias_sigma", c.initial_bias_sigma);
  m.field("max_sample_gap", c.max_sample_gap);
  m.field("gravity", c.gravity);
}

// One line per section of Config (see core/config.hpp for the recipe).
void bind(MapBinder& root, Config& c) {
  root.section("filter", [&](MapBinder& s) { bind(s, c.filter); });
}

Config load_config(const YamlDocument& doc) {
  return bind_document<Config>(
      doc, [](MapBinder& root, Config& c) { bind(root, c); },
      [](const Config& c) { return validate(c); });
}

Config load_config(const std::string& path) {
  return load_config(YamlDocument::from_file(path));
}

Config load_config_text(const std::string& text, const std::string& name) {
  return load_config(YamlDocument::from_string(text, name));
}

}  // namespace ftimu::io
