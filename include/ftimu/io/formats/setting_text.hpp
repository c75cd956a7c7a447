// How the generated YAML and docs/CONFIG.md write a setting's value and its
// constraints (config_reference.hpp).
#pragma once

#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "ftimu/core/config/setting.hpp"
#include "ftimu/core/config/setting_checks.hpp"

namespace ftimu::io {

// A double that reads back as the same double, with ".0" on whole numbers so the
// file shows it is a real number ("3600.0", "0.002", "5e-05").
std::string real_text(double v);
// A string as a YAML plain scalar where that reads back as the same string, else quoted.
std::string yaml_string(std::string_view s);
// Wraps `text` into lines of at most `width` characters (words are not split).
std::vector<std::string> wrap_words(std::string_view text, std::size_t width);

// "a | b | c": the choices of an enum-valued key (a command line's error message
// lists them with ", ").
template <class E>
std::string choice_list(std::string_view separator = " | ") {
  std::string out;
  for (const auto& c : setting_choices(E{})) {
    if (!out.empty()) out += separator;
    out += c.name;
  }
  return out;
}

template <class T>
std::string value_text(const T& v) {
  if constexpr (std::is_same_v<T, bool>)
    return v ? "true" : "false";
  else if constexpr (std::is_enum_v<T>) {
    return to_string(v);
  } else if constexpr (std::is_floating_point_v<T>)
    return real_text(v);
  else if constexpr (std::is_integral_v<T>)
    return std::to_string(v);
  else if constexpr (std::is_same_v<T, std::string>)
    return yaml_string(v);
  else {  // a list of values
    std::string out = "[";
    for (const auto& x : v) {
      out += out.size() > 1 ? ", " : "";
      out += value_text(x);
    }
    return out + "]";
  }
}

// What a key admits: "> 0", "single | duplex", "true | false" ("" for any text).
template <class T>
std::string admitted_text(const SettingInfo& info) {
  if constexpr (std::is_enum_v<T>)
    return choice_list<T>();
  else if constexpr (std::is_same_v<T, bool>)
    return "true | false";
  else
    return range_text(info.range);
}

// The same with the unit before it: "s, > 0".
template <class T>
std::string constraint_text(const SettingInfo& info) {
  const std::string range = admitted_text<T>(info);
  if (info.unit.empty()) return range;
  return range.empty() ? std::string(info.unit) : std::string(info.unit) + ", " + range;
}

}  // namespace ftimu::io
