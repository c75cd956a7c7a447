// Configuration of the real-time daemon ftimud (section `daemon:` of its YAML
// file; config/ftimud.yaml documents every key). Pure core: defaults here,
// range checks in validate(); io/config_loader binds the keys.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "ftimu/core/filter_config.hpp"  // ConfigIssue

namespace ftimu {

enum class ImuProtocol : std::uint8_t { kMavlink, kNative };
// The same four schemes as ftimu-replay --mode (kept apart from voter.hpp's
// VoteMode so that the configuration does not depend on the voter's headers).
enum class DaemonMode : std::uint8_t { kSingle, kDuplex, kTriplex, kTriplexUkf };

int imu_count(DaemonMode mode);  // 1, 2, 3, 3

// One IMU link. For MAVLink boards that send several IMUs (or several systems
// on one link), sysid/compid/messages pick the one this entry means.
struct DaemonDeviceConfig {
  std::string path;  // serial device, e.g. /dev/serial/by-id/usb-...
  ImuProtocol protocol = ImuProtocol::kMavlink;
  int baud = 921600;  // bit/s; ignored by USB CDC-ACM and pseudo-terminals
  int sysid = -1;     // MAVLink system id to accept, 0..255; -1 any
  int compid = -1;    // MAVLink component id to accept, 0..255; -1 any
  std::vector<std::string> messages = {"highres", "scaled", "scaled2", "scaled3"};
  bool operator==(const DaemonDeviceConfig&) const = default;
};

// One UDP destination of the output datagram.
struct DaemonEndpointConfig {
  std::string address = "127.0.0.1";            // IPv4 unicast or multicast group
  int port = 14660;                             // 1..65535
  std::string multicast_interface = "0.0.0.0";  // local address to send multicast from
  int multicast_ttl = 1;                        // hops, 0..255 (multicast only)
  bool multicast_loopback = true;               // deliver multicast to this host too
  bool operator==(const DaemonEndpointConfig&) const = default;
};

// Scheduling of one kind of thread. Applied by the thread itself at start; where
// the system refuses, the daemon warns once (saying why) and runs on.
struct DaemonThreadConfig {
  int priority = 0;       // SCHED_FIFO priority, [0, 99]; 0 = normal scheduling (SCHED_OTHER)
  std::vector<int> cpus;  // CPUs the thread may run on (affinity); empty = any
  bool operator==(const DaemonThreadConfig&) const = default;
};

struct DaemonThreadsConfig {
  DaemonThreadConfig readers;       // the reader thread of every IMU (serial + UKF)
  DaemonThreadConfig voter;         // automata, voter, UDP output
  DaemonThreadConfig housekeeping;  // log text, counters, systemd notifications
  bool operator==(const DaemonThreadsConfig&) const = default;
};

// Optional MAVLink view of the voted attitude (ATTITUDE_QUATERNION + HEARTBEAT)
// for QGroundControl, MAVSDK or mavlink-router, beside the native datagram.
struct MavlinkOutputConfig {
  bool enabled = false;
  std::string address = "127.0.0.1";  // IPv4 destination
  int port = 14550;                   // 1..65535; 14550 is where QGC listens
  double rate = 50.0;                 // Hz of ATTITUDE_QUATERNION, (0, 1000]; at most
                                      // one per voted sample
  double heartbeat_rate = 1.0;        // Hz of HEARTBEAT, (0, 10]
  int sysid = 1;                      // MAVLink system id we send as, 1..255
  int compid = 1;                     // component id, 1..255; 1 = MAV_COMP_ID_AUTOPILOT1
  int version = 2;                    // MAVLink framing, 1 or 2
  bool operator==(const MavlinkOutputConfig&) const = default;
};

struct DaemonConfig {
  DaemonMode mode = DaemonMode::kDuplex;
  std::vector<DaemonDeviceConfig> devices;  // one per IMU, in IMU order; count = mode's
  std::vector<DaemonEndpointConfig> outputs = {DaemonEndpointConfig{}};
  double sample_rate = 200.0;       // Hz: nominal IMU rate; the voter wakes at least
                                    // this often, so a silent IMU still yields output
  double link_timeout = 0.1;        // s: no good frame for this long = IMU not healthy
  double idle_output_period = 0.1;  // s: with no voted sample for this long, send a
                                    // "no valid output" datagram at this period
  double reopen_backoff_min = 0.1;  // s: first retry after a device is lost
  double reopen_backoff_max = 2.0;  // s: retries back off (doubling) up to this
  DaemonThreadsConfig threads;      // priorities and CPU affinity per thread
  bool lock_memory = false;         // mlockall() at start-up (no page faults later)
  double stats_period = 10.0;       // s: housekeeping logs the counters; 0 = never
  std::string log_level = "info";   // trace, debug, info, warn, error, off
  std::string simulate_scenario;    // --simulate: simulator scenario YAML; empty = paper profile
  MavlinkOutputConfig mavlink;
};

// The keys of `daemon:` that differ between two configurations and that a
// running daemon cannot change (devices, thread layout, sockets): a reload
// names them in its log and leaves them as they are until a restart. The live
// ones (log_level, stats_period) are not listed.
std::vector<std::string> restart_only_changes(const DaemonConfig& running, const DaemonConfig& next,
                                              const std::string& prefix = "daemon");

// Whether `devices` may be empty: ftimud opens them unless --simulate supplies its
// own; ftimu-replay and the other tools read only the other sections.
enum class DeviceRequirement : std::uint8_t { kOptional, kRequired };

std::vector<ConfigIssue> validate(const DaemonConfig& config, const std::string& prefix = "daemon",
                                  DeviceRequirement devices = DeviceRequirement::kOptional);

}  // namespace ftimu
