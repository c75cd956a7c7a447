// Validation of DaemonConfig: the ranges are in the rows of daemon_config.hpp; the
// rules between its keys and the checks no row can express are here.
#include "ftimu/core/config/daemon_config.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "ftimu/core/config/setting_checks.hpp"

namespace ftimu {

namespace {

bool is_ipv4(const std::string& s) {
  int parts = 0;
  std::size_t i = 0;
  while (i <= s.size()) {
    std::size_t j = s.find('.', i);
    if (j == std::string::npos) j = s.size();
    const std::string p = s.substr(i, j - i);
    if (p.empty() || p.size() > 3 ||
        !std::all_of(p.begin(), p.end(), [](char ch) { return ch >= '0' && ch <= '9'; }) ||
        std::stoi(p) > 255)
      return false;
    ++parts;
    i = j + 1;
  }
  return parts == 4;
}

// The retries double from the first wait up to the last one.
const SettingRule kDaemonRules[] = {
    {"reopen_backoff_min", SettingRule::Relation::kNotAbove, "reopen_backoff_max",
     "the retries double from the first wait to the last"},
};

}  // namespace

std::span<const SettingRule> daemon_rules() {
  return kDaemonRules;
}

std::vector<ConfigIssue> validate(const DaemonConfig& c, const std::string& prefix,
                                  DeviceRequirement devices) {
  // Every range of the rows (including each CPU number), then what no row can say.
  std::vector<ConfigIssue> out = check_settings(c, prefix, daemon_rules());
  auto bad = [&](const std::string& key, const std::string& msg) {
    out.push_back({prefix + "." + key, msg});
  };
  const std::pair<const char*, const DaemonThreadConfig*> threads[] = {
      {"threads.readers.", &c.threads.readers},
      {"threads.voter.", &c.threads.voter},
      {"threads.housekeeping.", &c.threads.housekeeping}};
  for (const auto& [key, t] : threads)
    for (std::size_t i = 0; i < t->cpus.size(); ++i)
      for (std::size_t j = 0; j < i; ++j)
        if (t->cpus[j] == t->cpus[i])
          bad(std::string(key) + "cpus", "CPU " + std::to_string(t->cpus[i]) + " listed twice");
  static const char* kLevels[] = {"trace", "debug", "info", "warn", "error", "off"};
  if (std::none_of(std::begin(kLevels), std::end(kLevels),
                   [&](const char* l) { return c.log_level == l; }))
    bad("log_level",
        "must be one of trace, debug, info, warn, error, off; got '" + c.log_level + "'");

  const std::size_t need = static_cast<std::size_t>(imu_count(c.mode));
  // Collected with the rest, so --check-config reports it beside every other error.
  if (c.devices.empty() && devices == DeviceRequirement::kRequired)
    bad("devices", "no IMU devices configured (only --simulate runs without)");
  // No devices at all is allowed (--simulate supplies its own); a partial list is not.
  if (!c.devices.empty() && c.devices.size() != need)
    bad("devices", "the mode needs " + std::to_string(need) + " devices, got " +
                       std::to_string(c.devices.size()));
  for (std::size_t i = 0; i < c.devices.size(); ++i) {
    const DaemonDeviceConfig& d = c.devices[i];
    const std::string p = "devices[" + std::to_string(i) + "].";
    if (d.path.empty()) bad(p + "path", "must not be empty");
    for (std::size_t j = 0; j < i; ++j)
      if (c.devices[j].path == d.path && !d.path.empty())
        bad(p + "path", "'" + d.path + "' is also devices[" + std::to_string(j) + "]");
    if (d.messages.empty()) bad(p + "messages", "must name at least one message");
    for (const std::string& m : d.messages)
      if (m != "highres" && m != "scaled" && m != "scaled2" && m != "scaled3")
        bad(p + "messages", "unknown message '" + m + "' (highres, scaled, scaled2, scaled3)");
  }
  if (c.outputs.empty()) bad("outputs", "must list at least one UDP endpoint");
  for (std::size_t i = 0; i < c.outputs.size(); ++i) {
    const DaemonEndpointConfig& e = c.outputs[i];
    const std::string p = "outputs[" + std::to_string(i) + "].";
    if (!is_ipv4(e.address)) bad(p + "address", "must be an IPv4 address, got '" + e.address + "'");
    if (!is_ipv4(e.multicast_interface))
      bad(p + "multicast_interface",
          "must be an IPv4 address, got '" + e.multicast_interface + "'");
    // Every datagram would reach that receiver twice. Both entries are named, each at
    // its own place, so the file:line:col of either leads to the other.
    for (std::size_t j = 0; j < c.outputs.size(); ++j)
      if (j != i && c.outputs[j].port == e.port && c.outputs[j].address == e.address)
        bad(p + "port", e.address + ":" + std::to_string(e.port) + " is also outputs[" +
                            std::to_string(j) + "]");
  }
  const MavlinkOutputConfig& m = c.mavlink;
  if (!is_ipv4(m.address))
    bad("mavlink.address", "must be an IPv4 address, got '" + m.address + "'");
  // A receiver of either format would take the other's datagrams for garbage.
  for (std::size_t i = 0; i < c.outputs.size(); ++i)
    if (m.enabled && c.outputs[i].port == m.port && c.outputs[i].address == m.address)
      bad("mavlink.port", std::to_string(m.port) + " is also outputs[" + std::to_string(i) +
                              "] (the native datagram); MAVLink needs an endpoint of its own");
  return out;
}

}  // namespace ftimu
