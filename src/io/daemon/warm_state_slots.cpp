#include "ftimu/io/daemon/warm_state_slots.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

namespace ftimu::io {

bool WarmStateSlots::filter(int imu, AttitudeFilterState& out) const {
  const auto& slot = filters_[at(imu)];
  return slot.version() != 0 && slot.load(out);
}

bool WarmStateSlots::alignment(int imu, AlignmentSnapshot& out) const {
  const auto& slot = aligns_[at(imu)];
  return slot.version() != 0 && slot.load(out);
}

bool WarmStateSlots::learning(LearningSnapshot& out) const {
  return learning_.version() != 0 && learning_.load(out);
}

namespace {

std::string failed(const std::string& what, const std::string& path, int e) {
  return what + " " + path + ": " + std::strerror(e);
}

}  // namespace

std::string write_warm_state_file(const std::string& path, const WarmState& s) {
  std::array<std::uint8_t, kWarmStateSize> bytes{};
  encode_warm_state(s, bytes);
  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  if (fd < 0) return failed("cannot write", tmp, errno);
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int e = n < 0 ? errno : ENOSPC;
      ::close(fd);
      ::unlink(tmp.c_str());
      return failed("cannot write", tmp, e);
    }
    done += static_cast<std::size_t>(n);
  }
  // No fsync: the file lives in a tmpfs (/run) and only has to outlive the process.
  if (::close(fd) != 0) return failed("cannot write", tmp, errno);
  if (::rename(tmp.c_str(), path.c_str()) != 0) return failed("cannot rename to", path, errno);
  return "";
}

WarmStateRead read_warm_state_file(const std::string& path) {
  WarmStateRead r;
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    if (errno != ENOENT) r.problem = failed("cannot read", path, errno);
    return r;
  }
  std::vector<std::uint8_t> bytes(kWarmStateSize + 1);  // one more: a longer file is wrong
  std::size_t got = 0;
  for (;;) {
    const ssize_t n = ::read(fd, bytes.data() + got, bytes.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      r.problem = failed("cannot read", path, errno);
      ::close(fd);
      return r;
    }
    if (n == 0 || got + static_cast<std::size_t>(n) == bytes.size()) {
      got += static_cast<std::size_t>(n);
      break;
    }
    got += static_cast<std::size_t>(n);
  }
  ::close(fd);
  WarmStateError why = WarmStateError::kNone;
  r.state = decode_warm_state(std::span<const std::uint8_t>(bytes.data(), got), &why);
  if (!r.state) r.problem = path + ": " + to_string(why);
  return r;
}

std::string warm_state_path(const std::string& configured) {
  if (!configured.empty()) return configured;
  const char* dir = std::getenv("RUNTIME_DIRECTORY");
  if (dir == nullptr || *dir == '\0') return "";
  std::string d(dir);
  // systemd lists several directories separated by ':' when the unit asks for several.
  if (const auto colon = d.find(':'); colon != std::string::npos) d.resize(colon);
  return d + "/state";
}

}  // namespace ftimu::io
