// YAML reader and writer of simulator scenarios.
#include "ftimu/io/sim/sim_scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

namespace ftimu::io {
namespace {

using sim::ParamField;

std::string join_lines(const std::vector<std::string>& errors) {
  std::string s;
  for (const auto& e : errors) s += (s.empty() ? "" : "\n") + e;
  return s;
}

// Walks the YAML tree, fills the scenario and keeps the position of every key
// so that validation problems found later can still be reported at file:line:col.
class Reader {
 public:
  // A fault or setpoint is one item ("faults[2]"); any other key is its own.
  static std::string item_of(const std::string& path) {
    for (const char* list : {"faults[", "profile.setpoints["}) {
      if (path.rfind(list, 0) == 0) return path.substr(0, path.find(']') + 1);
    }
    return path;
  }

  Reader(std::string name, sim::Scenario& s) : name_(std::move(name)), s_(s) {}

  void read_root(const YAML::Node& root) {
    if (!root || root.IsNull()) return;  // an empty file: all defaults
    if (!root.IsMap()) return error(root.Mark(), "", "the scenario must be a YAML mapping");
    marks_[""] = root.Mark();
    for (const auto& kv : root) {
      const std::string key = key_of(kv.first);
      const YAML::Node& v = kv.second;
      marks_[key] = kv.first.Mark();
      if (key == "seed") {
        read_seed(v);
      } else if (key == "imus") {
        read_int(v, key, s_.imus);
      } else if (key == "rate") {
        read_double(v, key, s_.rate);
      } else if (key == "duration") {
        read_double(v, key, s_.duration);
        if (s_.duration <= 0.0) error(v.Mark(), key, "must be > 0 s");
      } else if (key == "profile") {
        read_profile(v);
      } else if (key == "earth") {
        read_fields(v, key, sim::earth_fields(s_.earth));
      } else if (key == "vehicle") {
        read_fields(v, key, sim::vehicle_fields(s_.vehicle));
      } else if (key == "vibration") {
        read_fields(v, key, sim::vibration_fields(s_.vibration));
      } else if (key == "imu") {
        read_fields(v, key, sim::imu_fields(s_.imu));
      } else if (key == "layout") {
        read_fields(v, key, sim::layout_fields(s_.layout));
      } else if (key == "clock") {
        read_fields(v, key, sim::clock_fields(s_.clock));
      } else if (key == "wind") {
        read_wind(v);
      } else if (key == "faults") {
        read_faults(v);
      } else {
        unknown(kv.first, "",
                "seed, imus, rate, duration, profile, earth, vehicle, wind, "
                "vibration, imu, layout, clock, faults");
      }
    }
  }

  // Problems found by sim::validate, placed at the key they name (or its parent).
  // Skipped where the same key, or the same fault or setpoint, already failed to
  // parse: its value is a default then, and a second message would only confuse.
  void report(const std::vector<sim::ScenarioIssue>& issues) {
    for (const auto& i : issues) {
      if (failed_.count(item_of(i.path))) continue;
      std::string p = i.path;
      while (!p.empty() && !marks_.count(p)) {
        const std::size_t cut = p.find_last_of(".[");
        p = cut == std::string::npos ? "" : p.substr(0, cut);
      }
      auto it = marks_.find(p);
      error(it != marks_.end() ? it->second : YAML::Mark::null_mark(), i.path, i.message);
    }
  }

  void error(const YAML::Mark& m, const std::string& path, const std::string& msg) {
    failed_.insert(item_of(path));
    // Built with append(): GCC 12 warns falsely (-Wrestrict) on chained operator+.
    std::string e;
    e.append(name_);
    if (m.line >= 0) {
      e.append(":").append(std::to_string(m.line + 1));
      e.append(":").append(std::to_string(m.column + 1));
    }
    e.append(": ");
    if (!path.empty()) e.append(path).append(": ");
    e.append(msg);
    errors_.push_back(std::move(e));
  }
  const std::vector<std::string>& errors() const { return errors_; }

 private:
  std::string key_of(const YAML::Node& k) { return k.IsScalar() ? k.Scalar() : std::string("?"); }

  void unknown(const YAML::Node& k, const std::string& parent, const std::string& known) {
    const std::string path = parent.empty() ? key_of(k) : parent + "." + key_of(k);
    error(k.Mark(), path, "unknown key (known: " + known + ")");
  }

  bool read_double(const YAML::Node& v, const std::string& path, double& out) {
    if (!v.IsScalar()) {
      error(v.Mark(), path, "expected a number");
      return false;
    }
    const std::string& text = v.Scalar();
    char* end = nullptr;
    const double d = std::strtod(text.c_str(), &end);
    if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(d)) {
      error(v.Mark(), path, "expected a finite number, got '" + text + "'");
      return false;
    }
    out = d;
    return true;
  }

  void read_int(const YAML::Node& v, const std::string& path, int& out) {
    double d = 0.0;
    if (!read_double(v, path, d)) return;
    if (d != std::floor(d) || std::abs(d) > 1e9)
      return error(v.Mark(), path, "expected an integer");
    out = static_cast<int>(d);
  }

  void read_seed(const YAML::Node& v) {
    if (!v.IsScalar()) return error(v.Mark(), "seed", "expected a non-negative integer");
    const std::string& text = v.Scalar();
    char* end = nullptr;
    errno = 0;
    const unsigned long long u = std::strtoull(text.c_str(), &end, 10);
    if (text.empty() || text[0] == '-' || end != text.c_str() + text.size() || errno == ERANGE) {
      return error(v.Mark(), "seed", "expected a non-negative 64-bit integer, got '" + text + "'");
    }
    s_.seed = u;
  }

  bool read_string(const YAML::Node& v, const std::string& path, std::string& out) {
    if (!v.IsScalar()) {
      error(v.Mark(), path, "expected a string");
      return false;
    }
    out = v.Scalar();
    return true;
  }

  bool expect_map(const YAML::Node& v, const std::string& path) {
    if (v.IsMap()) return true;
    error(v.Mark(), path, "expected a mapping (key: value lines)");
    return false;
  }

  void read_fields(const YAML::Node& v, const std::string& section,
                   std::vector<ParamField> fields) {
    if (!expect_map(v, section)) return;
    std::string known;
    for (const auto& f : fields) known += (known.empty() ? "" : ", ") + std::string(f.name);
    for (const auto& kv : v) {
      const std::string key = key_of(kv.first);
      const std::string path = section + "." + key;
      marks_[path] = kv.first.Mark();
      const ParamField* field = nullptr;
      for (const auto& f : fields) {
        if (key == f.name) field = &f;
      }
      if (!field) {
        unknown(kv.first, section, known);
        continue;
      }
      if (field->count == 1) {
        read_double(kv.second, path, *field->value);
      } else {
        read_vec(kv.second, path, field->value, field->count);
      }
    }
  }

  void read_vec(const YAML::Node& v, const std::string& path, double* out, int n) {
    if (!v.IsSequence() || static_cast<int>(v.size()) != n) {
      return error(v.Mark(), path, "expected a list of " + std::to_string(n) + " numbers");
    }
    for (int i = 0; i < n; ++i) read_double(v[static_cast<std::size_t>(i)], path, out[i]);
  }

  void read_profile(const YAML::Node& v) {
    if (v.IsScalar()) return read_profile_type(v);  // `profile: paper` shorthand
    if (!expect_map(v, "profile")) return;
    for (const auto& kv : v) {
      const std::string key = key_of(kv.first);
      marks_["profile." + key] = kv.first.Mark();
      if (key == "type") {
        read_profile_type(kv.second);
      } else if (key == "jitter") {
        if (read_double(kv.second, "profile.jitter", s_.profile.jitter_deg) &&
            s_.profile.jitter_deg < 0.0) {
          error(kv.second.Mark(), "profile.jitter", "must be >= 0 deg rms");
        }
      } else if (key == "ground_time") {
        if (read_double(kv.second, "profile.ground_time", s_.profile.ground_time) &&
            s_.profile.ground_time < 0.0) {
          error(kv.second.Mark(), "profile.ground_time", "must be >= 0 s");
        }
      } else if (key == "setpoints") {
        read_setpoints(kv.second);
      } else {
        unknown(kv.first, "profile", "type, jitter, ground_time, setpoints");
      }
    }
  }

  void read_profile_type(const YAML::Node& v) {
    std::string name;
    if (!read_string(v, "profile.type", name)) return;
    auto k = sim::profile_kind_from_string(name);
    if (!k)
      return error(v.Mark(), "profile.type",
                   "'" + name + "' is not paper, aggressive, hover or setpoints");
    s_.profile.kind = *k;
  }

  void read_setpoints(const YAML::Node& v) {
    if (!v.IsSequence())
      return error(v.Mark(), "profile.setpoints", "expected a list of setpoints");
    s_.profile.setpoints.clear();
    for (std::size_t i = 0; i < v.size(); ++i) {
      const std::string path = "profile.setpoints[" + std::to_string(i) + "]";
      const YAML::Node& n = v[i];
      marks_[path] = n.Mark();
      sim::Setpoint sp;
      if (!expect_map(n, path)) continue;
      bool have_t = false;
      for (const auto& kv : n) {
        const std::string key = key_of(kv.first);
        const std::string p = path + "." + key;
        marks_[p] = kv.first.Mark();
        std::optional<double>* slot = key == "roll"         ? &sp.roll
                                      : key == "pitch"      ? &sp.pitch
                                      : key == "yaw"        ? &sp.yaw
                                      : key == "roll_rate"  ? &sp.roll_rate
                                      : key == "pitch_rate" ? &sp.pitch_rate
                                      : key == "yaw_rate"   ? &sp.yaw_rate
                                                            : nullptr;
        double d = 0.0;
        if (key == "t") {
          have_t = read_double(kv.second, p, sp.t);
        } else if (slot) {
          if (read_double(kv.second, p, d)) *slot = d;
        } else {
          unknown(kv.first, path, "t, roll, pitch, yaw, roll_rate, pitch_rate, yaw_rate");
        }
      }
      if (!have_t && n.IsMap() && !n["t"]) error(n.Mark(), path, "missing key t");
      s_.profile.setpoints.push_back(sp);
    }
  }

  void read_wind(const YAML::Node& v) {
    if (!expect_map(v, "wind")) return;
    for (const auto& kv : v) {
      const std::string key = key_of(kv.first);
      marks_["wind." + key] = kv.first.Mark();
      if (key == "mean") {
        read_vec(kv.second, "wind.mean", s_.wind.mean.data(), 3);
      } else if (key == "gust") {
        if (read_double(kv.second, "wind.gust", s_.wind.gust) && s_.wind.gust < 0.0) {
          error(kv.second.Mark(), "wind.gust", "must be >= 0 m/s rms");
        }
      } else {
        unknown(kv.first, "wind", "mean, gust");
      }
    }
  }

  void read_faults(const YAML::Node& v) {
    if (!v.IsSequence()) return error(v.Mark(), "faults", "expected a list of faults");
    s_.faults.clear();
    for (std::size_t i = 0; i < v.size(); ++i) {
      const std::string path = "faults[" + std::to_string(i) + "]";
      const YAML::Node& n = v[i];
      marks_[path] = n.Mark();
      sim::FaultSpec f;
      if (!expect_map(n, path)) continue;
      bool have_sensor = false, have_axis = false, have_type = false, have_imu = false,
           have_t = false;
      for (const auto& kv : n) {
        const std::string key = key_of(kv.first);
        const std::string p = path + "." + key;
        marks_[p] = kv.first.Mark();
        const YAML::Node& val = kv.second;
        std::string text;
        if (key == "imu") {
          have_imu = true;
          read_int(val, p, f.imu);
        } else if (key == "sensor") {
          have_sensor = true;
          if (read_string(val, p, text)) {
            auto e = choice_value<Sensor>(text);
            if (e)
              f.sensor = *e;
            else
              error(val.Mark(), p, "'" + text + "' is not " + sim::sensor_choices_text());
          }
        } else if (key == "axis") {
          have_axis = true;
          if (read_string(val, p, text)) {
            auto e = sim::fault_axis_from_string(text);
            if (e)
              f.axis = *e;
            else
              error(val.Mark(), p, "'" + text + "' is not x, y, z or all");
          }
        } else if (key == "type") {
          have_type = true;
          if (read_string(val, p, text)) {
            auto e = sim::fault_type_from_string(text);
            if (e)
              f.type = *e;
            else
              error(val.Mark(), p,
                    "'" + text +
                        "' is not bias, drift, sawtooth, zero, frozen, "
                        "noise, spikes, dropout or stall");
          }
        } else if (key == "t") {
          have_t = true;
          read_double(val, p, f.t_start);
        } else if (key == "t_end") {
          read_double(val, p, f.t_end);
        } else if (key == "value") {
          read_double(val, p, f.value);
        } else if (key == "period") {
          read_double(val, p, f.period);
        } else if (key == "rate") {
          read_double(val, p, f.rate);
        } else if (key == "probability") {
          read_double(val, p, f.probability);
        } else if (key == "duration") {
          read_double(val, p, f.duration);
        } else {
          unknown(kv.first, path,
                  "imu, sensor, axis, type, t, t_end, value, period, rate, "
                  "probability, duration");
        }
      }
      if (!have_imu) error(n.Mark(), path, "missing key imu");
      if (!have_type) error(n.Mark(), path, "missing key type");
      if (!have_t) error(n.Mark(), path, "missing key t");
      if (have_type && sim::is_link_fault(f.type)) {
        if (!have_sensor) f.sensor = Sensor::kLink;
      } else if (have_type) {
        if (!have_sensor) error(n.Mark(), path, "missing key sensor");
        if (!have_axis) error(n.Mark(), path, "missing key axis");
      }
      s_.faults.push_back(f);
    }
  }

  std::string name_;
  sim::Scenario& s_;
  std::vector<std::string> errors_;
  std::map<std::string, YAML::Mark> marks_;
  std::set<std::string> failed_;  // item_of() of every path with a parse error
};

// Shortest text that reads back as the same double (YAML readers use strtod too).
std::string num(double v) {
  char buf[40];
  for (int prec = 6; prec <= 17; ++prec) {
    std::snprintf(buf, sizeof buf, "%.*g", prec, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

void write_fields(std::ostringstream& o, const char* section, std::vector<ParamField> fields) {
  o << section << ":\n";
  for (const auto& f : fields) {
    o << "  " << f.name << ": ";
    if (f.count == 1) {
      o << num(*f.value);
    } else {
      o << "[" << num(f.value[0]) << ", " << num(f.value[1]) << ", " << num(f.value[2]) << "]";
    }
    o << "  # " << f.unit << "\n";
  }
}

}  // namespace

ScenarioError::ScenarioError(std::vector<std::string> errors)
    : std::runtime_error(join_lines(errors)), errors_(std::move(errors)) {}

sim::Scenario parse_sim_scenario(const std::string& text, const std::string& name,
                                 const sim::Scenario& base) {
  sim::Scenario s = base;
  Reader r(name, s);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    r.error(e.mark, "", "not valid YAML: " + e.msg);
    throw ScenarioError(r.errors());
  }
  r.read_root(root);
  r.report(sim::validate(s));
  if (!r.errors().empty()) throw ScenarioError(r.errors());
  return s;
}

sim::Scenario parse_sim_scenario(const std::string& text, const std::string& name) {
  return parse_sim_scenario(text, name, sim::Scenario{});
}

sim::Scenario load_sim_scenario(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScenarioError({path + ": cannot read the file"});
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_sim_scenario(ss.str(), path);
}

std::string sim_scenario_to_yaml(const sim::Scenario& in) {
  sim::Scenario s = in;  // the field tables take non-const pointers
  std::ostringstream o;
  o << "# ftimu-sim scenario, every value resolved: `ftimu-sim --scenario THIS_FILE` gives the\n"
       "# same files again. Units: see docs/SIMULATOR.md.\n";
  o << "seed: " << s.seed << "\n";
  o << "imus: " << s.imus << "\n";
  o << "rate: " << num(s.rate) << "  # Hz\n";
  o << "duration: " << num(s.duration) << "  # s\n";
  o << "profile:\n  type: " << sim::to_string(s.profile.kind) << "\n";
  o << "  jitter: " << num(s.profile.jitter_deg) << "  # deg rms\n";
  o << "  ground_time: " << num(s.profile.ground_time) << "  # s standing before take-off\n";
  if (!s.profile.setpoints.empty()) {
    o << "  setpoints:  # deg, deg/s\n";
    for (const auto& p : s.profile.setpoints) {
      o << "    - {t: " << num(p.t);
      auto opt = [&](const char* k, const std::optional<double>& v) {
        if (v) o << ", " << k << ": " << num(*v);
      };
      opt("roll", p.roll);
      opt("pitch", p.pitch);
      opt("yaw", p.yaw);
      opt("roll_rate", p.roll_rate);
      opt("pitch_rate", p.pitch_rate);
      opt("yaw_rate", p.yaw_rate);
      o << "}\n";
    }
  }
  write_fields(o, "earth", sim::earth_fields(s.earth));
  write_fields(o, "vehicle", sim::vehicle_fields(s.vehicle));
  o << "wind:\n  mean: [" << num(s.wind.mean.x()) << ", " << num(s.wind.mean.y()) << ", "
    << num(s.wind.mean.z()) << "]  # m/s NED\n  gust: " << num(s.wind.gust) << "  # m/s rms\n";
  write_fields(o, "vibration", sim::vibration_fields(s.vibration));
  write_fields(o, "imu", sim::imu_fields(s.imu));
  write_fields(o, "layout", sim::layout_fields(s.layout));
  write_fields(o, "clock", sim::clock_fields(s.clock));
  if (s.faults.empty()) {
    o << "faults: []\n";
  } else {
    o << "faults:  # accel in g, gyro in rad/s, mag in |M_E|; slopes per s\n";
    for (const auto& f : s.faults) {
      o << "  - {imu: " << f.imu << ", sensor: " << to_string(f.sensor);
      if (!sim::is_link_fault(f.type)) o << ", axis: " << sim::to_string(f.axis);
      o << ", type: " << sim::to_string(f.type) << ", t: " << num(f.t_start);
      if (std::isfinite(f.t_end)) o << ", t_end: " << num(f.t_end);
      if (f.value != 0.0) o << ", value: " << num(f.value);
      if (f.period != 0.0) o << ", period: " << num(f.period);
      if (f.rate != 0.0) o << ", rate: " << num(f.rate);
      if (f.probability != 0.0) o << ", probability: " << num(f.probability);
      if (f.duration != 0.0) o << ", duration: " << num(f.duration);
      o << "}\n";
    }
  }
  return o.str();
}

}  // namespace ftimu::io
