// A pseudo-terminal pair: the emulator writes IMU frames into the master, the
// daemon opens the slave as if it were a serial device. An optional symlink
// gives the slave a stable name (as udev's /dev/serial/by-id/ links do), so a
// "replugged" device (a new pair) keeps the path the daemon is configured with.
#pragma once

#include <string>

namespace ftimu::io {

class PtyPair {
 public:
  // Opens a new pair in raw mode; `link` (may be empty) is (re)pointed at the
  // slave atomically. Throws std::system_error.
  explicit PtyPair(std::string link = {});
  ~PtyPair();
  PtyPair(const PtyPair&) = delete;
  PtyPair& operator=(const PtyPair&) = delete;

  int master() const { return master_; }
  const std::string& slave_path() const { return slave_path_; }
  // The path to give the daemon: the link if any, else the slave.
  const std::string& path() const { return link_.empty() ? slave_path_ : link_; }
  bool is_open() const { return master_ >= 0; }

  // "Unplug": closes the master, so the reader sees a hang-up (EIO). The link stays.
  void close();
  // "Replug": a new pair behind the same link.
  void reopen();

 private:
  void open_pair();
  std::string link_;
  std::string slave_path_;
  int master_ = -1;
  int slave_ = -1;  // kept open so that the raw settings persist until the daemon opens it
};

}  // namespace ftimu::io
