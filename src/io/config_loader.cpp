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
  m.field("rest_window", c.rest_window);
  m.field("rest_gyro_std", c.rest_gyro_std);
  m.field("rest_accel_std", c.rest_accel_std);
  m.field("rest_max_rate", c.rest_max_rate);
  m.field("gravity", c.gravity);
}

// The ftimud section, in declaration order; config/ftimud.yaml documents it.
void bind(MapBinder& m, DaemonDeviceConfig& c) {
  m.field("path", c.path, MapBinder::required);
  m.field("protocol", c.protocol,
          {{"mavlink", ImuProtocol::kMavlink}, {"native", ImuProtocol::kNative}});
  m.field("baud", c.baud);
  m.field("sysid", c.sysid);
  m.field("compid", c.compid);
  m.field("messages", c.messages);
}

void bind(MapBinder& m, DaemonEndpointConfig& c) {
  m.field("address", c.address);
  m.field("port", c.port);
  m.field("multicast_interface", c.multicast_interface);
  m.field("multicast_ttl", c.multicast_ttl);
  m.field("multicast_loopback", c.multicast_loopback);
}

void bind(MapBinder& m, DaemonThreadConfig& c) {
  m.field("priority", c.priority);
  m.field("cpus", c.cpus);
}

void bind(MapBinder& m, DaemonThreadsConfig& c) {
  m.section("readers", [&](MapBinder& s) { bind(s, c.readers); });
  m.section("voter", [&](MapBinder& s) { bind(s, c.voter); });
  m.section("housekeeping", [&](MapBinder& s) { bind(s, c.housekeeping); });
}

void bind(MapBinder& m, MavlinkOutputConfig& c) {
  m.field("enabled", c.enabled);
  m.field("address", c.address);
  m.field("port", c.port);
  m.field("rate", c.rate);
  m.field("heartbeat_rate", c.heartbeat_rate);
  m.field("sysid", c.sysid);
  m.field("compid", c.compid);
  m.field("version", c.version);
}

void bind(MapBinder& m, DaemonConfig& c) {
  m.field("mode", c.mode,
          {{"single", DaemonMode::kSingle},
           {"duplex", DaemonMode::kDuplex},
           {"triplex", DaemonMode::kTriplex},
           {"triplex-ukf", DaemonMode::kTriplexUkf}});
  m.sequence("devices", c.devices, [](MapBinder& s, DaemonDeviceConfig& d) { bind(s, d); });
  m.sequence("outputs", c.outputs, [](MapBinder& s, DaemonEndpointConfig& e) { bind(s, e); });
  m.field("sample_rate", c.sample_rate);
  m.field("link_timeout", c.link_timeout);
  m.field("idle_output_period", c.idle_output_period);
  m.field("reopen_backoff_min", c.reopen_backoff_min);
  m.field("reopen_backoff_max", c.reopen_backoff_max);
  m.section("threads", [&](MapBinder& s) { bind(s, c.threads); });
  m.field("lock_memory", c.lock_memory);
  m.field("stats_period", c.stats_period);
  m.field("log_level", c.log_level);
  m.field("simulate_scenario", c.simulate_scenario);
  m.section("mavlink", [&](MapBinder& s) { bind(s, c.mavlink); });
}

void bind(MapBinder& m, PairingConfig& c) {
  m.field("tolerance_periods", c.tolerance_periods);
  m.field("max_wait_periods", c.max_wait_periods);
}

// Every field of FdirConfig, in declaration order, as config/ftimu.yaml lists them.
void bind(MapBinder& m, SensorFdirConfig& c) {
  m.field("alert_threshold", c.alert_threshold);
  m.field("alert_window", c.alert_window);
  m.field("clear_threshold", c.clear_threshold);
  m.field("clear_window", c.clear_window);
  m.field("fault_threshold", c.fault_threshold);
  m.field("fault_window", c.fault_window);
  m.field("recover_threshold", c.recover_threshold);
  m.field("probation", c.probation);
  m.field("stuck_window", c.stuck_window);
  m.field("relative_threshold", c.relative_threshold);
}

void bind(MapBinder& m, MagFdirConfig& c) {
  bind(m, static_cast<SensorFdirConfig&>(c));
  m.field("norm_fault_threshold", c.norm_fault_threshold);
  m.field("norm_fault_window", c.norm_fault_window);
  m.field("norm_recover_threshold", c.norm_recover_threshold);
}

void bind(MapBinder& m, FdirConfig& c) {
  m.section("accel", [&](MapBinder& s) { bind(s, c.accel); });
  m.section("gyro", [&](MapBinder& s) { bind(s, c.gyro); });
  m.section("mag", [&](MapBinder& s) { bind(s, c.mag); });
  m.field("startup_time", c.startup_time);
  m.field("undecidable_after", c.undecidable_after);
  m.field("undecidable_retry", c.undecidable_retry);
  m.field("residual_time_constant", c.residual_time_constant);
  m.field("offset_time_constant", c.offset_time_constant);
  m.field("bias_time_constant", c.bias_time_constant);
  m.section("spread", [&](MapBinder& s) {
    s.field("factor", c.spread.factor);
    s.field("time_constant", c.spread.time_constant);
    s.field("slow_time_constant", c.spread.slow_time_constant);
  });
  m.section("link", [&](MapBinder& s) {
    s.field("timeout", c.link.timeout);
    s.field("missed_fraction", c.link.missed_fraction);
    s.field("window", c.link.window);
    s.field("probation", c.link.probation);
  });
  m.section("triplex", [&](MapBinder& s) {
    s.field("accel_threshold", c.triplex.accel_threshold);
    s.field("gyro_threshold", c.triplex.gyro_threshold);
    s.field("mag_threshold", c.triplex.mag_threshold);
    s.field("persistence", c.triplex.persistence);
  });
  m.section("output", [&](MapBinder& s) {
    s.field("blend_time_constant", c.output.blend_time_constant);
    s.field("alignment_time_constant", c.output.alignment_time_constant);
    s.field("readmit_attitude", c.output.readmit_attitude);
    s.field("max_step", c.output.max_step);
  });
}

// One line per section of Config (see core/config.hpp for the recipe).
void bind(MapBinder& root, Config& c) {
  root.section("filter", [&](MapBinder& s) { bind(s, c.filter); });
  root.section("pairing", [&](MapBinder& s) { bind(s, c.pairing); });
  root.section("fdir", [&](MapBinder& s) { bind(s, c.fdir); });
  root.section("daemon", [&](MapBinder& s) { bind(s, c.daemon); });
}

Config load_config(const YamlDocument& doc, DeviceRequirement devices) {
  return bind_document<Config>(
      doc, [](MapBinder& root, Config& c) { bind(root, c); },
      [devices](const Config& c) { return validate(c, devices); });
}

Config load_config(const std::string& path, DeviceRequirement devices) {
  return load_config(YamlDocument::from_file(path), devices);
}

Config load_config_text(const std::string& text, const std::string& name,
                        DeviceRequirement devices) {
  return load_config(YamlDocument::from_string(text, name), devices);
}

}  // namespace ftimu::io
