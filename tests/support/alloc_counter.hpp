#pragma once
// Heap-allocation counting for the "no allocation per time step" tests (docs/PERFORMANCE.md).
//
// This header replaces the global operator new / delete (every form: plain, array, nothrow,
// aligned, sized; [new.delete]) for the whole test executable that includes it: include it in
// exactly ONE source file per executable (tests/aero/no_alloc_test.cpp,
// tests/structure/chordwise_beam_test.cpp, tests/fsi/chordwise_blade_element_test.cpp). The
// replacements forward to malloc / free, which AddressSanitizer intercepts, so the asan preset
// still checks every access. They count only while an AllocationCounter is alive, so the other
// tests of the executable are unaffected.
//
// Without AddressSanitizer it also replaces glibc's malloc, calloc, realloc, memalign,
// posix_memalign and aligned_alloc (forwarding to glibc's __libc_ functions), so that
// heap_calls() sees what libraries allocate below operator new: FFTW's buffers, libgomp's
// teams. Under AddressSanitizer, which owns malloc, heap_calls() is not available (-1).
#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <new>

namespace wbtest {

inline std::atomic<bool> g_counting{false};
inline std::atomic<long long> g_allocations{0};
inline std::atomic<long long> g_heap_calls{0};

inline void *counted_alloc(std::size_t size) noexcept {
  if (g_counting.load(std::memory_order_relaxed))
    g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(size == 0 ? 1 : size);
}

inline void *counted_aligned_alloc(std::size_t size, std::align_val_t al) noexcept {
  if (g_counting.load(std::memory_order_relaxed))
    g_allocations.fetch_add(1, std::memory_order_relaxed);
  std::size_t a = static_cast<std::size_t>(al);
  if (a < sizeof(void *))
    a = sizeof(void *);
  void *p = nullptr;
  if (posix_memalign(&p, a, size == 0 ? 1 : size) != 0)
    return nullptr;
  return p;
}

// not inlined, so that the compiler cannot pair a new with its delete and elide both
__attribute__((noinline)) inline void counted_free(void *p) noexcept { std::free(p); }

inline void *throwing(void *p) {
  if (!p)
    throw std::bad_alloc();
  return p;
}

// Counts the allocations made while alive (stop() ends the count and returns it).
class AllocationCounter {
public:
  AllocationCounter() {
    g_allocations.store(0);
    g_heap_calls.store(0);
    g_counting.store(true);
  }
  ~AllocationCounter() { g_counting.store(false); }
  AllocationCounter(const AllocationCounter &) = delete;
  AllocationCounter &operator=(const AllocationCounter &) = delete;
  // operator new calls
  long long stop() {
    g_counting.store(false);
    return g_allocations.load();
  }
  // calls of the C allocation functions, from any library, or -1 under AddressSanitizer
  long long heap_calls() {
    g_counting.store(false);
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
    return -1;
#else
    return g_heap_calls.load();
#endif
  }
};

} // namespace wbtest

// ---- replaceable global allocation and deallocation functions ----
void *operator new(std::size_t n) { return wbtest::throwing(wbtest::counted_alloc(n)); }
void *operator new[](std::size_t n) { return wbtest::throwing(wbtest::counted_alloc(n)); }
void *operator new(std::size_t n, const std::nothrow_t &) noexcept {
  return wbtest::counted_alloc(n);
}
void *operator new[](std::size_t n, const std::nothrow_t &) noexcept {
  return wbtest::counted_alloc(n);
}
void *operator new(std::size_t n, std::align_val_t a) {
  return wbtest::throwing(wbtest::counted_aligned_alloc(n, a));
}
void *operator new[](std::size_t n, std::align_val_t a) {
  return wbtest::throwing(wbtest::counted_aligned_alloc(n, a));
}
void *operator new(std::size_t n, std::align_val_t a, const std::nothrow_t &) noexcept {
  return wbtest::counted_aligned_alloc(n, a);
}
void *operator new[](std::size_t n, std::align_val_t a, const std::nothrow_t &) noexcept {
  return wbtest::counted_aligned_alloc(n, a);
}
void operator delete(void *p) noexcept { wbtest::counted_free(p); }
void operator delete[](void *p) noexcept { wbtest::counted_free(p); }
void operator delete(void *p, std::size_t) noexcept { wbtest::counted_free(p); }
void operator delete[](void *p, std::size_t) noexcept { wbtest::counted_free(p); }
void operator delete(void *p, const std::nothrow_t &) noexcept { wbtest::counted_free(p); }
void operator delete[](void *p, const std::nothrow_t &) noexcept { wbtest::counted_free(p); }
void operator delete(void *p, std::align_val_t) noexcept { wbtest::counted_free(p); }
void operator delete[](void *p, std::align_val_t) noexcept { wbtest::counted_free(p); }
void operator delete(void *p, std::size_t, std::align_val_t) noexcept { wbtest::counted_free(p); }
void operator delete[](void *p, std::size_t, std::align_val_t) noexcept { wbtest::counted_free(p); }
void operator delete(void *p, std::align_val_t, const std::nothrow_t &) noexcept {
  wbtest::counted_free(p);
}
void operator delete[](void *p, std::align_val_t, const std::nothrow_t &) noexcept {
  wbtest::counted_free(p);
}

#if !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
// ---- glibc's C allocation functions, counted (free needs no replacement) ----
extern "C" {
void *__libc_malloc(std::size_t);
void *__libc_calloc(std::size_t, std::size_t);
void *__libc_realloc(void *, std::size_t);
void *__libc_memalign(std::size_t, std::size_t);

inline void count_heap_call() noexcept {
  if (wbtest::g_counting.load(std::memory_order_relaxed))
    wbtest::g_heap_calls.fetch_add(1, std::memory_order_relaxed);
}
void *malloc(std::size_t n) noexcept {
  count_heap_call();
  return __libc_malloc(n);
}
void *calloc(std::size_t n, std::size_t size) noexcept {
  count_heap_call();
  return __libc_calloc(n, size);
}
void *realloc(void *p, std::size_t n) noexcept {
  count_heap_call();
  return __libc_realloc(p, n);
}
void *memalign(std::size_t a, std::size_t n) noexcept {
  count_heap_call();
  return __libc_memalign(a, n);
}
void *aligned_alloc(std::size_t a, std::size_t n) noexcept {
  count_heap_call();
  return __libc_memalign(a, n);
}
int posix_memalign(void **p, std::size_t a, std::size_t n) noexcept {
  count_heap_call();
  if (a < sizeof(void *) || (a & (a - 1)) != 0)
    return EINVAL;
  void *q = __libc_memalign(a, n);
  if (q == nullptr)
    return ENOMEM; // *p unchanged, as POSIX asks
  *p = q;
  return 0;
}
}
#endif
