#include "ftimu/io/common/tmp_cleanup.hpp"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>

namespace ftimu::io::tmp_cleanup {
namespace {

// A replay has two outputs; the other tools a few more.
constexpr int kSlots = 8;
constexpr std::size_t kMaxPath = 4096;  // PATH_MAX on Linux
char g_paths[kSlots][kMaxPath];
volatile std::sig_atomic_t g_used[kSlots];

extern "C" void on_signal(int sig) {
  const int saved = errno;
  for (int i = 0; i < kSlots; ++i)
    if (g_used[i]) ::unlink(g_paths[i]);
  // The default action, delivered when this handler returns (the signal is blocked
  // until then), so the parent sees the process killed by `sig`.
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  ::sigaction(sig, &dfl, nullptr);
  ::raise(sig);
  errno = saved;
}

}  // namespace

int add(const std::string& path) {
  if (path.size() >= kMaxPath) return -1;
  for (int i = 0; i < kSlots; ++i) {
    if (g_used[i]) continue;
    std::memcpy(g_paths[i], path.c_str(), path.size() + 1);
    std::atomic_signal_fence(std::memory_order_seq_cst);  // the path before the flag
    g_used[i] = 1;
    return i;
  }
  return -1;
}

void remove(int slot) {
  if (slot >= 0 && slot < kSlots) g_used[slot] = 0;
}

void install_signal_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaddset(&sa.sa_mask, SIGTERM);  // one handler at a time, whichever comes first
  sigaddset(&sa.sa_mask, SIGINT);
  ::sigaction(SIGTERM, &sa, nullptr);
  ::sigaction(SIGINT, &sa, nullptr);
}

}  // namespace ftimu::io::tmp_cleanup
