// UDP publisher: every endpoint gets every datagram, sends never block, and
// failures are counted per endpoint instead of being fatal.
#include <catch2/catch.hpp>

#include <chrono>

#include "ftimu/client.hpp"
#include "ftimu/io/common/clock.hpp"
#include "ftimu/io/daemon/udp_publisher.hpp"

using namespace ftimu;
using namespace std::chrono_literals;

namespace {
std::array<std::uint8_t, Datagram::kSize> wire(std::uint32_t seq) {
  Datagram d;
  d.sequence = seq;
  d.publish_time_ns = io::monotonic_ns();
  d.imu_count = 2;
  std::array<std::uint8_t, Datagram::kSize> b{};
  encode(d, b);
  return b;
}
// Two subscribers on this host and an endpoint for each (version 1 unless changed).
struct TwoSubscribers {
  boost::asio::io_context io;
  client::Subscriber a{io, {"127.0.0.1", 0, "", "0.0.0.0"}};
  client::Subscriber b{io, {"127.0.0.1", 0, "", "0.0.0.0"}};
  DaemonEndpointConfig ea, eb;
  TwoSubscribers() {
    ea.port = a.local_port();
    eb.port = b.local_port();
  }
};
}  // namespace

TEST_CASE("udp publisher: every endpoint receives every datagram", "[udp_publisher]") {
  TwoSubscribers s;
  auto& [io, a, b, ea, eb] = s;
  io::UdpPublisher pub({ea, eb});
  REQUIRE(pub.size() == 2);
  for (std::uint32_t i = 0; i < 50; ++i) {
    const auto r = pub.send(wire(i));
    CHECK(r.sent == 2);
  }
  for (std::uint32_t i = 0; i < 50; ++i) {
    auto ra = a.receive(500ms);
    auto rb = b.receive(500ms);
    REQUIRE(ra);
    REQUIRE(rb);
    CHECK(ra->datagram.sequence == i);
    CHECK(rb->datagram.sequence == i);
  }
  CHECK(pub.stats(0).sent == 50);
  CHECK(pub.stats(1).dropped == 0);
}

TEST_CASE("udp publisher: each endpoint gets the datagram version it is configured for",
          "[udp_publisher]") {
  TwoSubscribers s;
  s.eb.version = 2;
  io::UdpPublisher pub({s.ea, s.eb});
  client::Subscriber& a = s.a;
  client::Subscriber& b = s.b;
  CHECK(pub.wants_version(1));
  CHECK(pub.wants_version(2));
  Datagram d;
  d.sequence = 7;
  d.publish_time_ns = io::monotonic_ns();
  d.imu_count = 2;
  d.condition.heading_unaided = true;
  std::array<std::uint8_t, Datagram::kSize> v1{};
  std::array<std::uint8_t, Datagram::kSizeV2> v2{};
  encode(d, v1);
  REQUIRE(encode(d, 2, v2) == Datagram::kSizeV2);
  CHECK(pub.send(v1, v2).sent == 2);
  auto ra = a.receive(500ms);
  auto rb = b.receive(500ms);
  REQUIRE(ra);
  REQUIRE(rb);
  CHECK(ra->datagram.version == 1);
  CHECK_FALSE(ra->datagram.condition.heading_unaided);  // version 1 has no room for it
  CHECK(rb->datagram.version == 2);
  CHECK(rb->datagram.condition.heading_unaided);
  CHECK(rb->datagram.sequence == 7);
}

TEST_CASE("udp publisher: multicast to a group on this host", "[udp_publisher]") {
  boost::asio::io_context io;
  std::unique_ptr<client::Subscriber> sub;
  try {
    sub = std::make_unique<client::Subscriber>(
        io, client::SubscriberOptions{"0.0.0.0", 0, "239.255.46.60", "127.0.0.1"});
  } catch (const boost::system::system_error& e) {
    WARN("no multicast on this host's loopback (" << e.what() << "): skipped");
    return;
  }
  DaemonEndpointConfig e;
  e.address = "239.255.46.60";
  e.port = sub->local_port();
  e.multicast_interface = "127.0.0.1";
  io::UdpPublisher pub({e});
  pub.send(wire(7));
  auto r = sub->receive(500ms);
  REQUIRE(r);
  CHECK(r->datagram.sequence == 7);
}

TEST_CASE("udp publisher: a full socket buffer drops, never stalls", "[udp_publisher]") {
  // Nobody reads this socket: its receive buffer fills, the kernel then drops
  // on the receiving side, and the sender must go on at once every time.
  boost::asio::io_context io;
  boost::asio::ip::udp::socket sink(
      io, boost::asio::ip::udp::endpoint(boost::asio::ip::make_address("127.0.0.1"), 0));
  sink.set_option(boost::asio::socket_base::receive_buffer_size(4096));
  DaemonEndpointConfig e;
  e.port = sink.local_endpoint().port();
  io::UdpPublisher pub({e});
  const auto w = wire(1);
  const std::int64_t t0 = io::monotonic_ns();
  for (int i = 0; i < 20000; ++i) pub.send(w);
  const double per_send_us = static_cast<double>(io::monotonic_ns() - t0) / 20000 / 1000.0;
  const auto s = pub.stats(0);
  CHECK(s.sent + s.dropped + s.errors == 20000);
  CHECK(per_send_us < 200.0);  // a blocking send would wait for a reader that never comes
}

TEST_CASE("udp publisher: an unreachable endpoint is counted, others still served",
          "[udp_publisher]") {
  boost::asio::io_context io;
  client::Subscriber a(io, {"127.0.0.1", 0, "", "0.0.0.0"});
  DaemonEndpointConfig bad, good;
  bad.address = "127.0.0.1";  // port 0: sendto fails with EINVAL on Linux
  good.port = a.local_port();
  bad.port = 0;
  io::UdpPublisher pub({bad, good});
  const auto r = pub.send(wire(3));
  CHECK(r.failed == 1);
  CHECK(r.sent == 1);
  CHECK(pub.stats(0).errors == 1);
  CHECK(pub.stats(0).last_error != 0);
  REQUIRE(a.receive(500ms));
}
