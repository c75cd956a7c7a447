#include "ftimu/io/sim/pty.hpp"

#include <fcntl.h>
#include <stdlib.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <system_error>

#include "ftimu/io/daemon/serial_port.hpp"

namespace ftimu::io {

namespace {
[[noreturn]] void fail(const std::string& what) {
  throw std::system_error(errno, std::generic_category(), what);
}
}  // namespace

PtyPair::PtyPair(std::string link) : link_(std::move(link)) {
  open_pair();
}

PtyPair::~PtyPair() {
  close();
  if (!link_.empty()) ::unlink(link_.c_str());
}

void PtyPair::open_pair() {
  master_ = ::posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK);
  if (master_ < 0) fail("posix_openpt");
  char name[128];
  if (::grantpt(master_) != 0 || ::unlockpt(master_) != 0 ||
      ::ptsname_r(master_, name, sizeof name) != 0) {
    const int e = errno;
    ::close(master_);
    master_ = -1;
    errno = e;
    fail("pseudo-terminal setup");
  }
  slave_path_ = name;
  slave_ = ::open(name, O_RDWR | O_NOCTTY | O_NONBLOCK);
  if (slave_ < 0) {
    const int e = errno;
    close();
    errno = e;
    fail("open " + slave_path_);
  }
  // Raw before the daemon opens it: the line discipline must not cook, echo or
  // hold back the bytes written meanwhile (the termios of the pair is the slave's).
  if (auto e = make_raw(slave_)) {
    close();
    throw std::system_error(e, "raw mode on " + slave_path_);
  }
  if (!link_.empty()) {
    const std::string tmp = link_ + ".tmp" + std::to_string(::getpid());
    ::unlink(tmp.c_str());
    if (::symlink(slave_path_.c_str(), tmp.c_str()) != 0 ||
        ::rename(tmp.c_str(), link_.c_str()) != 0)
      fail("symlink " + link_);
  }
}

void PtyPair::close() {
  if (slave_ >= 0) ::close(slave_);
  if (master_ >= 0) ::close(master_);
  slave_ = master_ = -1;
}

void PtyPair::reopen() {
  close();
  open_pair();
}

}  // namespace ftimu::io
