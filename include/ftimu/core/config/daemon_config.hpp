// Configuration of the real-time daemon ftimud: section `daemon:` of its YAML file
// (config/ftimud.yaml is the example for a real installation). Every field is one
// row below (setting.hpp). Only daemon.log_level and daemon.stats_period reload
// live; the rest (devices, thread layout, sockets) need a restart, and a reload
// that changes one names it in the log.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "ftimu/core/config/setting.hpp"
#include "ftimu/core/fdir/vote_mode.hpp"

namespace ftimu {

enum class ImuProtocol : std::uint8_t { kMavlink, kNative };
inline constexpr std::array<SettingChoice<ImuProtocol>, 2> kImuProtocolChoices = {
    {{"mavlink", ImuProtocol::kMavlink}, {"native", ImuProtocol::kNative}}};
constexpr std::span<const SettingChoice<ImuProtocol>> setting_choices(ImuProtocol) {
  return kImuProtocolChoices;
}

// daemon.mode is a VoteMode: its names are vote_mode.hpp's table, the same that
// ftimu-replay --mode reads.

// clang-format off
// One IMU link. For MAVLink boards that send several IMUs (or several systems on one
// link), sysid/compid/messages pick the one this entry means.
#define FTIMU_DAEMON_DEVICE_SETTINGS(X)                                                            \
  X(std::string, path, "", kAnyValue, kRestart | kRequired,                                        \
    "the serial device; prefer /dev/serial/by-id/ names, which survive re-plugging and "           \
    "re-enumeration")                                                                              \
  X(ImuProtocol, protocol, "", kAnyValue, kRestart,                                                \
    "MAVLink 1/2 IMU messages or the ftimu native COBS frame (docs/PROTOCOL.md)",                  \
    ImuProtocol::kMavlink)                                                                         \
  X(int, baud, "bit/s", in_closed(50, 12000000), kRestart,                                         \
    "UART speed (USB CDC-ACM links and pseudo-terminals ignore it)", 921600)                       \
  X(int, sysid, "", in_closed(-1, 255), kRestart,                                                  \
    "MAVLink system id to accept, 0..255; -1 = any", -1)                                           \
  X(int, compid, "", in_closed(-1, 255), kRestart,                                                 \
    "MAVLink component id to accept, 0..255; -1 = any", -1)                                        \
  X(std::vector<std::string>, messages, "", kAnyValue, kRestart,                                   \
    "MAVLink IMU messages to accept, any of highres (HIGHRES_IMU), scaled (SCALED_IMU), "          \
    "scaled2, scaled3; pick one when a board sends several IMUs",                                  \
    {"highres", "scaled", "scaled2", "scaled3"})

// One UDP destination of the output datagram (docs/PROTOCOL.md, 264 bytes per voted
// sample).
#define FTIMU_DAEMON_ENDPOINT_SETTINGS(X)                                                          \
  X(std::string, address, "", kAnyValue, kRestart,                                                 \
    "IPv4 unicast address or multicast group (224.0.0.0/4)", "127.0.0.1")                          \
  X(int, port, "", in_closed(1, 65535), kRestart, "UDP port", 14660)                               \
  X(std::string, multicast_interface, "", kAnyValue, kRestart,                                     \
    "IPv4 address of the interface multicast leaves by; 0.0.0.0 = the kernel's choice",            \
    "0.0.0.0")                                                                                     \
  X(int, multicast_ttl, "hops", in_closed(0, 255), kRestart,                                       \
    "multicast only: 1 stays on the LAN", 1)                                                       \
  X(bool, multicast_loopback, "", kAnyValue, kRestart,                                             \
    "multicast only: also deliver to subscribers on this host", true)                              \
  /* 1 by default: a controller built against version 1 rejects any other. */                      \
  X(int, version, "", in_closed(1, 2), kRestart,                                                   \
    "datagram version sent there: 1 (264 bytes) or 2 (296: version 1 and the output's "           \
    "condition, heading on the gyros and since when, since when no valid output, each "           \
    "filter's sensor sources; docs/PROTOCOL.md section 1.8)",                                      \
    1)

// Scheduling of one kind of thread. Applied by the thread itself at start; where the
// system refuses, the daemon warns once (saying why) and runs on. CPU_SETSIZE: the
// kernel's affinity mask has 1024 bits; whether the CPU exists is known only on the
// target, where start-up warns.
#define FTIMU_DAEMON_THREAD_SETTINGS(X)                                                            \
  X(int, priority, "", in_closed(0, 99), kRestart,                                                 \
    "SCHED_FIFO priority; 0 = normal scheduling (SCHED_OTHER). Needs RLIMIT_RTPRIO >= "            \
    "priority (ftimud.service sets LimitRTPRIO=90) or CAP_SYS_NICE; under RT group "               \
    "scheduling the cgroup also needs an RT budget (cpu.rt_runtime_us)", 0)                        \
  X(std::vector<int>, cpus, "", in_closed(0, 1023), kRestart,                                      \
    "CPUs the thread may run on (affinity), e.g. [3] for a core kept free with isolcpus=3; "       \
    "[] = any")

// A sensible flight setting on a 4-core computer: readers 80 on [2, 3], voter 79 on
// [2, 3], housekeeping 0 on [0, 1].
#define FTIMU_DAEMON_THREADS_SETTINGS(X)                                                           \
  X(DaemonThreadConfig, readers, "", kAnyValue, kRestart,                                          \
    "The reader thread of every IMU: serial bytes -> UKF.")                                        \
  X(DaemonThreadConfig, voter, "", kAnyValue, kRestart,                                            \
    "Automata, voter and the UDP output.")                                                         \
  X(DaemonThreadConfig, housekeeping, "", kAnyValue, kRestart,                                     \
    "Log text, counters, systemd notifications and watchdog.")

// Optional MAVLink view of the voted attitude (ATTITUDE_QUATERNION + HEARTBEAT) for
// QGroundControl, MAVSDK or mavlink-router, beside the native datagram. 0 is the
// broadcast id in MAVLink: not an address a sender may use.
#define FTIMU_MAVLINK_OUTPUT_SETTINGS(X)                                                           \
  X(bool, enabled, "", kAnyValue, kRestart, "send ATTITUDE_QUATERNION and HEARTBEAT", false)       \
  X(std::string, address, "", kAnyValue, kRestart,                                                 \
    "IPv4 destination (a multicast group works too, with TTL 1)", "127.0.0.1")                     \
  X(int, port, "", in_closed(1, 65535), kRestart,                                                  \
    "UDP port (14550: where QGroundControl listens); must differ from the native outputs' "        \
    "endpoints", 14550)                                                                            \
  X(double, rate, "Hz", in_left_open(0.0, 1000.0), kRestart,                                       \
    "ATTITUDE_QUATERNION rate, by sample time; never more than one per voted sample (so at "       \
    "most sample_rate), none while there is no valid output", 50.0)                                \
  X(double, heartbeat_rate, "Hz", in_left_open(0.0, 10.0), kRestart,                               \
    "HEARTBEAT rate (MAVLink expects 1); system_status tells ACTIVE / CRITICAL / EMERGENCY",       \
    1.0)                                                                                           \
  X(int, sysid, "", in_closed(1, 255), kRestart, "MAVLink system id we send as", 1)                \
  X(int, compid, "", in_closed(1, 255), kRestart,                                                  \
    "component id (1 = MAV_COMP_ID_AUTOPILOT1: ground stations show attitude only from an "        \
    "autopilot component)", 1)                                                                     \
  X(int, version, "", in_closed(1, 2), kRestart,                                                   \
    "MAVLink framing, 1 or 2 (1: no repr_offset_q field)", 2)

// The warm restart (core/protocol/warm_state.hpp): each IMU's filter state and the learned
// alignments, saved a few times a second by the housekeeping thread and restored by the
// next start when young enough. The attitude restored is as old as the restart's gap
// (systemd's RestartSec= plus the start-up): in flight it is off by what the vehicle
// turned meanwhile, so the age limit is short; older, the filters level themselves and
// the output is `aligning` until their tilt is shown (tilt_check.hpp).
#define FTIMU_DAEMON_STATE_SETTINGS(X)                                                             \
  X(std::string, path, "", kAnyValue, kRestart,                                                    \
    "the state file; \"\" = $RUNTIME_DIRECTORY/state when systemd gives the unit a runtime "       \
    "directory (ftimud.service: RuntimeDirectory=ftimud, kept across restarts, gone at "           \
    "reboot), else none", "")                                                                      \
  X(double, period, "s", in_closed(0.05, 10.0), kRestart,                                          \
    "how often the state is written (by the housekeeping thread, never a real-time one)", 0.1)    \
  X(double, max_age, "s", in_closed(0.0, 60.0), kRestart,                                          \
    "a state older than this at an IMU's first sample is not restored; 0 = never restore", 3.0)

#define FTIMU_DAEMON_SETTINGS(X)                                                                   \
  X(VoteMode, mode, "", kAnyValue, kRestart,                                                       \
    "single: one IMU, no fault tolerance; duplex: two IMUs, the paper's UKF-based detection "      \
    "and isolation; triplex: three IMUs, hardware (majority) voting of the raw readings; "         \
    "triplex-ukf: three IMUs, voting plus filter-backed isolation (survives two faults). "         \
    "The number of devices must match (1, 2, 3, 3)", VoteMode::kDuplex)                            \
  X(std::vector<DaemonDeviceConfig>, devices, "", kAnyValue, kRestart,                             \
    "One entry per IMU, in IMU order (the first is IMU 1). Required unless `ftimud "               \
    "--simulate` is used, which supplies virtual devices.")                                        \
  X(std::vector<DaemonEndpointConfig>, outputs, "", kAnyValue, kRestart,                           \
    "UDP destinations of the output datagram (docs/PROTOCOL.md, one per voted sample).",           \
    {DaemonEndpointConfig{}})                                                                      \
  X(double, sample_rate, "Hz", in_closed(1.0, 10000.0), kRestart,                                  \
    "the fastest IMU's rate: each IMU's period starts from it and is then learned from its "       \
    "stamps (boards at different rates pair, each by its own). The voter wakes at least twice "    \
    "per period, so a set waiting for a silent IMU is released by pairing.max_wait_periods and "   \
    "output stays at full rate",                                                                   \
    200.0)                                                                                         \
  X(double, link_timeout, "s", in_closed(0.001, 10.0), kRestart,                                   \
    "an IMU with no good frame for this long is reported not healthy (datagram, status, "          \
    "readiness); at least fdir.link.timeout, the voter's own stall fault", 0.1)                    \
  X(double, idle_output_period, "s", in_closed(0.001, 10.0), kRestart,                             \
    "with no voted sample at all (every IMU silent) for this long, a \"no valid output\" "         \
    "datagram is sent at this period, so the controller sees the loss", 0.1)                       \
  X(double, reopen_backoff_min, "s", in_closed(0.001, 60.0), kRestart,                             \
    "first retry after a device is lost or cannot be opened", 0.1)                                 \
  X(double, reopen_backoff_max, "s", in_closed(0.001, 600.0), kRestart,                            \
    "retries double their wait up to this", 2.0)                                                   \
  X(DaemonThreadsConfig, threads, "", kAnyValue, kRestart,                                         \
    "Scheduling of the daemon's threads. Where the system refuses a priority or an "               \
    "affinity, one warning says why and what to change, and the daemon runs on. A sensible "       \
    "flight setting on a 4-core computer: readers 80 on [2, 3], voter 79 on [2, 3], "              \
    "housekeeping 0 on [0, 1].")                                                                   \
  X(bool, lock_memory, "", kAnyValue, kRestart,                                                    \
    "mlockall() at start-up so that no page faults later (needs CAP_IPC_LOCK or a high "           \
    "RLIMIT_MEMLOCK; ftimud.service sets LimitMEMLOCK=infinity)", false)                           \
  X(double, stats_period, "s", in_closed(0.0, 86400.0), kLive,                                     \
    "log the frame/error/datagram counters this often; 0 = never", 10.0)                           \
  X(std::string, log_level, "", kAnyValue, kLive,                                                  \
    "trace | debug | info | warn | error | off", "info")                                           \
  X(std::string, simulate_scenario, "", kAnyValue, kRestart,                                       \
    "simulator scenario YAML (docs/SIMULATOR.md) that `ftimud --simulate` plays; \"\" = the "      \
    "paper profile")                                                                               \
  X(MavlinkOutputConfig, mavlink, "", kAnyValue, kRestart,                                         \
    "Optional MAVLink view of the voted attitude (docs/PROTOCOL.md, section 4), for "              \
    "QGroundControl, MAVSDK or mavlink-router, beside the native datagram.")                       \
  X(DaemonStateConfig, state, "", kAnyValue, kRestart,                                             \
    "Warm restart: the filters' states and learned alignments kept across a restart "              \
    "(docs/FDIR.md, \"Warm restart\").")
// clang-format on

struct DaemonDeviceConfig {
  FTIMU_DAEMON_DEVICE_SETTINGS(FTIMU_SETTING_FIELD)
  bool operator==(const DaemonDeviceConfig&) const = default;
};
FTIMU_SETTINGS(DaemonDeviceConfig, FTIMU_DAEMON_DEVICE_SETTINGS)

struct DaemonEndpointConfig {
  FTIMU_DAEMON_ENDPOINT_SETTINGS(FTIMU_SETTING_FIELD)
  bool operator==(const DaemonEndpointConfig&) const = default;
};
FTIMU_SETTINGS(DaemonEndpointConfig, FTIMU_DAEMON_ENDPOINT_SETTINGS)

struct DaemonThreadConfig {
  FTIMU_DAEMON_THREAD_SETTINGS(FTIMU_SETTING_FIELD)
  bool operator==(const DaemonThreadConfig&) const = default;
};
FTIMU_SETTINGS(DaemonThreadConfig, FTIMU_DAEMON_THREAD_SETTINGS)

struct DaemonThreadsConfig {
  FTIMU_DAEMON_THREADS_SETTINGS(FTIMU_SETTING_FIELD)
  bool operator==(const DaemonThreadsConfig&) const = default;
};
FTIMU_SETTINGS(DaemonThreadsConfig, FTIMU_DAEMON_THREADS_SETTINGS)

struct MavlinkOutputConfig {
  FTIMU_MAVLINK_OUTPUT_SETTINGS(FTIMU_SETTING_FIELD)
  bool operator==(const MavlinkOutputConfig&) const = default;
};
FTIMU_SETTINGS(MavlinkOutputConfig, FTIMU_MAVLINK_OUTPUT_SETTINGS)

struct DaemonStateConfig {
  FTIMU_DAEMON_STATE_SETTINGS(FTIMU_SETTING_FIELD)
  bool operator==(const DaemonStateConfig&) const = default;
};
FTIMU_SETTINGS(DaemonStateConfig, FTIMU_DAEMON_STATE_SETTINGS)

struct DaemonConfig {
  FTIMU_DAEMON_SETTINGS(FTIMU_SETTING_FIELD)
  bool operator==(const DaemonConfig&) const = default;
};
FTIMU_SETTINGS(DaemonConfig, FTIMU_DAEMON_SETTINGS)

// Whether `devices` may be empty: ftimud opens them unless --simulate supplies its
// own; ftimu-replay and the other tools read only the other sections.
enum class DeviceRequirement : std::uint8_t { kOptional, kRequired };

// The rules between keys of `daemon:` (setting_checks.hpp), for validate and the reference.
std::span<const SettingRule> daemon_rules();

// The ranges of every row and the rules, then what no row can say: addresses,
// device and endpoint lists, log level, CPU lists.
std::vector<ConfigIssue> validate(const DaemonConfig& config, const std::string& prefix = "daemon",
                                  DeviceRequirement devices = DeviceRequirement::kOptional);

}  // namespace ftimu
