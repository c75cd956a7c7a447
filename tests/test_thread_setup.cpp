// Scheduling of the daemon's threads: what the system refuses gives one
// warning that says why and what to change, and the refused part is dropped so
// that the threads do not each fail again.
#include <catch2/catch.hpp>

#include <sched.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>

#include "ftimu/io/daemon/thread_setup.hpp"

using ftimu::DaemonThreadConfig;
using ftimu::io::grant_thread_setup;

TEST_CASE("thread setup: a CPU the machine does not offer is dropped with one warning",
          "[thread_setup]") {
  cpu_set_t saved;
  REQUIRE(::sched_getaffinity(0, sizeof saved, &saved) == 0);
  int first = 0;
  while (!CPU_ISSET(first, &saved)) ++first;
  DaemonThreadConfig wanted;
  wanted.cpus = {first, 1023};  // one the process may use; 1023 nowhere near
  const auto g = grant_thread_setup(wanted, "voter thread");
  CHECK(g.granted.cpus == std::vector<int>{first});
  REQUIRE(g.warnings.size() == 1);
  CHECK(g.warnings[0].find("the voter thread cannot run on CPU 1023: this machine has ") == 0);
  CHECK(g.warnings[0].find("it runs on the others") != std::string::npos);
  CHECK(ftimu::io::apply_thread_setup(g.granted) == 0);
  cpu_set_t set;
  CPU_ZERO(&set);
  REQUIRE(::sched_getaffinity(0, sizeof set, &set) == 0);
  CHECK(CPU_COUNT(&set) == 1);
  CHECK(CPU_ISSET(first, &set));
  REQUIRE(::sched_setaffinity(0, sizeof saved, &saved) == 0);  // the test thread as it was
}

TEST_CASE("thread setup: SCHED_FIFO refused by RLIMIT_RTPRIO says which limit to raise",
          "[thread_setup]") {
  // In a child: drop root (and with it CAP_SYS_NICE) and lower RLIMIT_RTPRIO to
  // 0, as a unit without LimitRTPRIO= would run the daemon.
  int fds[2];
  REQUIRE(::pipe(fds) == 0);
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    ::close(fds[0]);
    if (::getuid() == 0 && (::setgid(65534) != 0 || ::setuid(65534) != 0)) ::_exit(2);
    const rlimit zero{0, 0};
    if (::setrlimit(RLIMIT_RTPRIO, &zero) != 0) ::_exit(3);
    DaemonThreadConfig wanted;
    wanted.priority = 50;
    const auto g = grant_thread_setup(wanted, "reader threads");
    const std::string text = g.warnings.empty() ? "(granted)" : g.warnings[0];
    const std::string msg = std::to_string(g.granted.priority) + "|" + text;
    (void)!::write(fds[1], msg.data(), msg.size());
    ::_exit(0);
  }
  ::close(fds[1]);
  std::string msg;
  char buf[512];
  for (ssize_t n; (n = ::read(fds[0], buf, sizeof buf)) > 0;)
    msg.append(buf, static_cast<std::size_t>(n));
  ::close(fds[0]);
  int status = 0;
  REQUIRE(::waitpid(pid, &status, 0) == pid);
  REQUIRE(WIFEXITED(status));
  REQUIRE(WEXITSTATUS(status) == 0);
  INFO(msg);
  CHECK(msg.rfind("0|cannot give the reader threads SCHED_FIFO priority 50: RLIMIT_RTPRIO is 0, "
                  "below the priority; raise it (LimitRTPRIO=50 in the systemd unit",
                  0) == 0);
  CHECK(msg.find("running it with normal scheduling") != std::string::npos);
}
