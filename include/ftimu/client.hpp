// Subscriber client for the ftimu output datagram. Header-only: a controller
// needs only the ftimu headers and Boost (Asio, header-only in 1.74) plus
// -pthread. See docs/PROTOCOL.md for the wire format.
//
//   boost::asio::io_context io;
//   ftimu::client::Subscriber sub(io, {.port = 14660});
//   while (auto r = sub.receive(std::chrono::milliseconds(50))) use(r->datagram);
//
// or, event-driven: sub.async_receive(callback); io.run();
#pragma once

#include <poll.h>

#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <utility>

// After <utility>: Boost 1.74's asio/awaitable.hpp uses std::exchange without
// including it, which GCC 12 in C++20 mode rejects.
#include <boost/asio.hpp>

#include "ftimu/core/protocol/datagram.hpp"

namespace ftimu::client {

struct SubscriberOptions {
  std::string bind_address = "0.0.0.0";
  std::uint16_t port = 14660;                   // 0: let the kernel pick (see local_port())
  std::string multicast_group;                  // empty: unicast only
  std::string multicast_interface = "0.0.0.0";  // address of the interface to join on
};

struct SubscriberStats {
  std::uint64_t received = 0;  // datagrams read from the socket
  std::uint64_t accepted = 0;  // valid, newer than the previous one, delivered
  std::uint64_t bad_magic = 0;
  std::uint64_t unsupported_version = 0;
  std::uint64_t bad_size = 0;
  std::uint64_t bad_crc = 0;
  std::uint64_t bad_field = 0;
  std::uint64_t stale = 0;          // duplicate or older than one already delivered: dropped
  std::uint64_t sequence_gaps = 0;  // times one or more datagrams went missing
  std::uint64_t lost = 0;           // datagrams missing in total
  std::uint64_t restarts = 0;       // sequence restarted (daemon restarted)
  std::uint64_t socket_errors = 0;
};

// Orders datagrams by publish time (CLOCK_MONOTONIC of the sender) and counts
// gaps by sequence number. Publish time, not the sequence, decides what is
// stale: after a daemon restart the sequence starts again from 0 but the
// monotonic clock keeps going, so new data is not mistaken for old.
class SequenceTracker {
 public:
  struct Verdict {
    bool accept = false;
    std::uint32_t lost_before = 0;  // datagrams missing just before this one
    bool restart = false;
  };

  Verdict update(std::uint32_t sequence, std::int64_t publish_time_ns) {
    Verdict v;
    if (have_ && publish_time_ns <= last_time_) return v;  // stale or duplicate
    v.accept = true;
    if (have_) {
      const std::uint32_t step = sequence - last_seq_;  // modulo 2^32
      if (step == 0 || step >= 0x80000000u) {
        v.restart = true;
      } else {
        v.lost_before = step - 1;
      }
    }
    have_ = true;
    last_seq_ = sequence;
    last_time_ = publish_time_ns;
    return v;
  }

 private:
  bool have_ = false;
  std::uint32_t last_seq_ = 0;
  std::int64_t last_time_ = 0;
};

struct Received {
  Datagram datagram;
  std::uint32_t lost_before = 0;  // datagrams missing between the previous one and this
  boost::asio::ip::udp::endpoint sender;
};

class Subscriber {
 public:
  using Callback = std::function<void(const Received&)>;

  // Throws boost::system::system_error if the socket cannot be opened, bound
  // or joined to the multicast group.
  Subscriber(boost::asio::io_context& io, const SubscriberOptions& options) : socket_(io) {
    namespace ip = boost::asio::ip;
    const ip::udp::endpoint local(ip::make_address(options.bind_address), options.port);
    socket_.open(local.protocol());
    if (!options.multicast_group.empty()) {
      // Several subscribers on one host may listen to the same group.
      socket_.set_option(ip::udp::socket::reuse_address(true));
    }
    socket_.bind(local);
    if (!options.multicast_group.empty()) {
      socket_.set_option(
          ip::multicast::join_group(ip::make_address(options.multicast_group).to_v4(),
                                    ip::make_address(options.multicast_interface).to_v4()));
    }
  }

  std::uint16_t local_port() const { return socket_.local_endpoint().port(); }
  const SubscriberStats& stats() const { return stats_; }

  // Blocks up to `timeout` for the next valid, newer datagram; invalid and
  // stale ones are counted and skipped. Not to be mixed with async_receive().
  std::optional<Received> receive(std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    socket_.non_blocking(true);
    for (;;) {
      boost::system::error_code ec;
      boost::asio::ip::udp::endpoint from;
      const std::size_t n = socket_.receive_from(boost::asio::buffer(buf_), from, 0, ec);
      if (!ec) {
        if (auto r = accept(n, from)) return r;
        continue;
      }
      if (ec != boost::asio::error::would_block && ec != boost::asio::error::try_again) {
        ++stats_.socket_errors;
        return std::nullopt;
      }
      const auto left =
          std::chrono::ceil<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) return std::nullopt;
      pollfd pfd{socket_.native_handle(), POLLIN, 0};
      (void)::poll(&pfd, 1, static_cast<int>(left.count()));  // EINTR: just loop
    }
  }

  // Calls `on_datagram` from the io_context's thread for every valid, newer
  // datagram until stop().
  void async_receive(Callback on_datagram) {
    on_datagram_ = std::move(on_datagram);
    running_ = true;
    start_receive();
  }

  void stop() {
    running_ = false;
    boost::system::error_code ignored;
    socket_.cancel(ignored);
  }

 private:
  void start_receive() {
    socket_.async_receive_from(boost::asio::buffer(buf_), from_,
                               [this](const boost::system::error_code& ec, std::size_t n) {
                                 if (ec == boost::asio::error::operation_aborted) return;
                                 if (ec) {
                                   ++stats_.socket_errors;
                                 } else if (auto r = accept(n, from_)) {
                                   on_datagram_(*r);
                                 }
                                 if (running_) start_receive();
                               });
  }

  std::optional<Received> accept(std::size_t n, const boost::asio::ip::udp::endpoint& from) {
    ++stats_.received;
    DatagramError error = DatagramError::none;
    auto d = decode_datagram(std::span<const std::uint8_t>(buf_.data(), n), &error);
    if (!d) {
      switch (error) {
        case DatagramError::bad_magic:
          ++stats_.bad_magic;
          break;
        case DatagramError::unsupported_version:
          ++stats_.unsupported_version;
          break;
        case DatagramError::bad_size:
          ++stats_.bad_size;
          break;
        case DatagramError::bad_crc:
          ++stats_.bad_crc;
          break;
        case DatagramError::bad_field:
        case DatagramError::none:
          ++stats_.bad_field;
          break;
      }
      return std::nullopt;
    }
    const SequenceTracker::Verdict v = tracker_.update(d->sequence, d->publish_time_ns);
    if (!v.accept) {
      ++stats_.stale;
      return std::nullopt;
    }
    if (v.restart) ++stats_.restarts;
    if (v.lost_before > 0) {
      ++stats_.sequence_gaps;
      stats_.lost += v.lost_before;
    }
    ++stats_.accepted;
    return Received{*d, v.lost_before, from};
  }

  boost::asio::ip::udp::socket socket_;
  // Larger than a datagram so that an oversized one is seen as such (bad_size)
  // instead of being silently cut to the expected length.
  std::array<std::uint8_t, 2048> buf_{};
  boost::asio::ip::udp::endpoint from_;
  SequenceTracker tracker_;
  SubscriberStats stats_;
  Callback on_datagram_;
  bool running_ = false;
};

}  // namespace ftimu::client
