#include "ftimu/io/daemon/sd_notify.hpp"

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

#include "ftimu/io/common/clock.hpp"

namespace ftimu::io {

SdNotifier::SdNotifier(const std::string& socket, std::int64_t watchdog_ns)
    : watchdog_ns_(watchdog_ns) {
  sockaddr_un probe{};
  // "@name": abstract namespace; otherwise an absolute path (systemd only ever
  // passes these two forms; anything else is ignored, as sd_notify does).
  if (socket.size() < 2 || (socket[0] != '/' && socket[0] != '@') ||
      socket.size() >= sizeof probe.sun_path)
    return;
  address_ = socket;
  if (address_[0] == '@') address_[0] = '\0';
  fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
}

SdNotifier SdNotifier::from_environment() {
  const char* socket = std::getenv("NOTIFY_SOCKET");
  if (socket == nullptr) return {};
  std::int64_t watchdog_ns = 0;
  const char* usec = std::getenv("WATCHDOG_USEC");
  const char* pid = std::getenv("WATCHDOG_PID");
  if (usec != nullptr && (pid == nullptr || std::atoll(pid) == ::getpid()))
    watchdog_ns = std::max<std::int64_t>(std::atoll(usec), 0) * 1000;
  return SdNotifier(socket, watchdog_ns);
}

SdNotifier::~SdNotifier() {
  if (fd_ >= 0) ::close(fd_);
}

SdNotifier::SdNotifier(SdNotifier&& o) noexcept
    : fd_(o.fd_), address_(std::move(o.address_)), watchdog_ns_(o.watchdog_ns_) {
  o.fd_ = -1;
}

SdNotifier& SdNotifier::operator=(SdNotifier&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = o.fd_;
    address_ = std::move(o.address_);
    watchdog_ns_ = o.watchdog_ns_;
    o.fd_ = -1;
  }
  return *this;
}

bool SdNotifier::notify(std::string_view state) const {
  if (fd_ < 0) return false;
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::memcpy(addr.sun_path, address_.data(), address_.size());
  const auto len = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + address_.size());
  ssize_t n = -1;
  do {
    n = ::sendto(fd_, state.data(), state.size(), MSG_NOSIGNAL,
                 reinterpret_cast<const sockaddr*>(&addr), len);
  } while (n < 0 && errno == EINTR);
  return n == static_cast<ssize_t>(state.size());
}

bool SdNotifier::reloading() const {
  return notify("RELOADING=1\nMONOTONIC_USEC=" + std::to_string(monotonic_ns() / 1000));
}

bool SdNotifier::status(std::string_view text) const {
  std::string s = "STATUS=";
  // One line: a newline would start a new KEY=VALUE assignment.
  for (const char c : text) s += c == '\n' ? ' ' : c;
  return notify(s);
}

}  // namespace ftimu::io
