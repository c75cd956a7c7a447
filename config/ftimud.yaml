# ftimud configuration: a complete, working example for two IMUs on USB.
#
# One file holds every section the daemon uses: `filter:` (per-IMU attitude
# UKF), `pairing:` and `fdir:` (fault monitor and voter), all documented in
# config/ftimu.yaml, and `daemon:` below. Sections and keys left out keep their
# built-in defaults; unknown or misspelt keys are errors.
# Check a file with `ftimud --config FILE --check-config` (exit 78 on error).
#
# Reload (SIGHUP, `systemctl reload ftimud`): the file is read and validated
# again; on any error the running settings stay and every error is logged. The
# `filter:`, `pairing:` and `fdir:` sections and daemon.log_level and
# daemon.stats_period change live; every other daemon key needs a restart, and a
# reload that changes one names it in the log.
#
# Unlike the built-in defaults, this file runs the readers and the voter real-time
# (SCHED_FIFO 50, daemon.threads), so that other work on the computer cannot starve
# them: with more runnable threads than cores, normal scheduling lost a third of the
# frame sets at a 99th-percentile latency of 105 ms, SCHED_FIFO none at 0.8 ms
# (docs/BENCHMARKS.md §5). ftimud.service grants it (LimitRTPRIO=90); where it is
# refused, one warning says why and the daemon runs on at normal priority.
#
# Generated from the rows of include/ftimu/core/*/*_config.hpp by `ftimu-config --write .`:
# edit the rows, not this file (a test fails when the two disagree). docs/CONFIG.md
# lists every key with unit, range, reload behaviour and meaning.

# The daemon ftimud (struct DaemonConfig); only ftimud reads this section. config/ftimud.yaml is the
# example for a real installation.
daemon:
  mode: duplex                # single | duplex | triplex | triplex-ukf: single: one IMU, no fault
                              # tolerance; duplex: two IMUs, the paper's UKF-based detection and
                              # isolation; triplex: three IMUs, hardware (majority) voting of the
                              # raw readings; triplex-ukf: three IMUs, voting plus filter-backed
                              # isolation (survives two faults). The number of devices must match
                              # (1, 2, 3, 3).
  # One entry per IMU, in IMU order (the first is IMU 1). Required unless `ftimud --simulate` is
  # used, which supplies virtual devices.
  devices:
    - path: /dev/serial/by-id/usb-ftimu_imu1-if00  # required: the serial device; prefer
                                                   # /dev/serial/by-id/ names, which survive
                                                   # re-plugging and re-enumeration.
      protocol: mavlink       # mavlink | native: MAVLink 1/2 IMU messages or the ftimu native COBS
                              # frame (docs/PROTOCOL.md).
      baud: 921600            # bit/s, [50, 12000000]: UART speed (USB CDC-ACM links and
                              # pseudo-terminals ignore it).
      sysid: -1               # [-1, 255]: MAVLink system id to accept, 0..255; -1 = any.
      compid: -1              # [-1, 255]: MAVLink component id to accept, 0..255; -1 = any.
      messages: [highres, scaled, scaled2, scaled3]  # MAVLink IMU messages to accept, any of
                                                     # highres (HIGHRES_IMU), scaled (SCALED_IMU),
                                                     # scaled2, scaled3; pick one when a board sends
                                                     # several IMUs.
    - path: /dev/serial/by-id/usb-ftimu_imu2-if00
      protocol: mavlink
      baud: 921600
      sysid: -1
      compid: -1
      messages: [highres, scaled, scaled2, scaled3]
  # UDP destinations of the output datagram (docs/PROTOCOL.md, one per voted sample).
  outputs:
    - address: 127.0.0.1      # IPv4 unicast address or multicast group (224.0.0.0/4).
      port: 14660             # [1, 65535]: UDP port.
      multicast_interface: 0.0.0.0  # IPv4 address of the interface multicast leaves by; 0.0.0.0 =
                                    # the kernel's choice.
      multicast_ttl: 1        # hops, [0, 255]: multicast only: 1 stays on the LAN.
      multicast_loopback: true  # true | false: multicast only: also deliver to subscribers on this
                                # host.
      version: 1              # [1, 2]: datagram version sent there: 1 (264 bytes) or 2 (296:
                              # version 1 and the output's condition, heading on the gyros and since
                              # when, since when no valid output, each filter's sensor sources;
                              # docs/PROTOCOL.md section 1.8).
  sample_rate: 200.0          # Hz, [1, 10000]: the fastest IMU's rate: each IMU's period starts
                              # from it and is then learned from its stamps (boards at different
                              # rates pair, each by its own). The voter wakes at least twice per
                              # period, so a set waiting for a silent IMU is released by
                              # pairing.max_wait_periods and output stays at full rate.
  link_timeout: 0.1           # s, [0.001, 10]: an IMU with no good frame for this long is reported
                              # not healthy (datagram, status, readiness); at least
                              # fdir.link.timeout, the voter's own stall fault.
  idle_output_period: 0.1     # s, [0.001, 10]: with no voted sample at all (every IMU silent) for
                              # this long, a "no valid output" datagram is sent at this period, so
                              # the controller sees the loss.
  reopen_backoff_min: 0.1     # s, [0.001, 60], <= daemon.reopen_backoff_max: first retry after a
                              # device is lost or cannot be opened.
  reopen_backoff_max: 2.0     # s, [0.001, 600]: retries double their wait up to this.
  # Scheduling of the daemon's threads. Where the system refuses a priority or an affinity, one
  # warning says why and what to change, and the daemon runs on. A sensible flight setting on a
  # 4-core computer: readers 80 on [2, 3], voter 79 on [2, 3], housekeeping 0 on [0, 1].
  threads:
    # The reader thread of every IMU: serial bytes -> UKF.
    readers:
      priority: 50            # [0, 99]: SCHED_FIFO priority; 0 = normal scheduling (SCHED_OTHER).
                              # Needs RLIMIT_RTPRIO >= priority (ftimud.service sets LimitRTPRIO=90)
                              # or CAP_SYS_NICE; under RT group scheduling the cgroup also needs an
                              # RT budget (cpu.rt_runtime_us).
      cpus: []                # [0, 1023]: CPUs the thread may run on (affinity), e.g. [3] for a
                              # core kept free with isolcpus=3; [] = any.
    # Automata, voter and the UDP output.
    voter:
      priority: 50            # [0, 99]: SCHED_FIFO priority; 0 = normal scheduling (SCHED_OTHER).
                              # Needs RLIMIT_RTPRIO >= priority (ftimud.service sets LimitRTPRIO=90)
                              # or CAP_SYS_NICE; under RT group scheduling the cgroup also needs an
                              # RT budget (cpu.rt_runtime_us).
      cpus: []                # [0, 1023]: CPUs the thread may run on (affinity), e.g. [3] for a
                              # core kept free with isolcpus=3; [] = any.
    # Log text, counters, systemd notifications and watchdog.
    housekeeping:
      priority: 0             # [0, 99]: SCHED_FIFO priority; 0 = normal scheduling (SCHED_OTHER).
                              # Needs RLIMIT_RTPRIO >= priority (ftimud.service sets LimitRTPRIO=90)
                              # or CAP_SYS_NICE; under RT group scheduling the cgroup also needs an
                              # RT budget (cpu.rt_runtime_us).
      cpus: []                # [0, 1023]: CPUs the thread may run on (affinity), e.g. [3] for a
                              # core kept free with isolcpus=3; [] = any.
  lock_memory: false          # true | false: mlockall() at start-up so that no page faults later
                              # (needs CAP_IPC_LOCK or a high RLIMIT_MEMLOCK; ftimud.service sets
                              # LimitMEMLOCK=infinity).
  stats_period: 10.0          # s, [0, 86400]: log the frame/error/datagram counters this often; 0 =
                              # never.
  log_level: info             # trace | debug | info | warn | error | off.
  simulate_scenario: ""       # simulator scenario YAML (docs/SIMULATOR.md) that `ftimud --simulate`
                              # plays; "" = the paper profile.
  # Optional MAVLink view of the voted attitude (docs/PROTOCOL.md, section 4), for QGroundControl,
  # MAVSDK or mavlink-router, beside the native datagram.
  mavlink:
    enabled: false            # true | false: send ATTITUDE_QUATERNION and HEARTBEAT.
    address: 127.0.0.1        # IPv4 destination (a multicast group works too, with TTL 1).
    port: 14550               # [1, 65535]: UDP port (14550: where QGroundControl listens); must
                              # differ from the native outputs' endpoints.
    rate: 50.0                # Hz, (0, 1000]: ATTITUDE_QUATERNION rate, by sample time; never more
                              # than one per voted sample (so at most sample_rate), none while there
                              # is no valid output.
    heartbeat_rate: 1.0       # Hz, (0, 10]: HEARTBEAT rate (MAVLink expects 1); system_status tells
                              # ACTIVE / CRITICAL / EMERGENCY.
    sysid: 1                  # [1, 255]: MAVLink system id we send as.
    compid: 1                 # [1, 255]: component id (1 = MAV_COMP_ID_AUTOPILOT1: ground stations
                              # show attitude only from an autopilot component).
    version: 2                # [1, 2]: MAVLink framing, 1 or 2 (1: no repr_offset_q field).
  # Warm restart: the filters' states and learned alignments kept across a restart (docs/FDIR.md,
  # "Warm restart").
  state:
    path: ""                  # the state file; "" = $RUNTIME_DIRECTORY/state when systemd gives the
                              # unit a runtime directory (ftimud.service: RuntimeDirectory=ftimud,
                              # kept across restarts, gone at reboot), else none.
    period: 0.1               # s, [0.05, 10]: how often the state is written (by the housekeeping
                              # thread, never a real-time one).
    max_age: 3.0              # s, [0, 60]: a state older than this at an IMU's first sample is not
                              # restored; 0 = never restore.
