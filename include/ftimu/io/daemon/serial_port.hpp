// One IMU serial link (UART, USB CDC-ACM, or a pseudo-terminal in tests):
// opened with Boost.Asio's serial_port, then put in raw mode (cfmakeraw), made
// exclusive (TIOCEXCL, so a second reader cannot steal bytes) and flushed of
// stale input (bytes that waited in the driver would get a wrong time stamp).
//
// Reading waits with ppoll() on the port and a wake-up descriptor together:
// one system call, no allocation, and a stop request interrupts it at once.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <system_error>

namespace ftimu::io {

class SerialPort {
 public:
  enum class ReadStatus : std::uint8_t {
    kData,     // `bytes` > 0 were read
    kTimeout,  // nothing within the timeout
    kWoken,    // the wake-up descriptor became readable
    kLost,     // hang-up, end of file or an I/O error: close and reopen
  };
  struct ReadResult {
    ReadStatus status = ReadStatus::kTimeout;
    std::size_t bytes = 0;
    int error = 0;  // errno for kLost (0: end of file / hang-up)
  };

  SerialPort();
  ~SerialPort();
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;

  // Opens `path` at `baud` bit/s; returns the error instead of throwing (the
  // reader retries). A baud the driver does not know is an error; a
  // pseudo-terminal accepts any standard rate.
  std::error_code open(const std::string& path, int baud);
  void close();
  bool is_open() const;
  int native_handle() const;

  // Waits up to `timeout_ns` for data or for `wake_fd` (-1: none), then reads
  // what is available into `buf`.
  ReadResult read(std::span<std::uint8_t> buf, std::int64_t timeout_ns, int wake_fd);

  // Non-blocking write of as much as the driver takes now (emulator side).
  std::size_t write_some(std::span<const std::uint8_t> bytes, int* error = nullptr);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Waits up to `timeout_ns` for `fd` to become readable (true) or not (false).
bool wait_readable(int fd, std::int64_t timeout_ns);

// Puts an open terminal descriptor in raw mode (cfmakeraw, VMIN 0, VTIME 0).
std::error_code make_raw(int fd);

}  // namespace ftimu::io
