// Scenario defaults, parameter tables and validation.
#include "ftimu/sim/scenario.hpp"

#include <cmath>
#include <cstdio>
#include <utility>

namespace ftimu::sim {

Scenario resolve(Scenario s) {
  if (s.profile.ground_time < 0.0)
    s.profile.ground_time = profile_default_ground_time(s.profile.kind);
  if (s.duration < 0.0) s.duration = s.profile.ground_time + profile_default_duration(s.profile);
  if (s.profile.jitter_deg < 0.0) s.profile.jitter_deg = profile_default_jitter(s.profile.kind);
  if (s.wind.gust < 0.0) s.wind.gust = profile_default_gust(s.profile.kind);
  return s;
}

std::vector<ParamField> earth_fields(EarthParams& p) {
  return {{"gravity", &p.gravity, 1, 9.7, 9.9, "m/s²"},
          {"field", &p.field, 1, 20.0, 70.0, "µT"},
          {"dip", &p.dip, 1, -90.0, 90.0, "deg"},
          {"declination", &p.declination, 1, -180.0, 180.0, "deg"}};
}

std::vector<ParamField> vehicle_fields(VehicleParams& p) {
  return {{"drag", &p.drag, 1, 0.0, 5.0, "1/s"},
          {"altitude_kp", &p.altitude_kp, 1, 0.0, 100.0, "1/s²"},
          {"altitude_kd", &p.altitude_kd, 1, 0.0, 100.0, "1/s"}};
}

std::vector<ParamField> vibration_fields(VibrationParams& p) {
  return {{"rotor_hz", &p.rotor_hz, 1, 1.0, 1000.0, "Hz"},
          {"accel_1p", p.accel_1p.data(), 3, 0.0, 100.0, "m/s²"},
          {"accel_2p", p.accel_2p.data(), 3, 0.0, 100.0, "m/s²"},
          {"gyro_1p", p.gyro_1p.data(), 3, 0.0, 5.0, "rad/s"},
          {"gyro_2p", p.gyro_2p.data(), 3, 0.0, 5.0, "rad/s"}};
}

std::vector<ParamField> layout_fields(LayoutParams& p) {
  return {{"imu1", p.position[0].data(), 3, -2.0, 2.0, "m"},
          {"imu2", p.position[1].data(), 3, -2.0, 2.0, "m"},
          {"imu3", p.position[2].data(), 3, -2.0, 2.0, "m"}};
}

std::vector<ParamField> clock_fields(ClockParams& p) {
  return {{"rate", p.rate.data(), 3, 0.0, 10000.0, "Hz"},
          {"phase", p.phase.data(), 3, 0.0, 1.0, "s"},
          {"offset", p.offset.data(), 3, 0.0, 0.1, "s"},
          {"jitter", p.jitter.data(), 3, 0.0, 0.01, "s"}};
}

double unit_rate(const Scenario& s, int unit) {
  const double r = s.clock.rate[unit];
  return r > 0.0 ? r : s.rate;
}

std::vector<ParamField> imu_fields(ImuParams& p) {
  return {{"accel_noise_density", &p.accel_noise_density, 1, 0.0, 1.0, "m/s²/√Hz"},
          {"accel_bias_sigma", &p.accel_bias_sigma, 1, 0.0, 10.0, "m/s²"},
          {"accel_bias_walk", &p.accel_bias_walk, 1, 0.0, 1.0, "m/s²/√s"},
          {"accel_scale_sigma", &p.accel_scale_sigma, 1, 0.0, 0.2, "1"},
          {"accel_cross_sigma", &p.accel_cross_sigma, 1, 0.0, 0.2, "1"},
          {"accel_range", &p.accel_range, 1, 10.0, 1000.0, "m/s²"},
          {"accel_lsb", &p.accel_lsb, 1, 0.0, 1.0, "m/s²"},
          {"accel_lpf", &p.accel_lpf, 1, 1.0, 10000.0, "Hz"},
          {"gyro_noise_density", &p.gyro_noise_density, 1, 0.0, 0.1, "rad/s/√Hz"},
          {"gyro_bias_sigma", &p.gyro_bias_sigma, 1, 0.0, 1.0, "rad/s"},
          {"gyro_bias_walk", &p.gyro_bias_walk, 1, 0.0, 0.1, "rad/s/√s"},
          {"gyro_scale_sigma", &p.gyro_scale_sigma, 1, 0.0, 0.2, "1"},
          {"gyro_cross_sigma", &p.gyro_cross_sigma, 1, 0.0, 0.2, "1"},
          {"gyro_range", &p.gyro_range, 1, 1.0, 100.0, "rad/s"},
          {"gyro_lsb", &p.gyro_lsb, 1, 0.0, 0.1, "rad/s"},
          {"gyro_lpf", &p.gyro_lpf, 1, 1.0, 10000.0, "Hz"},
          {"mag_rate", &p.mag_rate, 1, 1.0, 10000.0, "Hz"},
          {"mag_noise", &p.mag_noise, 1, 0.0, 20.0, "µT"},
          {"mag_lsb", &p.mag_lsb, 1, 0.0, 10.0, "µT"},
          {"mag_range", &p.mag_range, 1, 100.0, 100000.0, "µT"},
          {"mag_scale_sigma", &p.mag_scale_sigma, 1, 0.0, 0.2, "1"},
          {"mag_cross_sigma", &p.mag_cross_sigma, 1, 0.0, 0.2, "1"},
          {"mag_hard_iron_sigma", &p.mag_hard_iron_sigma, 1, 0.0, 100.0, "µT"},
          {"mag_motor", &p.mag_motor, 1, 0.0, 100.0, "µT"},
          {"mounting_sigma", &p.mounting_sigma, 1, 0.0, 0.2, "rad"}};
}

namespace {
void check_fields(const std::string& section, std::vector<ParamField> fields,
                  std::vector<ScenarioIssue>& out) {
  for (const ParamField& f : fields) {
    for (int i = 0; i < f.count; ++i) {
      const double v = f.value[i];
      if (!std::isfinite(v) || v < f.min || v > f.max) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "%g is out of range [%g, %g] %s", v, f.min, f.max, f.unit);
        out.push_back({section + "." + f.name, buf});
        break;
      }
    }
  }
}
}  // namespace

std::vector<ScenarioIssue> validate(const Scenario& in) {
  Scenario s = in;  // the field tables take non-const pointers
  std::vector<ScenarioIssue> out;
  if (s.imus < 1 || s.imus > kMaxImus) out.push_back({"imus", "must be 1, 2 or 3"});
  if (!(s.rate >= 1.0 && s.rate <= 10000.0)) out.push_back({"rate", "must be in [1, 10000] Hz"});
  if (!(s.duration <= 86400.0) || (s.duration >= 0.0 && s.duration * s.rate < 1.0)) {
    out.push_back({"duration", "must be at least one sample period and at most 86400 s"});
  }
  if (!std::isfinite(s.profile.ground_time) || s.profile.ground_time > 3600.0) {
    out.push_back({"profile.ground_time", "must be at most 3600 s"});
  }
  if (!std::isfinite(s.profile.jitter_deg) || s.profile.jitter_deg > 10.0) {
    out.push_back({"profile.jitter", "must be at most 10 deg rms"});
  }
  if (s.profile.kind == ProfileKind::setpoints) {
    if (s.profile.setpoints.empty()) {
      out.push_back({"profile.setpoints", "profile type setpoints needs at least one setpoint"});
    }
    for (std::size_t i = 0; i < s.profile.setpoints.size(); ++i) {
      const Setpoint& p = s.profile.setpoints[i];
      const std::string path = "profile.setpoints[" + std::to_string(i) + "]";
      if (!std::isfinite(p.t) || p.t < 0.0) out.push_back({path + ".t", "must be a time >= 0 s"});
      if (i > 0 && !(p.t > s.profile.setpoints[i - 1].t)) {
        out.push_back({path + ".t", "setpoint times must increase"});
      }
      // Euler angles stop being a usable description near ±90° pitch, and a
      // quadrotor cannot hold altitude far beyond ~70° of tilt.
      if (p.roll && std::abs(*p.roll) > 70.0)
        out.push_back({path + ".roll", "|roll| must be <= 70 deg"});
      if (p.pitch && std::abs(*p.pitch) > 70.0)
        out.push_back({path + ".pitch", "|pitch| must be <= 70 deg"});
      const std::pair<const std::optional<double>*, const std::optional<double>*> pairs[] = {
          {&p.roll, &p.roll_rate}, {&p.pitch, &p.pitch_rate}, {&p.yaw, &p.yaw_rate}};
      const char* names[] = {"roll_rate", "pitch_rate", "yaw_rate"};
      for (int k = 0; k < 3; ++k) {
        if (pairs[k].second->has_value() && !pairs[k].first->has_value()) {
          out.push_back({path + "." + names[k], "a rate needs its angle at the same setpoint"});
        } else if (pairs[k].second->has_value() && std::abs(**pairs[k].second) > 1000.0) {
          out.push_back({path + "." + names[k], "must be at most 1000 deg/s"});
        }
      }
    }
  } else if (!s.profile.setpoints.empty()) {
    out.push_back({"profile.setpoints", "only profile type setpoints takes setpoints"});
  }
  if (!std::isfinite(s.wind.gust) || s.wind.gust > 20.0) {
    out.push_back({"wind.gust", "must be at most 20 m/s rms"});
  }
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(s.wind.mean[i]) || std::abs(s.wind.mean[i]) > 30.0) {
      out.push_back({"wind.mean", "components must be within ±30 m/s"});
      break;
    }
  }
  check_fields("earth", earth_fields(s.earth), out);
  check_fields("vehicle", vehicle_fields(s.vehicle), out);
  check_fields("vibration", vibration_fields(s.vibration), out);
  check_fields("imu", imu_fields(s.imu), out);
  check_fields("layout", layout_fields(s.layout), out);
  check_fields("clock", clock_fields(s.clock), out);
  for (int u = 0; u < kMaxImus; ++u) {
    const double r = s.clock.rate[u];
    if (!(r > 0.0) || !(s.rate >= 1.0)) continue;
    const double div = s.rate / r;
    if (r > s.rate || std::abs(div - std::round(div)) > 1e-9 * div) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "%g Hz must divide the scenario's rate %g Hz", r, s.rate);
      out.push_back({"clock.rate", buf});
      break;
    }
  }
  for (std::size_t i = 0; i < s.faults.size(); ++i) {
    for (const FieldIssue& e : validate_fault(s.faults[i], s.imus)) {
      out.push_back({"faults[" + std::to_string(i) + "]." + e.key, e.message});
    }
  }
  return out;
}

}  // namespace ftimu::sim
