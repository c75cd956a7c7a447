// The daemon's MAVLink output end to end, read with our own parser: the frames
// the voter thread counts as sent are the frames that arrive, one per UDP
// datagram, in sequence and at the configured rates, while the native datagram
// goes on beside them. The same output read by an independent decoder is the
// ctest "mavlink output decoded by node-mavlink" (tests/node_mavlink).
#include <catch2/catch.hpp>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include "daemon_harness.hpp"
#include "ftimu/core/protocol/mavlink.hpp"

using namespace ftimu;
using ftimu::test::DaemonHarness;

namespace {

// A loopback UDP socket on a port the kernel picks; receive() waits 20 ms at most.
class UdpSink {
 public:
  UdpSink() : fd_(::socket(AF_INET, SOCK_DGRAM, 0)) {
    REQUIRE(fd_ >= 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    REQUIRE(::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0);
    socklen_t len = sizeof a;
    REQUIRE(::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len) == 0);
    port_ = ntohs(a.sin_port);
    const timeval tv{0, 20'000};
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  }
  ~UdpSink() { ::close(fd_); }
  UdpSink(const UdpSink&) = delete;
  UdpSink& operator=(const UdpSink&) = delete;

  int port() const { return port_; }
  // One datagram's bytes; empty on timeout.
  std::vector<std::uint8_t> receive() {
    std::array<std::uint8_t, 512> b{};
    const ssize_t n = ::recv(fd_, b.data(), b.size(), 0);
    return n > 0 ? std::vector<std::uint8_t>(b.begin(), b.begin() + n)
                 : std::vector<std::uint8_t>{};
  }

 private:
  int fd_;
  int port_ = 0;
};

}  // namespace

TEST_CASE("daemon e2e: MAVLink output arrives as counted, in sequence, at its rates",
          "[daemon_e2e]") {
  sim::Scenario s;
  s.duration = 3.0;
  s.seed = 5;
  DaemonHarness h(VoteMode::kDuplex, ImuProtocol::kMavlink, s);
  UdpSink sink;
  MavlinkOutputConfig& m = h.config().daemon.mavlink;
  m.enabled = true;
  m.port = sink.port();
  m.rate = 40.0;
  m.heartbeat_rate = 4.0;

  std::atomic<bool> stop{false};
  std::vector<MavlinkFrame> frames;
  std::size_t datagrams = 0;
  MavlinkParser parser;
  std::thread rx([&] {
    while (!stop.load()) {
      const std::vector<std::uint8_t> d = sink.receive();
      if (d.empty()) continue;
      ++datagrams;
      parser.feed(d, [&](const MavlinkFrame& f) { frames.push_back(f); });
    }
  });
  h.run();  // plays the flight, then stops the daemon
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  stop = true;
  rx.join();

  const io::VoterStatus& v = h.daemon().voter();
  INFO(h.daemon().stats_line());
  CHECK(parser.counters().crc_errors == 0);
  CHECK(parser.counters().header_errors == 0);
  CHECK(parser.pending() == 0);
  CHECK(frames.size() == datagrams);  // one frame per datagram
  CHECK(frames.size() == v.mavlink_frames.load());
  CHECK(v.mavlink_dropped.load() == 0);
  CHECK(v.mavlink_errors.load() == 0);
  CHECK(h.daemon().stats_line().find("mavlink frames " + std::to_string(frames.size())) !=
        std::string::npos);
  CHECK(h.received().size() > 400);  // the native datagram at 200 Hz beside it

  int gaps = 0;
  for (std::size_t i = 1; i < frames.size(); ++i)
    gaps += frames[i].seq != static_cast<std::uint8_t>(frames[i - 1].seq + 1);
  CHECK(gaps == 0);

  std::vector<MavAttitudeQuaternion> att;
  int heartbeats = 0;
  for (const MavlinkFrame& f : frames) {
    CHECK(f.sysid == 1);
    CHECK(f.compid == 1);
    if (const auto a = decode_attitude_quaternion(f)) att.push_back(*a);
    if (decode_heartbeat(f)) ++heartbeats;
  }
  // The daemon ran about 3.2 s (flight plus drain); heartbeats by publish time.
  CHECK(heartbeats >= 11);
  CHECK(heartbeats <= 15);
  REQUIRE(att.size() > 50);
  const double span_s = (att.back().time_boot_ms - att.front().time_boot_ms) / 1000.0;
  CHECK(static_cast<double>(att.size() - 1) / span_s == Approx(40.0).epsilon(0.05));
  for (const MavAttitudeQuaternion& a : att) {
    const double n =
        std::sqrt(a.q[0] * a.q[0] + a.q[1] * a.q[1] + a.q[2] * a.q[2] + a.q[3] * a.q[3]);
    CHECK(n == Approx(1.0).epsilon(1e-5));
  }
}
