#include "ftimu/core/daemon_config.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "ftimu/core/range_check.hpp"

namespace ftimu {

int imu_count(DaemonMode mode) {
  switch (mode) {
    case DaemonMode::kSingle:
      return 1;
    case DaemonMode::kDuplex:
      return 2;
    case DaemonMode::kTriplex:
    case DaemonMode::kTriplexUkf:
      return 3;
  }
  return 2;
}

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

}  // namespace

std::vector<std::string> restart_only_changes(const DaemonConfig& a, const DaemonConfig& b,
                                              const std::string& prefix) {
  std::vector<std::string> out;
  auto note = [&](bool differs, const char* key) {
    if (differs) out.push_back(prefix + "." + key);
  };
  note(a.mode != b.mode, "mode");
  note(a.devices != b.devices, "devices");
  note(a.outputs != b.outputs, "outputs");
  note(a.mavlink != b.mavlink, "mavlink");
  note(a.sample_rate != b.sample_rate, "sample_rate");
  note(a.link_timeout != b.link_timeout, "link_timeout");
  note(a.idle_output_period != b.idle_output_period, "idle_output_period");
  note(a.reopen_backoff_min != b.reopen_backoff_min, "reopen_backoff_min");
  note(a.reopen_backoff_max != b.reopen_backoff_max, "reopen_backoff_max");
  note(a.threads != b.threads, "threads");
  note(a.lock_memory != b.lock_memory, "lock_memory");
  note(a.simulate_scenario != b.simulate_scenario, "simulate_scenario");
  return out;
}

std::vector<ConfigIssue> validate(const DaemonConfig& c, const std::string& prefix,
                                  DeviceRequirement devices) {
  std::vector<ConfigIssue> out;
  auto bad = [&](const std::string& key, const std::string& msg) {
    out.push_back({prefix + "." + key, msg});
  };
  RangeChecker check(out, prefix);
  check.closed("sample_rate", c.sample_rate, 1.0, 10000.0, "[1, 10000]");    // Hz
  check.closed("link_timeout", c.link_timeout, 0.001, 10.0, "[0.001, 10]");  // s
  check.closed("idle_output_period", c.idle_output_period, 0.001, 10.0, "[0.001, 10]");
  check.closed("reopen_backoff_min", c.reopen_backoff_min, 0.001, 60.0, "[0.001, 60]");
  check.closed("reopen_backoff_max", c.reopen_backoff_max, 0.001, 600.0, "[0.001, 600]");
  check.not_above("reopen_backoff_min", c.reopen_backoff_min, "reopen_backoff_max",
                  c.reopen_backoff_max);
  const std::pair<const char*, const DaemonThreadConfig*> threads[] = {
      {"threads.readers.", &c.threads.readers},
      {"threads.voter.", &c.threads.voter},
      {"threads.housekeeping.", &c.threads.housekeeping}};
  for (const auto& [key, t] : threads) {
    if (t->priority < 0 || t->priority > 99)
      bad(std::string(key) + "priority",
          "must be in [0, 99] (0 = normal scheduling), got " + std::to_string(t->priority));
    for (std::size_t i = 0; i < t->cpus.size(); ++i) {
      // CPU_SETSIZE: the kernel's affinity mask has 1024 bits. Whether the CPU
      // exists is known only on the target, where start-up warns.
      if (t->cpus[i] < 0 || t->cpus[i] > 1023)
        bad(std::string(key) + "cpus",
            "CPU numbers are 0..1023, got " + std::to_string(t->cpus[i]));
      for (std::size_t j = 0; j < i; ++j)
        if (t->cpus[j] == t->cpus[i])
          bad(std::string(key) + "cpus", "CPU " + std::to_string(t->cpus[i]) + " listed twice");
    }
  }
  check.closed("stats_period", c.stats_period, 0.0, 86400.0, "[0, 86400]");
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
    if (d.baud < 50 || d.baud > 12000000)
      bad(p + "baud", "must be in [50, 12000000] bit/s, got " + std::to_string(d.baud));
    if (d.sysid < -1 || d.sysid > 255)
      bad(p + "sysid", "must be -1 (any) or 0..255, got " + std::to_string(d.sysid));
    if (d.compid < -1 || d.compid > 255)
      bad(p + "compid", "must be -1 (any) or 0..255, got " + std::to_string(d.compid));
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
    if (e.port < 1 || e.port > 65535)
      bad(p + "port", "must be in [1, 65535], got " + std::to_string(e.port));
    if (!is_ipv4(e.multicast_interface))
      bad(p + "multicast_interface",
          "must be an IPv4 address, got '" + e.multicast_interface + "'");
    if (e.multicast_ttl < 0 || e.multicast_ttl > 255)
      bad(p + "multicast_ttl", "must be in [0, 255], got " + std::to_string(e.multicast_ttl));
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
  check.closed("mavlink.port", m.port, 1, 65535, "[1, 65535]");
  // A receiver of either format would take the other's datagrams for garbage.
  for (std::size_t i = 0; i < c.outputs.size(); ++i)
    if (m.enabled && c.outputs[i].port == m.port && c.outputs[i].address == m.address)
      bad("mavlink.port", std::to_string(m.port) + " is also outputs[" + std::to_string(i) +
                              "] (the native datagram); MAVLink needs an endpoint of its own");
  check.left_open("mavlink.rate", m.rate, 0.0, 1000.0, "(0, 1000]");                  // Hz
  check.left_open("mavlink.heartbeat_rate", m.heartbeat_rate, 0.0, 10.0, "(0, 10]");  // Hz
  // 0 is the broadcast id in both: not an address a sender may use.
  check.closed("mavlink.sysid", m.sysid, 1, 255, "[1, 255]");
  check.closed("mavlink.compid", m.compid, 1, 255, "[1, 255]");
  if (m.version != 1 && m.version != 2) check.fail("mavlink.version", "must be 1 or 2", m.version);
  return out;
}

}  // namespace ftimu
