#include "ftimu/io/daemon/udp_publisher.hpp"

#include <sys/socket.h>

#include <cerrno>
#include <utility>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/multicast.hpp>
#include <boost/asio/ip/udp.hpp>

namespace ftimu::io {

namespace ip = boost::asio::ip;

struct UdpPublisher::Endpoint {
  explicit Endpoint(const DaemonEndpointConfig& c)
      : socket(io),
        to(ip::make_address_v4(c.address), static_cast<unsigned short>(c.port)),
        version(c.version) {
    socket.open(ip::udp::v4());
    socket.non_blocking(true);
    if (to.address().is_multicast()) {
      socket.set_option(
          ip::multicast::outbound_interface(ip::make_address_v4(c.multicast_interface)));
      socket.set_option(ip::multicast::hops(c.multicast_ttl));
      socket.set_option(ip::multicast::enable_loopback(c.multicast_loopback));
    }
  }
  boost::asio::io_context io;  // never run: sockets are used synchronously, non-blocking
  ip::udp::socket socket;
  ip::udp::endpoint to;
  int version;  // of the datagram it gets
  std::atomic<std::uint64_t> sent{0}, dropped{0}, errors{0};
  std::atomic<int> last_error{0};
};

UdpPublisher::UdpPublisher(const std::vector<DaemonEndpointConfig>& endpoints) {
  for (const auto& e : endpoints) endpoints_.push_back(std::make_unique<Endpoint>(e));
}

UdpPublisher::~UdpPublisher() = default;

std::size_t UdpPublisher::size() const {
  return endpoints_.size();
}

bool UdpPublisher::wants_version(int version) const {
  for (const auto& e : endpoints_)
    if (e->version == version) return true;
  return false;
}

UdpPublisher::SendResult UdpPublisher::send(std::span<const std::uint8_t> datagram) {
  return send(datagram, datagram);
}

UdpPublisher::SendResult UdpPublisher::send(std::span<const std::uint8_t> v1,
                                            std::span<const std::uint8_t> v2) {
  SendResult r;
  for (auto& e : endpoints_) {
    const std::span<const std::uint8_t> datagram = e->version == 2 ? v2 : v1;
    boost::system::error_code ec;
    e->socket.send_to(boost::asio::buffer(datagram.data(), datagram.size()), e->to, MSG_DONTWAIT,
                      ec);
    if (!ec) {
      e->sent.fetch_add(1, std::memory_order_relaxed);
      ++r.sent;
    } else if (ec == boost::asio::error::would_block || ec == boost::asio::error::try_again ||
               ec.value() == ENOBUFS) {
      e->dropped.fetch_add(1, std::memory_order_relaxed);
      ++r.dropped;
    } else {
      e->errors.fetch_add(1, std::memory_order_relaxed);
      e->last_error.store(ec.value(), std::memory_order_relaxed);
      ++r.failed;
    }
  }
  return r;
}

UdpEndpointStats UdpPublisher::stats(std::size_t i) const {
  const Endpoint& e = *endpoints_[i];
  return {e.sent.load(std::memory_order_relaxed), e.dropped.load(std::memory_order_relaxed),
          e.errors.load(std::memory_order_relaxed), e.last_error.load(std::memory_order_relaxed)};
}

}  // namespace ftimu::io
