#include "ftimu/io/daemon/serial_port.hpp"

#include <poll.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <utility>

#include <boost/asio/io_context.hpp>
#include <boost/asio/serial_port.hpp>

#include "ftimu/io/common/clock.hpp"

namespace ftimu::io {

struct SerialPort::Impl {
  boost::asio::io_context io;  // never run: the port is only opened and configured through it
  boost::asio::serial_port port{io};
};

SerialPort::SerialPort() : impl_(std::make_unique<Impl>()) {}
SerialPort::~SerialPort() {
  close();
}

std::error_code make_raw(int fd) {
  termios tio{};
  if (::tcgetattr(fd, &tio) != 0) return {errno, std::generic_category()};
  ::cfmakeraw(&tio);
  tio.c_cflag |= CLOCAL | CREAD;  // no modem control: a USB bridge has no carrier line
  tio.c_cc[VMIN] = 0;             // reads never wait: ppoll() does the waiting
  tio.c_cc[VTIME] = 0;
  if (::tcsetattr(fd, TCSANOW, &tio) != 0) return {errno, std::generic_category()};
  return {};
}

std::error_code SerialPort::open(const std::string& path, int baud) {
  close();
  boost::system::error_code ec;
  impl_->port.open(path, ec);
  if (ec) return {ec.value(), std::generic_category()};
  const int fd = impl_->port.native_handle();
  auto fail = [&](std::error_code e) {
    close();
    return e;
  };
  if (::ioctl(fd, TIOCEXCL) != 0) return fail({errno, std::generic_category()});
  impl_->port.set_option(boost::asio::serial_port_base::baud_rate(static_cast<unsigned>(baud)), ec);
  if (ec) return fail({ec.value(), std::generic_category()});
  if (auto e = make_raw(fd)) return fail(e);
  ::tcflush(fd, TCIFLUSH);
  return {};
}

void SerialPort::close() {
  if (!impl_->port.is_open()) return;
  boost::system::error_code ignored;
  impl_->port.close(ignored);
}

bool SerialPort::is_open() const {
  return impl_->port.is_open();
}

int SerialPort::native_handle() const {
  return is_open() ? const_cast<boost::asio::serial_port&>(impl_->port).native_handle() : -1;
}

bool wait_readable(int fd, std::int64_t timeout_ns) {
  pollfd p{fd, POLLIN, 0};
  const timespec ts = to_timespec(timeout_ns < 0 ? 0 : timeout_ns);
  return ::ppoll(&p, 1, &ts, nullptr) > 0 && (p.revents & POLLIN) != 0;
}

SerialPort::ReadResult SerialPort::read(std::span<std::uint8_t> buf, std::int64_t timeout_ns,
                                        int wake_fd) {
  ReadResult r;
  const int fd = native_handle();
  if (fd < 0) {
    r.status = ReadStatus::kLost;
    r.error = EBADF;
    return r;
  }
  pollfd fds[2] = {{fd, POLLIN, 0}, {wake_fd, POLLIN, 0}};
  const timespec ts = to_timespec(timeout_ns < 0 ? 0 : timeout_ns);
  const int n = ::ppoll(fds, wake_fd >= 0 ? 2 : 1, &ts, nullptr);
  if (n < 0) return r;  // EINTR: as a timeout, the caller loops
  if (wake_fd >= 0 && (fds[1].revents & POLLIN)) {
    r.status = ReadStatus::kWoken;
    return r;
  }
  if (n == 0) return r;
  if (fds[0].revents & POLLIN) {
    const ssize_t got = ::read(fd, buf.data(), buf.size());
    if (got > 0) {
      r.status = ReadStatus::kData;
      r.bytes = static_cast<std::size_t>(got);
      return r;
    }
    if (got < 0 && (errno == EAGAIN || errno == EINTR)) return r;
    r.status = ReadStatus::kLost;
    r.error = got == 0 ? 0 : errno;
    return r;
  }
  if (fds[0].revents & (POLLHUP | POLLERR | POLLNVAL)) {
    r.status = ReadStatus::kLost;
    r.error = (fds[0].revents & POLLERR) ? EIO : 0;
  }
  return r;
}

std::size_t SerialPort::write_some(std::span<const std::uint8_t> bytes, int* error) {
  const int fd = native_handle();
  const ssize_t n = fd < 0 ? -1 : ::write(fd, bytes.data(), bytes.size());
  if (n < 0) {
    if (error != nullptr) *error = fd < 0 ? EBADF : errno;
    return 0;
  }
  if (error != nullptr) *error = 0;
  return static_cast<std::size_t>(n);
}

}  // namespace ftimu::io
