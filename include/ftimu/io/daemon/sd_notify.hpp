// The systemd notification protocol (sd_notify(3)), spoken directly: one
// datagram of "KEY=VALUE\n..." lines to the AF_UNIX socket named by
// $NOTIFY_SOCKET (a path, or "@name" for the abstract namespace). No
// libsystemd: the protocol is a documented, stable wire format, and this keeps
// the daemon's dependencies to what it was asked to use.
//
// Without $NOTIFY_SOCKET (run by hand, in tests, under another supervisor) the
// notifier is disabled and every call does nothing.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace ftimu::io {

class SdNotifier {
 public:
  SdNotifier() = default;  // disabled
  // `socket`: as $NOTIFY_SOCKET. `watchdog_ns`: the service's watchdog interval
  // (0 = none): pings are due at half of it.
  SdNotifier(const std::string& socket, std::int64_t watchdog_ns);
  // $NOTIFY_SOCKET, and $WATCHDOG_USEC when $WATCHDOG_PID is unset or ours.
  static SdNotifier from_environment();
  ~SdNotifier();
  SdNotifier(SdNotifier&& other) noexcept;
  SdNotifier& operator=(SdNotifier&& other) noexcept;
  SdNotifier(const SdNotifier&) = delete;
  SdNotifier& operator=(const SdNotifier&) = delete;

  bool enabled() const { return fd_ >= 0; }
  std::int64_t watchdog_ns() const { return watchdog_ns_; }
  // Sends `state` (e.g. "READY=1\nSTATUS=ok"). False when disabled or the
  // send failed; errors are not fatal to the caller (systemd may be gone).
  // Safe to call from several threads at once.
  bool notify(std::string_view state) const;

  // The messages the daemon sends.
  bool ready() const { return notify("READY=1"); }
  bool reloading() const;  // RELOADING=1 with MONOTONIC_USEC (systemd >= 253 wants it)
  bool stopping() const { return notify("STOPPING=1"); }
  bool watchdog() const { return notify("WATCHDOG=1"); }
  bool status(std::string_view text) const;

 private:
  int fd_ = -1;
  std::string address_;  // sockaddr_un path bytes ('\0'-led for the abstract namespace)
  std::int64_t watchdog_ns_ = 0;
};

}  // namespace ftimu::io
