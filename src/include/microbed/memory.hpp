#pragma once
// Storage for the large per-rod arrays of long columns.
//
// At N = 10^6 the engine's rods (40 MB) and the scheduler's keys (8 MB) are read at random places, one
// event after another. With 4 KiB pages nearly every such read also misses the TLB, and the page walk's
// own reads miss the caches: measured, that doubled the cost of an event (docs/PERFORMANCE.md, "Long
// columns"). Arrays of 2 MiB and more are therefore allocated on 2 MiB boundaries and marked for
// transparent huge pages (madvise; a no-op where the kernel has them disabled). Smaller arrays use the
// ordinary allocator.
#include <cstddef>
#include <cstdlib>
#include <memory>
#include <new>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace microbed {

inline constexpr std::size_t kHugePage = std::size_t{2} << 20;

// 64-byte aligned (a cache line) storage of `bytes`; huge-page backed from 2 MiB up.
inline void* big_alloc(std::size_t bytes) {
  if (bytes < kHugePage) {
    void* p = ::operator new(bytes == 0 ? 1 : bytes, std::align_val_t(64));
    return p;
  }
  const std::size_t rounded = (bytes + kHugePage - 1) / kHugePage * kHugePage;
  void* p = std::aligned_alloc(kHugePage, rounded);
  if (!p) throw std::bad_alloc();
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  (void)::madvise(p, rounded, MADV_HUGEPAGE);
#endif
  return p;
}
inline void big_free(void* p, std::size_t bytes) noexcept {
  if (!p) return;
  if (bytes < kHugePage)
    ::operator delete(p, std::align_val_t(64));
  else
    std::free(p);
}

// An allocator for std::vector over big_alloc.
template <class T>
struct BigAllocator {
  using value_type = T;
  BigAllocator() = default;
  template <class U>
  BigAllocator(const BigAllocator<U>&) noexcept {}
  T* allocate(std::size_t n) { return static_cast<T*>(big_alloc(n * sizeof(T))); }
  void deallocate(T* p, std::size_t n) noexcept { big_free(p, n * sizeof(T)); }
  template <class U>
  bool operator==(const BigAllocator<U>&) const noexcept {
    return true;
  }
};

}  // namespace microbed
