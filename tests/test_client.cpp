// Subscriber client over loopback UDP: decoding, validation, gap detection,
// blocking and asynchronous reception.
#include <catch2/catch.hpp>

#include <chrono>
#include <thread>
#include <vector>

#include "ftimu/client.hpp"

using namespace ftimu;
using namespace std::chrono_literals;
namespace ip = boost::asio::ip;

namespace {

Datagram numbered(std::uint32_t seq, std::int64_t publish_ns) {
  Datagram d;
  d.sequence = seq;
  d.publish_time_ns = publish_ns;
  d.sample_time_ns = publish_ns - 1000;
  d.status = Datagram::SystemStatus::ok;
  d.source = Datagram::Source::blend;
  d.imu_count = 2;
  d.q = {0.0, 1.0, 0.0, 0.0};
  return d;
}

class Sender {
 public:
  Sender(boost::asio::io_context& io, std::uint16_t port)
      : socket_(io, ip::udp::endpoint(ip::udp::v4(), 0)),
        to_(ip::make_address("127.0.0.1"), port) {}

  void send(const Datagram& d) {
    std::array<std::uint8_t, Datagram::kSize> b{};
    encode(d, b);
    socket_.send_to(boost::asio::buffer(b), to_);
  }
  void send_raw(std::span<const std::uint8_t> bytes) {
    socket_.send_to(boost::asio::buffer(bytes.data(), bytes.size()), to_);
  }

 private:
  ip::udp::socket socket_;
  ip::udp::endpoint to_;
};

client::SubscriberOptions loopback() {
  client::SubscriberOptions o;
  o.bind_address = "127.0.0.1";
  o.port = 0;  // the kernel picks a free port
  return o;
}

}  // namespace

TEST_CASE("sequence tracker: gaps, stale datagrams and daemon restarts", "[client]") {
  client::SequenceTracker t;
  CHECK(t.update(10, 100).accept);
  auto v = t.update(11, 200);
  CHECK((v.accept && v.lost_before == 0 && !v.restart));
  v = t.update(15, 300);
  CHECK((v.accept && v.lost_before == 3));
  CHECK_FALSE(t.update(14, 250).accept);  // older: a reordered datagram
  CHECK_FALSE(t.update(15, 300).accept);  // duplicate
  v = t.update(0, 400);                   // restart: sequence from 0, clock goes on
  CHECK((v.accept && v.restart && v.lost_before == 0));
  v = t.update(0xFFFFFFFFu, 500);
  CHECK(v.restart);
  v = t.update(1, 600);  // wrap: 0 is missing
  CHECK((v.accept && v.lost_before == 1 && !v.restart));
}

TEST_CASE("client receives datagrams over loopback and reports gaps", "[client]") {
  boost::asio::io_context io;
  client::Subscriber sub(io, loopback());
  Sender tx(io, sub.local_port());

  tx.send(numbered(1, 1'000));
  tx.send(numbered(2, 2'000));
  const std::array<std::uint8_t, 10> junk{'n', 'o', 't', ' ', 'o', 'u', 'r', 's', 0, 0};
  tx.send_raw(junk);
  std::array<std::uint8_t, Datagram::kSize> corrupt{};
  encode(numbered(3, 3'000), corrupt);
  corrupt[100] ^= 0x40;
  tx.send_raw(corrupt);
  tx.send(numbered(5, 5'000));
  tx.send(numbered(4, 4'000));  // late: older than 5, dropped

  std::vector<client::Received> got;
  while (auto r = sub.receive(200ms)) got.push_back(*r);

  REQUIRE(got.size() == 3);
  CHECK(got[0].datagram == numbered(1, 1'000));
  CHECK(got[1].datagram.sequence == 2);
  CHECK(got[2].datagram.sequence == 5);
  CHECK(got[2].lost_before == 2);
  CHECK(got[0].sender.address() == ip::make_address("127.0.0.1"));
  const client::SubscriberStats& s = sub.stats();
  CHECK(s.received == 6);
  CHECK(s.accepted == 3);
  CHECK(s.bad_magic == 1);
  CHECK(s.bad_crc == 1);
  CHECK(s.stale == 1);
  CHECK(s.sequence_gaps == 1);
  CHECK(s.lost == 2);
}

TEST_CASE("client receive() times out when nothing arrives", "[client]") {
  boost::asio::io_context io;
  client::Subscriber sub(io, loopback());
  const auto t0 = std::chrono::steady_clock::now();
  CHECK_FALSE(sub.receive(50ms));
  CHECK(std::chrono::steady_clock::now() - t0 >= 50ms);
}

TEST_CASE("client rejects an oversized datagram instead of truncating it", "[client]") {
  boost::asio::io_context io;
  client::Subscriber sub(io, loopback());
  Sender tx(io, sub.local_port());
  std::array<std::uint8_t, Datagram::kSize + 8> big{};
  encode(numbered(1, 1), std::span<std::uint8_t, Datagram::kSize>(big.data(), Datagram::kSize));
  tx.send_raw(big);
  CHECK_FALSE(sub.receive(100ms));
  CHECK(sub.stats().bad_size == 1);
}

TEST_CASE("client delivers datagrams asynchronously through the io_context", "[client]") {
  boost::asio::io_context io;
  client::Subscriber sub(io, loopback());
  Sender tx(io, sub.local_port());
  std::vector<std::uint32_t> seqs;
  sub.async_receive([&](const client::Received& r) {
    seqs.push_back(r.datagram.sequence);
    if (seqs.size() == 20) sub.stop();
  });
  std::thread sender([&] {
    for (std::uint32_t i = 0; i < 20; ++i) {
      tx.send(numbered(i, 1000 + i));
      std::this_thread::sleep_for(1ms);
    }
  });
  io.run_for(3s);
  sender.join();
  REQUIRE(seqs.size() == 20);
  for (std::uint32_t i = 0; i < 20; ++i) CHECK(seqs[i] == i);
  CHECK(sub.stats().sequence_gaps == 0);
}
