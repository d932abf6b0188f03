// Replaces this executable's global operator new/delete with counting versions (as Drake's
// LimitMalloc does): every allocation and free while g_counting is set adds one to
// g_allocations. Include it in exactly one source file of a test executable. The operators are
// not inlined: inlined, GCC removes the malloc/free pair of a short-lived object and merges
// the counts, and the counter's own self-test sees one of its two calls.
#pragma once

#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<long> g_allocations{0};
std::atomic<bool> g_counting{false};

void count_one() noexcept {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
}
[[gnu::noinline]] void counted_free(void* p) noexcept {
  if (p != nullptr) count_one();
  std::free(p);
}
}  // namespace

[[gnu::noinline]] void* operator new(std::size_t n) {
  count_one();
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
[[gnu::noinline]] void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  count_one();
  return std::malloc(n == 0 ? 1 : n);
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept { return operator new(n, t); }
void operator delete(void* p) noexcept { counted_free(p); }
void operator delete[](void* p) noexcept { counted_free(p); }
void operator delete(void* p, std::size_t) noexcept { counted_free(p); }
void operator delete[](void* p, std::size_t) noexcept { counted_free(p); }
