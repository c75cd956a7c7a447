// Replaces the global allocation functions of the test binary with counting ones,
// so a test can prove that a code path allocates nothing.
#include "alloc_counter.hpp"

#include <sys/prctl.h>

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <new>

namespace {
std::atomic<std::uint64_t> g_allocations{0};
std::atomic<bool> g_watch_rt{false};
std::atomic<std::uint64_t> g_rt_allocations{0};

// prctl(PR_GET_NAME) reads the calling thread's name without allocating.
bool on_realtime_thread() {
  char name[16] = {};
  if (::prctl(PR_GET_NAME, name, 0, 0, 0) != 0) return false;
  return std::strncmp(name, "ftimud-imu", 10) == 0 || std::strncmp(name, "ftimud-voter", 12) == 0;
}

void count() {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (g_watch_rt.load(std::memory_order_relaxed) && on_realtime_thread())
    g_rt_allocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

std::uint64_t ftimu::test::allocation_count() {
  return g_allocations.load(std::memory_order_relaxed);
}
void ftimu::test::watch_realtime_threads(bool on) {
  g_watch_rt.store(on);
}
std::uint64_t ftimu::test::realtime_allocation_count() {
  return g_rt_allocations.load();
}

void* operator new(std::size_t size) {
  count();
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) {
  return operator new(size);
}
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  count();
  return std::malloc(size ? size : 1);
}
void* operator new[](std::size_t size, const std::nothrow_t& tag) noexcept {
  return operator new(size, tag);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}

// Over-aligned types (alignas > 16) come through the aligned forms.
void* operator new(std::size_t size, std::align_val_t align) {
  count();
  const auto a = static_cast<std::size_t>(align);
  if (void* p = std::aligned_alloc(a, (size + a - 1) / a * a)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size, std::align_val_t align) {
  return operator new(size, align);
}
void operator delete(void* p, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept {
  std::free(p);
}
