// The daemon: section — the shipped config/ftimud.yaml loads and states the
// struct defaults wherever it does not deliberately set a device or real time, and errors
// name file, line and key as everywhere else.
#include <catch2/catch.hpp>

#include "ftimu/core/config/setting_diff.hpp"
#include "ftimu/io/formats/config_loader.hpp"
#include "ftimu/io/formats/config_reference.hpp"

using namespace ftimu;
using namespace ftimu::io;

namespace {
const std::string kShipped = std::string(FTIMU_SOURCE_DIR) + "/config/ftimud.yaml";

std::string error_text(const std::string& text) {
  try {
    load_config_text(text, "d.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}
}  // namespace

TEST_CASE("daemon config: the shipped ftimud.yaml loads, real-time, and the rest are defaults",
          "[daemon_config]") {
  // Key by key from the rows: the devices are set, the readers and the voter run
  // SCHED_FIFO (issue 23: the shipped file was not real-time), the rest states the
  // defaults.
  const Config c = load_config(kShipped);
  CHECK(setting_changes(c, Config{}) ==
        std::vector<SettingChange>{{"daemon.devices", false},
                                   {"daemon.threads.readers.priority", false},
                                   {"daemon.threads.voter.priority", false}});
  CHECK(c.daemon.threads.readers.priority == kFlightPriority);
  CHECK(c.daemon.threads.voter.priority == kFlightPriority);
  CHECK(c.daemon.threads.housekeeping.priority == 0);
  REQUIRE(c.daemon.devices.size() == 2);
  for (const DaemonDeviceConfig& dev : c.daemon.devices) {
    CHECK(dev.path.rfind("/dev/serial/by-id/", 0) == 0);
    DaemonDeviceConfig def;
    def.path = dev.path;
    CHECK(dev == def);
  }
}

TEST_CASE("daemon config: the mavlink section is off by default and its ranges are checked",
          "[daemon_config]") {
  const MavlinkOutputConfig m;
  CHECK_FALSE(m.enabled);
  CHECK(m.port == 14550);
  CHECK(m.rate == 50.0);
  CHECK(m.version == 2);
  CHECK(error_text("daemon:\n  mavlink:\n    enabled: true\n    rate: 120\n") == "(no error)");
  CHECK(error_text("daemon:\n  mavlink:\n    rate: 0\n    heartbeat_rate: 20\n") ==
        "d.yaml:3:11: daemon.mavlink.rate: must be in (0, 1000] Hz, got 0\n"
        "d.yaml:4:21: daemon.mavlink.heartbeat_rate: must be in (0, 10] Hz, got 20");
  CHECK(error_text("daemon:\n  mavlink:\n    rate: 1000.5\n") ==
        "d.yaml:3:11: daemon.mavlink.rate: must be in (0, 1000] Hz, got 1000.5");
  CHECK(error_text("daemon:\n  mavlink:\n    address: qgc.local\n    port: 70000\n") ==
        "d.yaml:3:14: daemon.mavlink.address: must be an IPv4 address, got 'qgc.local'\n"
        "d.yaml:4:11: daemon.mavlink.port: must be in [1, 65535], got 70000");
  CHECK(error_text("daemon:\n  mavlink:\n    sysid: 0\n    compid: 256\n    version: 3\n") ==
        "d.yaml:3:12: daemon.mavlink.sysid: must be in [1, 255], got 0\n"
        "d.yaml:4:13: daemon.mavlink.compid: must be in [1, 255], got 256\n"
        "d.yaml:5:14: daemon.mavlink.version: must be in [1, 2], got 3");
  // Sharing the native datagram's endpoint is refused only when MAVLink is on.
  CHECK(error_text("daemon:\n  mavlink:\n    port: 14660\n") == "(no error)");
  CHECK(error_text("daemon:\n  mavlink:\n    enabled: true\n    port: 14660\n") ==
        "d.yaml:4:11: daemon.mavlink.port: 14660 is also outputs[0] (the native datagram); "
        "MAVLink needs an endpoint of its own");
  CHECK(error_text("daemon:\n  mavlink:\n    rates: 10\n") ==
        "d.yaml:3:5: daemon.mavlink.rates: unknown key (did you mean 'rate'?)");
}

TEST_CASE("daemon config: devices, outputs and ranges are checked", "[daemon_config]") {
  CHECK(error_text("daemon:\n  mode: triplex\n  devices:\n    - path: /dev/a\n") ==
        "d.yaml:4:5: daemon.devices: the mode needs 3 devices, got 1");
  CHECK(error_text("daemon:\n  mode: quad\n") ==
        "d.yaml:2:9: daemon.mode: expected one of single, duplex, triplex, triplex-ukf; got "
        "string \"quad\"");
  CHECK(
      error_text(
          "daemon:\n  devices:\n    - path: /dev/a\n      protocol: nmea\n    - path: /dev/b\n") ==
      "d.yaml:4:17: daemon.devices[0].protocol: expected one of mavlink, native; got string "
      "\"nmea\"");
  CHECK(error_text("daemon:\n  devices:\n    - path: /dev/a\n    - path: /dev/a\n") ==
        "d.yaml:4:13: daemon.devices[1].path: '/dev/a' is also devices[0]");
  CHECK(error_text("daemon:\n  outputs:\n    - address: localhost\n      port: 0\n") ==
        "d.yaml:3:16: daemon.outputs[0].address: must be an IPv4 address, got 'localhost'\n"
        "d.yaml:4:13: daemon.outputs[0].port: must be in [1, 65535], got 0");
  CHECK(error_text("daemon:\n  sample_rate: 0\n  log_level: loud\n") ==
        "d.yaml:2:16: daemon.sample_rate: must be in [1, 10000] Hz, got 0\n"
        "d.yaml:3:14: daemon.log_level: must be one of trace, debug, info, warn, error, off; got "
        "'loud'");
  CHECK(error_text(
            "daemon:\n  devices:\n    - baud: 9600\n    - path: /dev/b\n      messages: [gps]\n")
            .find("daemon.devices[0].path: missing required key") != std::string::npos);
  CHECK(error_text("daemon:\n  link_timeot: 1\n") ==
        "d.yaml:2:3: daemon.link_timeot: unknown key (did you mean 'link_timeout'?)");
}

TEST_CASE("daemon config: no daemon section is the defaults", "[daemon_config]") {
  const Config c = load_config_text("filter:\n  gravity: 9.81\n", "f.yaml");
  CHECK(c.daemon.devices.empty());
  CHECK(c.daemon.mode == VoteMode::kDuplex);
  REQUIRE(c.daemon.outputs.size() == 1);
  CHECK(c.daemon.outputs[0].port == 14660);
}

TEST_CASE("daemon config: two outputs to one address and port are both named", "[daemon_config]") {
  // Every datagram would reach that receiver twice (its client counts them stale).
  CHECK(error_text("daemon:\n  outputs:\n    - address: 127.0.0.1\n      port: 14660\n"
                   "    - address: 127.0.0.2\n      port: 14660\n"
                   "    - address: 127.0.0.1\n      port: 14660\n") ==
        "d.yaml:4:13: daemon.outputs[0].port: 127.0.0.1:14660 is also outputs[2]\n"
        "d.yaml:8:13: daemon.outputs[2].port: 127.0.0.1:14660 is also outputs[0]");
}

TEST_CASE("daemon config: missing devices are reported with every other error", "[daemon_config]") {
  auto errors = [](const std::string& text) {
    try {
      load_config_text(text, "d.yaml", DeviceRequirement::kRequired);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  // Found with the range error, not only once it is fixed; at `daemon.devices` when
  // present, else at the nearest enclosing key, else at the file's start.
  CHECK(errors("daemon:\n  sample_rate: 0\n  devices: []\n") ==
        "d.yaml:2:16: daemon.sample_rate: must be in [1, 10000] Hz, got 0\n"
        "d.yaml:3:12: daemon.devices: no IMU devices configured (only --simulate runs without)");
  CHECK(errors("filter:\n  gravity: 9.81\ndaemon:\n  mode: duplex\n") ==
        "d.yaml:3:1: daemon.devices: no IMU devices configured (only --simulate runs without) "
        "(key absent: built-in default)");
  CHECK(errors("filter:\n  gravity: 0\n")
            .find("d.yaml:1:1: daemon.devices: no IMU devices configured") != std::string::npos);
  CHECK(errors("filter:\n  gravity: 0\n").find("filter.gravity") != std::string::npos);
  // Without the requirement (--simulate, the other tools) no devices is fine.
  CHECK(error_text("daemon:\n  devices: []\n") == "(no error)");
}
