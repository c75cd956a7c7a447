// Serial port wrapper on pseudo-terminals: raw bytes (no cooking of CR/LF or
// 0x00), flushed stale input, exclusive open, hang-up detected as a lost link,
// stop wake-up and timeouts.
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <sys/eventfd.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <array>
#include <chrono>

#include "ftimu/io/common/clock.hpp"
#include "ftimu/io/daemon/serial_port.hpp"
#include "ftimu/io/sim/pty.hpp"

using namespace ftimu::io;
using Status = SerialPort::ReadStatus;

namespace {
std::vector<std::uint8_t> read_all(SerialPort& p, std::size_t want) {
  std::vector<std::uint8_t> got;
  std::array<std::uint8_t, 256> buf{};
  for (int i = 0; i < 50 && got.size() < want; ++i) {
    const auto r = p.read(buf, 20'000'000, -1);
    if (r.status == Status::kData)
      got.insert(got.end(), buf.begin(), buf.begin() + static_cast<long>(r.bytes));
  }
  return got;
}
}  // namespace

TEST_CASE("serial: bytes pass raw, stale input is flushed at open", "[serial]") {
  PtyPair pty;
  const std::uint8_t stale[] = {1, 2, 3};
  REQUIRE(::write(pty.master(), stale, 3) == 3);
  SerialPort port;
  REQUIRE_FALSE(port.open(pty.path(), 921600));
  const std::uint8_t data[] = {'\r', '\n', 0x00, 0x03, 0x11, 0x13, 0x7F, 0xFD, 0xFE, 0xFF, '\n'};
  REQUIRE(::write(pty.master(), data, sizeof data) == static_cast<ssize_t>(sizeof data));
  const auto got = read_all(port, sizeof data);
  CHECK(got == std::vector<std::uint8_t>(std::begin(data), std::end(data)));
}

TEST_CASE("serial: timeout, wake-up and a hang-up as a lost link", "[serial]") {
  PtyPair pty;
  SerialPort port;
  REQUIRE_FALSE(port.open(pty.path(), 115200));
  std::array<std::uint8_t, 64> buf{};
  const std::int64_t t0 = monotonic_ns();
  CHECK(port.read(buf, 30'000'000, -1).status == Status::kTimeout);
  CHECK(monotonic_ns() - t0 >= 29'000'000);

  const int wake = ::eventfd(0, EFD_NONBLOCK);
  const std::uint64_t one = 1;
  REQUIRE(::write(wake, &one, sizeof one) == 8);
  CHECK(port.read(buf, 1'000'000'000, wake).status == Status::kWoken);
  ::close(wake);

  pty.close();  // unplug
  const auto r = port.read(buf, 100'000'000, -1);
  CHECK(r.status == Status::kLost);
  port.close();
  CHECK_FALSE(port.is_open());
}

TEST_CASE("serial: open errors are returned, not thrown", "[serial]") {
  SerialPort port;
  const std::error_code e = port.open("/nonexistent/ttyFTIMU", 921600);
  CHECK(e.value() == ENOENT);
  CHECK_FALSE(port.is_open());
  PtyPair pty;
  CHECK(port.open(pty.path(), 12345678).value() != 0);  // no such baud
  CHECK_FALSE(port.is_open());
}

TEST_CASE("serial: the open is exclusive (TIOCEXCL)", "[serial]") {
  PtyPair pty;
  SerialPort port;
  REQUIRE_FALSE(port.open(pty.path(), 921600));
  const int fd = ::open(pty.path().c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
  if (::geteuid() == 0) {
    // CAP_SYS_ADMIN overrides TIOCEXCL: as root only the flag itself can be checked.
    if (fd >= 0) ::close(fd);
    int excl = 0;
    REQUIRE(::ioctl(port.native_handle(), TIOCGEXCL, &excl) == 0);
    CHECK(excl == 1);
  } else {
    CHECK(fd < 0);
    CHECK(errno == EBUSY);
    if (fd >= 0) ::close(fd);
  }
}

TEST_CASE("serial: a pty behind a symlink is replugged under the same name", "[serial]") {
  const std::string link = "/tmp/ftimu-test-serial-link-" + std::to_string(::getpid());
  PtyPair pty(link);
  const std::string first = pty.slave_path();
  SerialPort port;
  REQUIRE_FALSE(port.open(link, 921600));
  pty.reopen();
  std::array<std::uint8_t, 16> buf{};
  CHECK(port.read(buf, 100'000'000, -1).status == Status::kLost);
  port.close();
  REQUIRE_FALSE(port.open(link, 921600));
  const std::uint8_t b = 0x42;
  REQUIRE(::write(pty.master(), &b, 1) == 1);
  CHECK(read_all(port, 1) == std::vector<std::uint8_t>{0x42});
}
