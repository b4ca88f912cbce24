#pragma once
/// \file rsa/detail/build_memory.hpp
/// The allocator of the builds' large arrays (the kd-tree's lists and tree, the BVH's nodes). A
/// build's arrays are tens of megabytes, many of them living for a fraction of a second, and
/// touching new memory costs a page fault per 4 KiB page (on a virtual machine several
/// microseconds each, more when two threads fault at once). On Linux an array of 2 MiB or more
/// is aligned to 2 MiB and advised to use transparent huge pages (`madvise(MADV_HUGEPAGE)`, as
/// Embree's builders do), one fault per 2 MiB where the kernel allows them; elsewhere, and for
/// smaller arrays, it is std::allocator.

#include <cstddef>
#include <cstdlib>
#include <memory>
#include <new>
#include <vector>

#if defined(__linux__) && __has_include(<sys/mman.h>)
#include <sys/mman.h>
#endif

namespace rayprobe::rsa::detail {

/// The size of a transparent huge page on x86-64 and the alignment of large arrays.
inline constexpr std::size_t build_huge_page = std::size_t{1} << 21;

/// std::allocator, but for allocations of build_huge_page bytes or more on Linux: aligned to it
/// and advised to use huge pages.
template <class T>
struct build_allocator {
  using value_type = T;

  build_allocator() noexcept = default;
  template <class U>
  build_allocator(const build_allocator<U>&) noexcept {}  // NOLINT: converting, as std::allocator

  T* allocate(std::size_t n) {
#if defined(MADV_HUGEPAGE)
    if (n >= build_huge_page / sizeof(T)) {
      if (n > static_cast<std::size_t>(-1) / sizeof(T)) throw std::bad_array_new_length();
      const std::size_t bytes = n * sizeof(T);
      void* p = nullptr;
      if (posix_memalign(&p, build_huge_page, bytes) != 0) throw std::bad_alloc();
      (void)madvise(p, bytes / build_huge_page * build_huge_page, MADV_HUGEPAGE);  // a hint only
      return static_cast<T*>(p);
    }
#endif
    return std::allocator<T>{}.allocate(n);
  }
  void deallocate(T* p, std::size_t n) noexcept {
#if defined(MADV_HUGEPAGE)
    if (n >= build_huge_page / sizeof(T)) {
      std::free(p);
      return;
    }
#endif
    std::allocator<T>{}.deallocate(p, n);
  }

  template <class U>
  bool operator==(const build_allocator<U>&) const noexcept {
    return true;
  }
  template <class U>
  bool operator!=(const build_allocator<U>&) const noexcept {
    return false;
  }
};

/// A vector in the builds' allocator.
template <class T>
using build_vector = std::vector<T, build_allocator<T>>;

}  // namespace rayprobe::rsa::detail
