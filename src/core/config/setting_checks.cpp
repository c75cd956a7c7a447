#include "ftimu/core/config/setting_checks.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace ftimu {

std::string shortest_number(double v) {
  char buf[32];
  for (int precision = 6; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, v);
    if (std::strtod(buf, nullptr) == v || std::isnan(v)) break;
  }
  return buf;
}

namespace {

// Bounds of angle ranges read "pi", as the rows write them.
std::string bound_text(double v) {
  if (v == kSettingPi) return "pi";
  if (v == -kSettingPi) return "-pi";
  // Whole bounds in full: a baud rate of 12000000, not 1.2e+07.
  if (v == std::floor(v) && std::fabs(v) < 1e15) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.0f", v);
    return buf;
  }
  return shortest_number(v);
}

bool inside(const SettingRange& r, double v) {
  switch (r.kind) {
    case SettingRange::Kind::kAny:
      return true;
    case SettingRange::Kind::kPositive:
      return v > 0.0 && std::isfinite(v);
    case SettingRange::Kind::kNonNegative:
      return v >= 0.0 && std::isfinite(v);
    case SettingRange::Kind::kInterval:
      return (r.lo_open ? v > r.lo : v >= r.lo) && v <= r.hi;
  }
  return false;
}

}  // namespace

std::string range_text(const SettingRange& r) {
  switch (r.kind) {
    case SettingRange::Kind::kAny:
      return "";
    case SettingRange::Kind::kPositive:
      return "> 0";
    case SettingRange::Kind::kNonNegative:
      return ">= 0";
    case SettingRange::Kind::kInterval: {
      // Appended piece by piece: GCC 12 at -O3 warns (-Wrestrict, a false positive)
      // on "literal" + temporary std::string.
      std::string out(r.lo_open ? "(" : "[");
      out += bound_text(r.lo);
      out += ", ";
      out += bound_text(r.hi);
      out += "]";
      return out;
    }
  }
  return "";
}

void check_range(std::vector<ConfigIssue>& out, const std::string& key, const SettingInfo& info,
                 double v) {
  // Written as "!(inside)": NaN compares false with everything and is always out.
  if (inside(info.range, v)) return;
  std::string what;
  if (info.range.kind == SettingRange::Kind::kInterval) {
    what = "must be in ";
    what += range_text(info.range);
    // The unit tells a typo from a unit mistake (g instead of m/s^2, ms instead of s).
    if (!info.unit.empty() && info.unit != "1") {
      what += " ";
      what += info.unit;
    }
  } else {
    what = "must be ";
    what += range_text(info.range);
    what += " and finite";
  }
  out.push_back({key, what + ", got " + shortest_number(v)});
}

void check_rules(std::vector<ConfigIssue>& out, const std::string& prefix,
                 const std::vector<std::pair<std::string, double>>& numbers,
                 std::span<const SettingRule> rules) {
  auto value = [&](std::string_view key, double& v) {
    for (const auto& [k, x] : numbers)
      if (k == key) {
        v = x;
        return true;
      }
    return false;
  };
  for (const SettingRule& r : rules) {
    double a = 0.0, b = 0.0;
    // A rule naming a key no row declares is a typo in the rule table: say so
    // rather than pass silently.
    if (!value(r.key, a) || !value(r.other, b)) {
      out.push_back({prefix + std::string(r.key),
                     std::string("internal error: rule against unknown key ").append(r.other)});
      continue;
    }
    // NaN passes here: the range check of the key has reported it already.
    const bool broken = r.relation == SettingRule::Relation::kNotAbove ? a > b : a <= b;
    if (!broken) continue;
    const char* verb =
        r.relation == SettingRule::Relation::kNotAbove ? "must be <= " : "must exceed ";
    out.push_back({prefix + std::string(r.key), verb + prefix + std::string(r.other) + " (" +
                                                    shortest_number(b) + "), got " +
                                                    shortest_number(a)});
  }
}

}  // namespace ftimu
