#include "ftimu/io/daemon/thread_setup.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/resource.h>

#include <cerrno>
#include <cstring>

namespace ftimu::io {

namespace {

int set_fifo(int priority) noexcept {
  sched_param p{};
  p.sched_priority = priority;
  return ::pthread_setschedparam(::pthread_self(), SCHED_FIFO, &p);
}

// Why SCHED_FIFO at `priority` was refused, and what the operator can change.
std::string realtime_advice(int error, int priority) {
  if (error != EPERM) return std::strerror(error);
  rlimit lim{};
  ::getrlimit(RLIMIT_RTPRIO, &lim);
  if (lim.rlim_cur != RLIM_INFINITY && lim.rlim_cur < static_cast<rlim_t>(priority))
    return "RLIMIT_RTPRIO is " + std::to_string(lim.rlim_cur) +
           ", below the priority; raise it (LimitRTPRIO=" + std::to_string(priority) +
           " in the systemd unit, `ulimit -r` in a shell, or rtprio in "
           "/etc/security/limits.conf) or grant CAP_SYS_NICE";
  return "the kernel refused although RLIMIT_RTPRIO allows it: with RT group scheduling "
         "(CONFIG_RT_GROUP_SCHED) this cgroup has no real-time budget; give it one "
         "(cpu.rt_runtime_us) or run the daemon outside such a cgroup";
}

}  // namespace

ThreadGrant grant_thread_setup(const DaemonThreadConfig& wanted, const std::string& name) {
  ThreadGrant g;
  g.granted = wanted;
  if (wanted.priority > 0) {
    int policy = SCHED_OTHER;
    sched_param saved{};
    ::pthread_getschedparam(::pthread_self(), &policy, &saved);
    if (const int e = set_fifo(wanted.priority); e != 0) {
      g.granted.priority = 0;
      g.warnings.push_back(
          "cannot give the " + name + " SCHED_FIFO priority " + std::to_string(wanted.priority) +
          ": " + realtime_advice(e, wanted.priority) + "; running it with normal scheduling");
    } else {
      ::pthread_setschedparam(::pthread_self(), policy, &saved);
    }
  }
  if (!wanted.cpus.empty()) {
    cpu_set_t allowed;
    CPU_ZERO(&allowed);
    ::sched_getaffinity(0, sizeof allowed, &allowed);
    g.granted.cpus.clear();
    std::string refused;
    for (const int cpu : wanted.cpus) {
      if (cpu < CPU_SETSIZE && CPU_ISSET(cpu, &allowed))
        g.granted.cpus.push_back(cpu);
      else
        refused += (refused.empty() ? "" : ", ") + std::to_string(cpu);
    }
    if (!refused.empty())
      g.warnings.push_back(
          "the " + name + " cannot run on CPU " + refused + ": this machine has " +
          std::to_string(CPU_COUNT(&allowed)) +
          " CPU(s) available to the daemon (see `nproc`, the unit's CPUAffinity= and "
          "AllowedCPUs=); " +
          (g.granted.cpus.empty() ? std::string("it runs unpinned") : "it runs on the others"));
  }
  return g;
}

int apply_thread_setup(const DaemonThreadConfig& t) noexcept {
  int first = 0;
  if (t.priority > 0) first = set_fifo(t.priority);
  if (!t.cpus.empty()) {
    cpu_set_t set;
    CPU_ZERO(&set);
    for (const int cpu : t.cpus)
      if (cpu >= 0 && cpu < CPU_SETSIZE) CPU_SET(cpu, &set);
    const int e = ::pthread_setaffinity_np(::pthread_self(), sizeof set, &set);
    if (first == 0) first = e;
  }
  return first;
}

}  // namespace ftimu::io
