#include "pkm/testing/allocation_counter.h"

#include <atomic>
#include <cerrno>
#include <cstdlib>

// glibc's own entry points, so the replacements below can forward to them.
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
}

namespace {
std::atomic<std::size_t> g_count{0};
thread_local std::size_t t_count = 0;  // trivial: static TLS, no allocation of its own
void count() noexcept {
  g_count.fetch_add(1, std::memory_order_relaxed);
  ++t_count;
}
}  // namespace

namespace pkm::testing {
std::size_t allocation_count() noexcept {
  return g_count.load(std::memory_order_relaxed);
}
std::size_t thread_allocation_count() noexcept {
  return t_count;
}
}  // namespace pkm::testing

extern "C" {
void* malloc(std::size_t size) {
  count();
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) {
  count();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t size) {
  count();
  return __libc_realloc(p, size);
}
void* memalign(std::size_t alignment, std::size_t size) {
  count();
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  count();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  count();
  void* p = __libc_memalign(alignment, size);
  if (!p) return ENOMEM;
  *out = p;
  return 0;
}
}
