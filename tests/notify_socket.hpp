// A stand-in for systemd's notification socket: binds an AF_UNIX datagram
// socket and keeps every message received, with its CLOCK_MONOTONIC time.
#pragma once

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <atomic>
#include <cstring>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "ftimu/io/common/clock.hpp"

namespace ftimu::test {

struct Notification {
  std::string text;
  std::int64_t t_ns = 0;
};

class NotifySocket {
 public:
  explicit NotifySocket(const std::string& path) : path_(path) {
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    if (fd_ < 0 || path.size() >= sizeof a.sun_path) throw std::runtime_error("notify socket");
    std::memcpy(a.sun_path, path.c_str(), path.size());
    if (::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0)
      throw std::runtime_error("bind " + path + ": " + std::strerror(errno));
    thread_ = std::thread([this] { loop(); });
  }
  ~NotifySocket() {
    stop_ = true;
    thread_.join();
    ::close(fd_);
    ::unlink(path_.c_str());
  }
  NotifySocket(const NotifySocket&) = delete;
  NotifySocket& operator=(const NotifySocket&) = delete;

  const std::string& path() const { return path_; }
  std::vector<Notification> received() const {
    std::lock_guard<std::mutex> g(mutex_);
    return received_;
  }
  // Times of the messages that contain `text`.
  std::vector<std::int64_t> times_of(const std::string& text) const {
    std::vector<std::int64_t> t;
    for (const Notification& n : received())
      if (n.text.find(text) != std::string::npos) t.push_back(n.t_ns);
    return t;
  }

 private:
  void loop() {
    char buf[4096];
    while (!stop_) {
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 20) <= 0) continue;
      const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
      if (n <= 0) continue;
      std::lock_guard<std::mutex> g(mutex_);
      received_.push_back({std::string(buf, static_cast<std::size_t>(n)), io::monotonic_ns()});
    }
  }

  std::string path_;
  int fd_ = -1;
  std::atomic<bool> stop_{false};
  mutable std::mutex mutex_;
  std::vector<Notification> received_;
  std::thread thread_;
};

}  // namespace ftimu::test
