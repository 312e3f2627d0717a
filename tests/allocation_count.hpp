// Counts the heap allocations of the running program while a CountAllocations object lives:
// malloc, calloc and realloc, and so operator new, Eigen's matrices and the standard containers,
// which all allocate through them (glibc, libstdc++).
//
// Include it in one file of one test executable only: without AddressSanitizer it defines that
// executable's malloc, calloc and realloc, which count and call glibc's own (__libc_malloc, ...),
// so that free and every other allocation function still meet the allocator they expect.  Under
// AddressSanitizer, which owns malloc, the sanitizer's allocation hook counts instead.
#pragma once

#include <atomic>
#include <cstddef>

#if defined(__SANITIZE_ADDRESS__)
#define LIEKIT_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define LIEKIT_TEST_ASAN 1
#endif
#endif

#ifdef LIEKIT_TEST_ASAN
#include <sanitizer/allocator_interface.h>
#endif

namespace liekit_test {

inline std::atomic<bool> g_count_allocations{false};
inline std::atomic<long> g_allocations{0};

inline void note_allocation() {
  if (g_count_allocations.load(std::memory_order_relaxed))
    g_allocations.fetch_add(1, std::memory_order_relaxed);
}

#ifdef LIEKIT_TEST_ASAN
inline void on_malloc(const volatile void*, std::size_t) {
  note_allocation();
}
inline void on_free(const volatile void*) {}
#endif

// The allocations made between construction and count().
class CountAllocations {
 public:
  CountAllocations() {
#ifdef LIEKIT_TEST_ASAN
    static const int installed = __sanitizer_install_malloc_and_free_hooks(on_malloc, on_free);
    static_cast<void>(installed);
#endif
    g_allocations = 0;
    g_count_allocations = true;
  }
  ~CountAllocations() {
    g_count_allocations = false;
  }
  CountAllocations(const CountAllocations&) = delete;
  CountAllocations& operator=(const CountAllocations&) = delete;
  long count() const {
    return g_allocations.load();
  }
};

}  // namespace liekit_test

#ifndef LIEKIT_TEST_ASAN

extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);

void* malloc(std::size_t size) noexcept {
  liekit_test::note_allocation();
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) noexcept {
  liekit_test::note_allocation();
  return __libc_calloc(count, size);
}
void* realloc(void* p, std::size_t size) noexcept {
  liekit_test::note_allocation();
  return __libc_realloc(p, size);
}
}

#endif
