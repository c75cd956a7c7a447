// One declaration per tunable (issue 22): every configuration struct declares its
// fields through a list macro whose rows carry key, type, default, unit, range,
// reload behaviour and meaning together:
//
//   #define FTIMU_LINK_FDIR_SETTINGS(X) X(double, timeout, "s", kPositive, kLive,
//                                           "no sample this long: fault", 0.05)
//   struct LinkFdirConfig { FTIMU_LINK_FDIR_SETTINGS(FTIMU_SETTING_FIELD) };
//   FTIMU_SETTINGS(LinkFdirConfig, FTIMU_LINK_FDIR_SETTINGS)
//
// The first line declares `double timeout = 0.05;` (the field the voter reads);
// the second defines visit_settings(), the walk over the rows from which the range checks
// (setting_checks.hpp), the YAML binding (io/config_loader.cpp), the reload diff
// (setting_diff.hpp), the shipped config/*.yaml and docs/CONFIG.md
// (io/config_reference.cpp) all come. Rules between keys (hysteresis pairs, the
// two link timeouts) are data too, beside the validate() of their section
// (SettingRule below). Why: one threshold used to take seven edits (field, default,
// validate, bind, YAML, defaults test, reload diff) that nothing kept in step.
//
// A row is X(type, name, unit, range, flags, meaning, default...): the default may
// be left out (a nested section or a list starts from its own defaults). A field
// whose type has visit_settings() is a nested section; a std::vector of such a
// type is a YAML sequence of mappings.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace ftimu {

// One validation problem: dotted key path (e.g. "filter.unscented.alpha") and what is
// wrong. The YAML layer adds file:line:col.
struct ConfigIssue {
  std::string key;
  std::string message;
  bool operator==(const ConfigIssue&) const = default;
};

// pi as rotation.hpp's kPi, for ranges of angles (without pulling in Eigen).
inline constexpr double kSettingPi = 3.14159265358979323846;

// Admissible values of a number. Every check is written as "!(inside)", so NaN is
// always out; kPositive and kNonNegative also refuse infinity.
struct SettingRange {
  enum class Kind : std::uint8_t { kAny, kPositive, kNonNegative, kInterval };
  Kind kind = Kind::kAny;
  double lo = 0.0;
  double hi = 0.0;
  bool lo_open = false;  // (lo, ...] instead of [lo, ...]
};

inline constexpr SettingRange kAnyValue{};
inline constexpr SettingRange kPositive{SettingRange::Kind::kPositive};
inline constexpr SettingRange kNonNegative{SettingRange::Kind::kNonNegative};
constexpr SettingRange in_closed(double lo, double hi) {
  return {SettingRange::Kind::kInterval, lo, hi, false};
}
constexpr SettingRange in_left_open(double lo, double hi) {
  return {SettingRange::Kind::kInterval, lo, hi, true};
}

// Whether a SIGHUP reload applies the key to the running daemon (kLive) or only
// names it and waits for a restart (kRestart); kRequired: no built-in default.
enum SettingFlags : std::uint8_t { kLive = 0, kRestart = 1, kRequired = 2 };

struct SettingInfo {
  std::string_view key;      // YAML key inside the enclosing mapping
  std::string_view unit;     // "s", "m/s^2", "1" (dimensionless), "" (none: text, section)
  SettingRange range;        // numbers; a list of numbers: each element
  std::uint8_t flags;        // SettingFlags
  std::string_view meaning;  // what it does and why its default (docs and YAML comments)

  constexpr bool live() const { return (flags & kRestart) == 0; }
  constexpr bool required() const { return (flags & kRequired) != 0; }
};

// A relation between two numeric keys of one section (or of the whole file), that
// no range of a single row can say: a hysteresis pair, a min/max pair. Declared as
// data beside the section's rows so that docs/CONFIG.md lists them.
struct SettingRule {
  enum class Relation : std::uint8_t { kNotAbove, kAbove };
  std::string_view key;    // the key the issue is reported at
  Relation relation;       // key <= other, or key > other
  std::string_view other;  // the bound
  std::string_view why;    // one line for the reference
};

// One allowed spelling of an enum-valued key; each enum provides
// `constexpr std::span<const SettingChoice<E>> setting_choices(E)` (found by ADL).
// The same table is an enum's name table wherever it is printed or parsed (a
// command line, a log line), not only in YAML, so that a name is spelled once.
// `name` is always a string literal, so its data() ends in '\0' (to_string).
template <class E>
struct SettingChoice {
  std::string_view name;
  E value;
};

// An enum with a name table.
template <class E>
concept NamedEnum = std::is_enum_v<E> && requires(E e) {
  setting_choices(e);
};

// The name of `value` in its enum's table ("triplex-ukf", "gyro"), "?" for a value
// the table lacks; a C string, for the printf-style formatting of the tools and logs.
template <NamedEnum E>
constexpr const char* to_string(E value) {
  for (const SettingChoice<E>& c : setting_choices(E{}))
    if (c.value == value) return c.name.data();
  return "?";
}

// The value named `name`, or none: the caller's error says where the name came from.
template <NamedEnum E>
constexpr std::optional<E> choice_value(std::string_view name) {
  for (const SettingChoice<E>& c : setting_choices(E{}))
    if (c.name == name) return c.value;
  return std::nullopt;
}

template <class T>
concept SettingSection = requires(T& t) {
  visit_settings([](auto&&...) {}, t);
};

template <class T>
struct is_section_list : std::false_type {};
template <class T>
requires SettingSection<T>
struct is_section_list<std::vector<T>> : std::true_type {
};

// One row: a visitor `v` sees v.leaf(info, fields...) for values,
// v.section(info, visit, parts...) for nested mappings (visit(w, parts...) walks the
// part's rows with visitor w) and v.list(info, vectors...) for sequences of mappings.
// Several objects walk together (a diff compares two configurations field by field).
template <class V, class F, class... Rest>
constexpr void visit_setting(V&& v, const SettingInfo& info, F& first, Rest&... rest) {
  using T = std::remove_const_t<F>;
  if constexpr (SettingSection<T>)
    v.section(
        info, [](auto&& w, auto&... parts) { visit_settings(w, parts...); }, first, rest...);
  else if constexpr (is_section_list<T>::value)
    v.list(info, first, rest...);
  else
    v.leaf(info, first, rest...);
}

}  // namespace ftimu

// A struct's field from its row.
#define FTIMU_SETTING_FIELD(type, name, unit, range, flags, meaning, ...) \
  type name __VA_OPT__(= __VA_ARGS__);
// A field of a part struct whose defaults depend on where it is used (the three
// sensor automata of FdirConfig share SensorFdirConfig).
#define FTIMU_SETTING_ZERO_FIELD(type, name, unit, range, flags, meaning, ...) type name{};
// Sets a part's field to its row's default (`part` is the object being filled).
#define FTIMU_SETTING_DEFAULT(type, name, unit, range, flags, meaning, ...) part.name = __VA_ARGS__;
// One row of visit_settings (`v` the visitor, `s...` the objects).
#define FTIMU_SETTING_VISIT(type, name, unit, range, flags, meaning, ...) \
  ::ftimu::visit_setting(v, ::ftimu::SettingInfo{#name, unit, range, flags, meaning}, s.name...);

// visit_settings(v, objects...) for `Struct`, from its rows.
#define FTIMU_SETTINGS(Struct, LIST)                                                             \
  template <class V, class... S>                                                                 \
  requires(std::is_same_v<std::remove_const_t<S>, Struct> && ...) constexpr void visit_settings( \
      V&& v, S&... s) {                                                                          \
    LIST(FTIMU_SETTING_VISIT)                                                                    \
  }
