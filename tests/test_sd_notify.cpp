// The systemd notification protocol as ftimud speaks it: datagrams to the
// socket $NOTIFY_SOCKET names (a path or an abstract "@name"), nothing at all
// without it, and the watchdog interval taken from $WATCHDOG_USEC only when
// $WATCHDOG_PID is this process.
#include <catch2/catch.hpp>

#include <stdlib.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include "ftimu/io/daemon/sd_notify.hpp"
#include "notify_socket.hpp"
#include "temp_dir.hpp"

using ftimu::io::SdNotifier;

namespace {

std::vector<std::string> wait_for(const ftimu::test::NotifySocket& s, std::size_t n) {
  for (int i = 0; i < 100 && s.received().size() < n; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  std::vector<std::string> out;
  for (const auto& m : s.received()) out.push_back(m.text);
  return out;
}

// Sets an environment variable for one scope (tests run one at a time here).
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = ::getenv(name)) old_ = old, had_ = true;
    if (value)
      ::setenv(name, value, 1);
    else
      ::unsetenv(name);
  }
  ~ScopedEnv() {
    if (had_)
      ::setenv(name_, old_.c_str(), 1);
    else
      ::unsetenv(name_);
  }

 private:
  const char* name_;
  std::string old_;
  bool had_ = false;
};

}  // namespace

TEST_CASE("sd_notify: messages reach a path socket, one datagram each", "[sd_notify]") {
  ftimu::test::TempDir dir;
  ftimu::test::NotifySocket sock(dir.file("notify"));
  const SdNotifier n(sock.path(), 0);
  REQUIRE(n.enabled());
  CHECK(n.ready());
  CHECK(n.status("imu 1: 200 Hz\nimu 2: silent"));
  CHECK(n.watchdog());
  CHECK(n.stopping());
  const auto got = wait_for(sock, 4);
  REQUIRE(got.size() == 4);
  CHECK(got[0] == "READY=1");
  CHECK(got[1] == "STATUS=imu 1: 200 Hz imu 2: silent");  // one line: no stray assignment
  CHECK(got[2] == "WATCHDOG=1");
  CHECK(got[3] == "STOPPING=1");
}

TEST_CASE("sd_notify: RELOADING=1 carries the monotonic time systemd 253 asks for", "[sd_notify]") {
  ftimu::test::TempDir dir;
  ftimu::test::NotifySocket sock(dir.file("notify"));
  const std::int64_t before_us = ftimu::io::monotonic_ns() / 1000;
  CHECK(SdNotifier(sock.path(), 0).reloading());
  const auto got = wait_for(sock, 1);
  REQUIRE(got.size() == 1);
  REQUIRE(got[0].rfind("RELOADING=1\nMONOTONIC_USEC=", 0) == 0);
  const long long us = std::stoll(got[0].substr(got[0].find('=', 12) + 1));
  CHECK(us >= before_us);
  CHECK(us <= ftimu::io::monotonic_ns() / 1000);
}

TEST_CASE("sd_notify: an abstract-namespace socket (@name) works too", "[sd_notify]") {
  const std::string name = "ftimu-test-" + std::to_string(::getpid());
  const int fd = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  std::memcpy(a.sun_path + 1, name.data(), name.size());
  REQUIRE(::bind(fd, reinterpret_cast<sockaddr*>(&a),
                 static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + 1 + name.size())) == 0);
  CHECK(SdNotifier("@" + name, 0).ready());
  char buf[64] = {};
  const ssize_t got = ::recv(fd, buf, sizeof buf, MSG_DONTWAIT);
  ::close(fd);
  CHECK(std::string(buf, static_cast<std::size_t>(std::max<ssize_t>(got, 0))) == "READY=1");
}

TEST_CASE("sd_notify: without NOTIFY_SOCKET nothing is sent and nothing fails", "[sd_notify]") {
  const ScopedEnv no_socket("NOTIFY_SOCKET", nullptr);
  const SdNotifier n = SdNotifier::from_environment();
  CHECK_FALSE(n.enabled());
  CHECK(n.watchdog_ns() == 0);
  CHECK_FALSE(n.ready());
  CHECK_FALSE(SdNotifier("relative/path", 0).enabled());  // systemd never passes one
  // A socket that is gone (systemd restarted) is an error for the call only.
  CHECK_FALSE(SdNotifier("/nonexistent/notify", 0).ready());
}

TEST_CASE("sd_notify: the watchdog interval is ours only when WATCHDOG_PID is this process",
          "[sd_notify]") {
  ftimu::test::TempDir dir;
  const ScopedEnv socket("NOTIFY_SOCKET", dir.file("notify").c_str());
  const ScopedEnv usec("WATCHDOG_USEC", "2000000");
  {
    const ScopedEnv pid("WATCHDOG_PID", std::to_string(::getpid()).c_str());
    CHECK(SdNotifier::from_environment().watchdog_ns() == 2'000'000'000);
  }
  {
    const ScopedEnv pid("WATCHDOG_PID", std::to_string(::getpid() + 1).c_str());
    CHECK(SdNotifier::from_environment().watchdog_ns() == 0);  // meant for another process
  }
  {
    const ScopedEnv pid("WATCHDOG_PID", nullptr);
    CHECK(SdNotifier::from_environment().watchdog_ns() == 2'000'000'000);
  }
}
