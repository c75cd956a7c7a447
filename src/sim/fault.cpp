// Fault injection: parsing, validation and the per-sample application.
#include "ftimu/sim/fault.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace ftimu::sim {

const char* to_string(FaultAxis a) {
  switch (a) {
    case FaultAxis::x:
      return "x";
    case FaultAxis::y:
      return "y";
    case FaultAxis::z:
      return "z";
    case FaultAxis::all:
      return "all";
  }
  return "?";
}

const char* to_string(FaultType t) {
  switch (t) {
    case FaultType::bias:
      return "bias";
    case FaultType::drift:
      return "drift";
    case FaultType::sawtooth:
      return "sawtooth";
    case FaultType::zero:
      return "zero";
    case FaultType::frozen:
      return "frozen";
    case FaultType::noise:
      return "noise";
    case FaultType::spikes:
      return "spikes";
    case FaultType::dropout:
      return "dropout";
    case FaultType::stall:
      return "stall";
  }
  return "?";
}

namespace {
template <typename E, std::size_t N>
std::optional<E> lookup(std::string_view s, const E (&all)[N]) {
  for (E e : all) {
    if (s == to_string(e)) return e;
  }
  return std::nullopt;
}
}  // namespace

std::string sensor_choices_text() {
  std::string out;
  for (std::size_t i = 0; i < kSensorNames.size(); ++i) {
    if (i > 0) out += i + 1 == kSensorNames.size() ? " or " : ", ";
    out += kSensorNames[i].name;
  }
  return out;
}
std::optional<FaultAxis> fault_axis_from_string(std::string_view s) {
  static constexpr FaultAxis all[] = {FaultAxis::x, FaultAxis::y, FaultAxis::z, FaultAxis::all};
  return lookup(s, all);
}
std::optional<FaultType> fault_type_from_string(std::string_view s) {
  static constexpr FaultType all[] = {FaultType::bias,   FaultType::drift,   FaultType::sawtooth,
                                      FaultType::zero,   FaultType::frozen,  FaultType::noise,
                                      FaultType::spikes, FaultType::dropout, FaultType::stall};
  return lookup(s, all);
}

bool is_link_fault(FaultType t) {
  return t == FaultType::dropout || t == FaultType::stall;
}

std::vector<FieldIssue> validate_fault(const FaultSpec& f, int imu_count) {
  std::vector<FieldIssue> out;
  auto bad = [&](const char* key, std::string msg) { out.push_back({key, std::move(msg)}); };
  if (f.imu < 1 || f.imu > imu_count) {
    bad("imu", "must be between 1 and " + std::to_string(imu_count) + " (the number of IMUs)");
  }
  if (is_link_fault(f.type) != (f.sensor == Sensor::kLink)) {
    bad("sensor",
        is_link_fault(f.type)
            ? std::string(to_string(f.type)) + " acts on the whole row: sensor must be link"
            : std::string("sensor link only takes type dropout or stall"));
  }
  if (!std::isfinite(f.t_start) || f.t_start < 0.0) bad("t", "must be a finite time >= 0 s");
  if (!(f.t_end > f.t_start)) bad("t_end", "must be later than t");
  if (!std::isfinite(f.value)) bad("value", "must be finite");
  switch (f.type) {
    case FaultType::sawtooth:
      if (!(f.period > 0.0) || !std::isfinite(f.period)) bad("period", "must be > 0 s");
      break;
    case FaultType::noise:
      if (!(f.value >= 1.0)) bad("value", "noise multiplies σ: must be >= 1");
      break;
    case FaultType::spikes:
      if (!(f.rate > 0.0) || !std::isfinite(f.rate)) bad("rate", "must be > 0 spikes per second");
      if (!(f.value > 0.0)) bad("value", "spike amplitude must be > 0");
      break;
    case FaultType::dropout: {
      const bool by_p = f.probability > 0.0;
      const bool by_period = f.period > 0.0;
      if (by_p == by_period) {
        bad("probability", "dropout needs either probability (0, 1] or period and duration");
      } else if (by_p && !(f.probability <= 1.0)) {
        bad("probability", "must be in (0, 1]");
      } else if (by_period && !(f.duration > 0.0 && f.duration <= f.period)) {
        bad("duration", "must be in (0, period]");
      }
      break;
    }
    default:
      break;
  }
  return out;
}

namespace {
double parse_number(std::string_view key, std::string_view v) {
  const std::string s(v);
  char* end = nullptr;
  const double d = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size()) {
    throw std::invalid_argument("--fault: " + std::string(key) + "=" + s + " is not a number");
  }
  return d;
}
}  // namespace

FaultSpec parse_fault(std::string_view text) {
  FaultSpec f;
  bool have_sensor = false, have_axis = false, have_type = false, have_imu = false, have_t = false;
  while (!text.empty()) {
    const std::size_t comma = text.find(',');
    const std::string_view item = text.substr(0, comma);
    text = comma == std::string_view::npos ? std::string_view() : text.substr(comma + 1);
    const std::size_t eq = item.find('=');
    if (eq == std::string_view::npos) {
      throw std::invalid_argument("--fault: '" + std::string(item) + "' is not key=value");
    }
    const std::string_view key = item.substr(0, eq), v = item.substr(eq + 1);
    const std::string k(key);
    if (key == "imu") {
      const double d = parse_number(key, v);
      if (d != std::floor(d)) throw std::invalid_argument("--fault: imu must be an integer");
      f.imu = static_cast<int>(d);
      have_imu = true;
    } else if (key == "sensor") {
      auto s = choice_value<Sensor>(v);
      if (!s) throw std::invalid_argument("--fault: sensor must be " + sensor_choices_text());
      f.sensor = *s;
      have_sensor = true;
    } else if (key == "axis") {
      auto a = fault_axis_from_string(v);
      if (!a) throw std::invalid_argument("--fault: axis must be x, y, z or all");
      f.axis = *a;
      have_axis = true;
    } else if (key == "type") {
      auto t = fault_type_from_string(v);
      if (!t) {
        throw std::invalid_argument(
            "--fault: type must be bias, drift, sawtooth, zero, frozen, noise, spikes, dropout "
            "or stall");
      }
      f.type = *t;
      have_type = true;
    } else if (key == "t") {
      f.t_start = parse_number(key, v);
      have_t = true;
    } else if (key == "t_end") {
      f.t_end = parse_number(key, v);
    } else if (key == "value") {
      f.value = parse_number(key, v);
    } else if (key == "period") {
      f.period = parse_number(key, v);
    } else if (key == "rate") {
      f.rate = parse_number(key, v);
    } else if (key == "probability") {
      f.probability = parse_number(key, v);
    } else if (key == "duration") {
      f.duration = parse_number(key, v);
    } else {
      throw std::invalid_argument("--fault: unknown key '" + k +
                                  "' (imu, sensor, axis, type, t, t_end, value, period, rate, "
                                  "probability, duration)");
    }
  }
  if (!have_imu || !have_type || !have_t) {
    throw std::invalid_argument("--fault: imu, type and t are required");
  }
  if (is_link_fault(f.type)) {
    if (!have_sensor) f.sensor = Sensor::kLink;
  } else if (!have_sensor || !have_axis) {
    throw std::invalid_argument("--fault: sensor and axis are required for type " +
                                std::string(to_string(f.type)));
  }
  return f;
}

std::string format_fault(const FaultSpec& f) {
  char buf[512];
  std::string s = "imu=" + std::to_string(f.imu) + ",sensor=" + to_string(f.sensor);
  if (!is_link_fault(f.type)) s += std::string(",axis=") + to_string(f.axis);
  s += std::string(",type=") + to_string(f.type);
  std::snprintf(buf, sizeof buf, ",t=%.17g", f.t_start);
  s += buf;
  auto add = [&](const char* key, double v) {
    std::snprintf(buf, sizeof buf, ",%s=%.17g", key, v);
    s += buf;
  };
  if (std::isfinite(f.t_end)) add("t_end", f.t_end);
  if (f.value != 0.0) add("value", f.value);
  if (f.period != 0.0) add("period", f.period);
  if (f.rate != 0.0) add("rate", f.rate);
  if (f.probability != 0.0) add("probability", f.probability);
  if (f.duration != 0.0) add("duration", f.duration);
  return s;
}

FaultInjector::FaultInjector(const std::vector<FaultSpec>& faults, int unit, std::uint64_t seed,
                             double gravity, double field_norm, double rate_hz, double accel_sigma,
                             double gyro_sigma, double mag_sigma)
    : spike_probability_scale_(1.0 / rate_hz) {
  for (std::size_t i = 0; i < faults.size(); ++i) {
    const FaultSpec& f = faults[i];
    if (f.imu - 1 != unit) continue;
    Active a{f,
             seconds_to_ns(f.t_start),
             std::isfinite(f.t_end) ? seconds_to_ns(f.t_end) : INT64_MAX,
             f.period > 0.0 ? std::max<std::int64_t>(1, seconds_to_ns(f.period)) : 0,
             f.sensor == Sensor::kAccel ? gravity
             : f.sensor == Sensor::kMag ? field_norm
                                        : 1.0,
             f.sensor == Sensor::kAccel  ? accel_sigma
             : f.sensor == Sensor::kGyro ? gyro_sigma
                                         : mag_sigma,
             Rng(mix_seed(seed, kStreamFault + i)),
             false,
             Vec3::Zero()};
    active_.push_back(std::move(a));
  }
}

bool FaultInjector::apply(ImuSample& s) {
  const Vec3 raw_mag = s.mag;
  const bool raw_mag_valid = s.mag_valid;
  bool present = true;
  for (Active& a : active_) {
    if (s.t_ns < a.start_ns || s.t_ns >= a.end_ns) continue;
    const FaultSpec& f = a.spec;
    const double elapsed = ns_to_seconds(s.t_ns - a.start_ns);
    if (f.type == FaultType::stall) {
      present = false;
      continue;
    }
    if (f.type == FaultType::dropout) {
      // Draw on every row of the window so the pattern depends on the seed only.
      const double u = a.rng.uniform();
      if (f.probability > 0.0 ? u < f.probability
                              : (s.t_ns - a.start_ns) % a.period_ns < seconds_to_ns(f.duration)) {
        present = false;
      }
      continue;
    }
    Vec3& v = f.sensor == Sensor::kAccel ? s.accel : f.sensor == Sensor::kGyro ? s.gyro : s.mag;
    if (f.type == FaultType::frozen && !a.captured) {
      // The value at the fault time; a magnetometer between its samples holds its last one.
      a.held = (f.sensor != Sensor::kMag || s.mag_valid) ? v : last_mag_;
      a.captured = true;
    }
    if (f.sensor == Sensor::kMag && !s.mag_valid) continue;  // no new sample to corrupt
    const int lo = f.axis == FaultAxis::all ? 0 : static_cast<int>(f.axis);
    const int hi = f.axis == FaultAxis::all ? 2 : lo;
    for (int i = lo; i <= hi; ++i) {
      switch (f.type) {
        case FaultType::bias:
          v[i] += f.value * a.scale;
          break;
        case FaultType::drift:
          v[i] += f.value * a.scale * elapsed;
          break;
        case FaultType::sawtooth:
          v[i] += f.value * a.scale * ns_to_seconds((s.t_ns - a.start_ns) % a.period_ns);
          break;
        case FaultType::zero:
          v[i] = 0.0;
          break;
        case FaultType::frozen:
          v[i] = a.held[i];
          break;
        case FaultType::noise:
          v[i] += a.sigma * std::sqrt(f.value * f.value - 1.0) * a.rng.normal();
          break;
        case FaultType::spikes: {
          const double u = a.rng.uniform(), sign = a.rng.uniform() < 0.5 ? -1.0 : 1.0;
          if (u < f.rate * spike_probability_scale_) v[i] += sign * f.value * a.scale;
          break;
        }
        default:
          break;
      }
    }
  }
  if (raw_mag_valid) last_mag_ = raw_mag;
  return present;
}

}  // namespace ftimu::sim
