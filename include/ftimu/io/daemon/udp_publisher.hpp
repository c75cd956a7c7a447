// Sends each output datagram to every configured UDP endpoint (unicast or IPv4
// multicast), never blocking: a full socket buffer drops that datagram for that
// endpoint and counts it, because a late attitude is worth less than the next
// one. Sockets are opened and configured at start-up (exceptions there only).
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "ftimu/core/config/daemon_config.hpp"

namespace ftimu::io {

struct UdpEndpointStats {
  std::uint64_t sent = 0;
  std::uint64_t dropped = 0;  // socket buffer full (EAGAIN, ENOBUFS)
  std::uint64_t errors = 0;   // any other failure (no route, refused, ...)
  int last_error = 0;         // errno of the last failure
};

class UdpPublisher {
 public:
  // Throws std::system_error / boost::system::system_error if a socket cannot be set up.
  explicit UdpPublisher(const std::vector<DaemonEndpointConfig>& endpoints);
  ~UdpPublisher();
  UdpPublisher(const UdpPublisher&) = delete;
  UdpPublisher& operator=(const UdpPublisher&) = delete;

  struct SendResult {
    int sent = 0;
    int dropped = 0;
    int failed = 0;
  };
  // To every endpoint; wait-free apart from the sendto() calls (MSG_DONTWAIT).
  SendResult send(std::span<const std::uint8_t> datagram);
  // The same datagram as versions 1 and 2: each endpoint gets the one it is configured
  // for (DaemonEndpointConfig::version).
  SendResult send(std::span<const std::uint8_t> v1, std::span<const std::uint8_t> v2);
  bool wants_version(int version) const;  // whether an endpoint is configured for it

  std::size_t size() const;
  // Safe from any thread (relaxed atomics).
  UdpEndpointStats stats(std::size_t endpoint) const;

 private:
  struct Endpoint;
  std::vector<std::unique_ptr<Endpoint>> endpoints_;
};

}  // namespace ftimu::io
