#include "mrvs/test/alloc_counter.h"

#include <atomic>
#include <cstddef>

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
std::atomic<long> g_bytes{0};
std::atomic<long> g_largest{0};

void Count(size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  g_bytes.fetch_add(static_cast<long>(size), std::memory_order_relaxed);
  long seen = g_largest.load(std::memory_order_relaxed);
  while (static_cast<long>(size) > seen && !g_largest.compare_exchange_weak(seen, static_cast<long>(size))) {
  }
}
}  // namespace

#if defined(__SANITIZE_ADDRESS__)
// From the sanitizer runtime's allocator interface (the header ships with clang, not with gcc).
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*, size_t),
                                                         void (*free_hook)(const volatile void*));
namespace {
void OnMalloc(const volatile void*, size_t size) {
  if (g_counting.load()) Count(size);
}
void OnFree(const volatile void*) {}
const int kHooks = __sanitizer_install_malloc_and_free_hooks(OnMalloc, OnFree);
}  // namespace
#else
extern "C" void* __libc_malloc(size_t size);
extern "C" void* malloc(size_t size) {
  if (g_counting.load(std::memory_order_relaxed)) Count(size);
  return __libc_malloc(size);
}
#endif

namespace mrvs::test {

AllocationStats AllocationStatsDuring(const std::function<void()>& fn) {
  g_allocations = 0;
  g_bytes = 0;
  g_largest = 0;
  g_counting = true;
  fn();
  g_counting = false;
  return {g_allocations.load(), g_bytes.load(), g_largest.load()};
}

long AllocationsDuring(const std::function<void()>& fn) { return AllocationStatsDuring(fn).count; }

}  // namespace mrvs::test
