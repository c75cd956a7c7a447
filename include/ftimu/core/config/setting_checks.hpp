// Validation from the rows of setting.hpp: every number against its row's range,
// then the rules between keys of one section. Pure: no I/O.
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "ftimu/core/config/setting.hpp"

namespace ftimu {

// Shortest text that reads back as the same double, so "got 0.05" quotes the user.
std::string shortest_number(double v);
// "> 0", ">= 0", "(0, pi]", "" (any): how the reference and the messages write a range.
std::string range_text(const SettingRange& range);
// Appends an issue at `key` if `v` is outside `info`'s range.
void check_range(std::vector<ConfigIssue>& out, const std::string& key, const SettingInfo& info,
                 double v);
// Appends an issue for every rule that `numbers` (key path -> value, paths without
// `prefix`) break; keys in messages start with `prefix` ("fdir." or "").
void check_rules(std::vector<ConfigIssue>& out, const std::string& prefix,
                 const std::vector<std::pair<std::string, double>>& numbers,
                 std::span<const SettingRule> rules);

namespace detail {

template <class T>
struct is_number_list : std::false_type {};
template <class T>
requires(std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) struct is_number_list<std::vector<T>>
    : std::true_type {
};

template <class T>
constexpr bool is_number = std::is_arithmetic_v<T> && !std::is_same_v<T, bool>;

// The range of every number (and of every element of a list of numbers).
struct RangeVisitor {
  std::vector<ConfigIssue>& out;
  std::string path;  // "" or "fdir.accel."

  template <class T>
  void leaf(const SettingInfo& info, const T& v) {
    const std::string key = path + std::string(info.key);
    if constexpr (is_number<T>)
      check_range(out, key, info, static_cast<double>(v));
    else if constexpr (is_number_list<T>::value)
      for (const auto& x : v) check_range(out, key, info, static_cast<double>(x));
  }
  template <class F, class P>
  void section(const SettingInfo& info, F&& visit, const P& part) {
    RangeVisitor inner{out, path + std::string(info.key) + "."};
    visit(inner, part);
  }
  template <class T>
  void list(const SettingInfo& info, const std::vector<T>& items) {
    for (std::size_t i = 0; i < items.size(); ++i) {
      RangeVisitor inner{out, path + std::string(info.key) + "[" + std::to_string(i) + "]."};
      visit_settings(inner, items[i]);
    }
  }
};

// Every number outside lists, by key path: what the rules compare.
struct NumberVisitor {
  std::vector<std::pair<std::string, double>>& out;
  std::string path;

  template <class T>
  void leaf(const SettingInfo& info, const T& v) {
    if constexpr (is_number<T>) out.emplace_back(path + std::string(info.key), v);
  }
  template <class F, class P>
  void section(const SettingInfo& info, F&& visit, const P& part) {
    NumberVisitor inner{out, path + std::string(info.key) + "."};
    visit(inner, part);
  }
  template <class T>
  void list(const SettingInfo&, const std::vector<T>&) {}
};

}  // namespace detail

template <class S>
std::vector<std::pair<std::string, double>> setting_numbers(const S& s) {
  std::vector<std::pair<std::string, double>> numbers;
  visit_settings(detail::NumberVisitor{numbers, ""}, s);
  return numbers;
}

// The ranges of every row of `s` (in row order), then `rules`.
template <class S>
std::vector<ConfigIssue> check_settings(const S& s, const std::string& prefix,
                                        std::span<const SettingRule> rules = {}) {
  std::vector<ConfigIssue> issues;
  const std::string path = prefix.empty() ? prefix : prefix + ".";
  visit_settings(detail::RangeVisitor{issues, path}, s);
  if (!rules.empty()) check_rules(issues, path, setting_numbers(s), rules);
  return issues;
}

}  // namespace ftimu
