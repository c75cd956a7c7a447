#include "ftimu/io/common/tmp_cleanup.hpp"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>

namespace ftimu::io::tmp_cleanup {
namespace {

// A replay has two outputs, the other tools a few more; a batch replay two per job.
constexpr int kSlots = 64;
constexpr std::size_t kMaxPath = 4096;  // PATH_MAX on Linux
char g_paths[kSlots][kMaxPath];
// Per slot: free, taken (its path being written), or ready (the handler unlinks it).
// Lock-free atomics: threads take slots at once (ftimu-replay --jobs), and the handler
// may only read lock-free state.
enum SlotState : int { kFree, kTaken, kReady };
std::atomic<int> g_state[kSlots];
static_assert(std::atomic<int>::is_always_lock_free);

extern "C" void on_signal(int sig) {
  const int saved = errno;
  for (int i = 0; i < kSlots; ++i)
    if (g_state[i].load(std::memory_order_acquire) == kReady) ::unlink(g_paths[i]);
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
    int expected = kFree;
    if (!g_state[i].compare_exchange_strong(expected, kTaken, std::memory_order_acquire)) continue;
    std::memcpy(g_paths[i], path.c_str(), path.size() + 1);
    g_state[i].store(kReady, std::memory_order_release);  // the path before the flag
    return i;
  }
  return -1;
}

void remove(int slot) {
  if (slot >= 0 && slot < kSlots) g_state[slot].store(kFree, std::memory_order_release);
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
