// What a SIGHUP reload changes, from the rows of setting.hpp: every key whose value
// differs, with whether it reloads live, and the copy of the live ones.
#pragma once

#include <string>
#include <vector>

#include "ftimu/core/config/setting.hpp"

namespace ftimu {

struct SettingChange {
  std::string key;  // full key path, e.g. "fdir.gyro.alert_threshold"; a list: "daemon.devices"
  bool live;        // applied by a reload; otherwise it waits for a restart
  bool operator==(const SettingChange&) const = default;
};

namespace detail {

struct DiffVisitor {
  std::vector<SettingChange>& out;
  std::string path;

  template <class T>
  void leaf(const SettingInfo& info, const T& a, const T& b) {
    if (!(a == b)) out.push_back({path + std::string(info.key), info.live()});
  }
  template <class F, class P>
  void section(const SettingInfo& info, F&& visit, const P& a, const P& b) {
    DiffVisitor inner{out, path + std::string(info.key) + "."};
    visit(inner, a, b);
  }
  // A sequence of mappings counts as one value: its entries have no identity of their
  // own to name (a removed device shifts every later index).
  template <class T>
  void list(const SettingInfo& info, const T& a, const T& b) {
    leaf(info, a, b);
  }
};

struct ApplyLiveVisitor {
  template <class T>
  void leaf(const SettingInfo& info, T& running, const T& next) {
    if (info.live()) running = next;
  }
  template <class F, class P>
  void section(const SettingInfo&, F&& visit, P& running, const P& next) {
    visit(*this, running, next);
  }
  template <class T>
  void list(const SettingInfo& info, T& running, const T& next) {
    leaf(info, running, next);
  }
};

}  // namespace detail

// Every key of `a` and `b` that differs, in row order; key paths start with `prefix`.
template <class S>
std::vector<SettingChange> setting_changes(const S& a, const S& b, const std::string& prefix = "") {
  std::vector<SettingChange> out;
  visit_settings(detail::DiffVisitor{out, prefix.empty() ? prefix : prefix + "."}, a, b);
  return out;
}

// Copies into `running` every key of `next` that reloads live; the others stay.
template <class S>
void apply_live_settings(S& running, const S& next) {
  visit_settings(detail::ApplyLiveVisitor{}, running, next);
}

}  // namespace ftimu
