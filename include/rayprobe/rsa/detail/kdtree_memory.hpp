#pragma once
/// \file rsa/detail/kdtree_memory.hpp
/// The allocator of the kd-tree build's large lists. A build's lists of extents are tens of
/// megabytes that live for a fraction of a second, and touching new memory costs a page fault
/// per 4 KiB page (on a virtual machine a few microseconds each, more when two threads fault at
/// once). On Linux a list of 2 MiB or more is aligned to 2 MiB and advised to use transparent
/// huge pages (`madvise(MADV_HUGEPAGE)`, as Embree's builders do), one fault per 2 MiB where
/// the kernel allows them; elsewhere, and for smaller lists, it is std::allocator.

#include <cstddef>
#include <cstdlib>
#include <memory>
#include <new>

#if defined(__linux__) && __has_include(<sys/mman.h>)
#include <sys/mman.h>
#endif

namespace rayprobe::rsa::detail {

/// The size of a transparent huge page on x86-64 and the alignment of large lists.
inline constexpr std::size_t kd_huge_page = std::size_t{1} << 21;

/// std::allocator, but for allocations of kd_huge_page bytes or more on Linux: aligned to it
/// and advised to use huge pages.
template <class T>
struct kd_allocator {
  using value_type = T;

  kd_allocator() noexcept = default;
  template <class U>
  kd_allocator(const kd_allocator<U>&) noexcept {}  // NOLINT: converting, as std::allocator

  T* allocate(std::size_t n) {
#if defined(MADV_HUGEPAGE)
    if (n >= kd_huge_page / sizeof(T)) {
      if (n > static_cast<std::size_t>(-1) / sizeof(T)) throw std::bad_array_new_length();
      const std::size_t bytes = n * sizeof(T);
      void* p = nullptr;
      if (posix_memalign(&p, kd_huge_page, bytes) != 0) throw std::bad_alloc();
      (void)madvise(p, bytes / kd_huge_page * kd_huge_page, MADV_HUGEPAGE);  // a hint only
      return static_cast<T*>(p);
    }
#endif
    return std::allocator<T>{}.allocate(n);
  }
  void deallocate(T* p, std::size_t n) noexcept {
#if defined(MADV_HUGEPAGE)
    if (n >= kd_huge_page / sizeof(T)) {
      std::free(p);
      return;
    }
#endif
    std::allocator<T>{}.deallocate(p, n);
  }

  template <class U>
  bool operator==(const kd_allocator<U>&) const noexcept {
    return true;
  }
  template <class U>
  bool operator!=(const kd_allocator<U>&) const noexcept {
    return false;
  }
};

}  // namespace rayprobe::rsa::detail
