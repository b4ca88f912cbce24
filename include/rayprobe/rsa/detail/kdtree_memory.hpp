#pragma once
/// \file rsa/detail/kdtree_memory.hpp
/// The allocator of the kd-tree build's large lists. A build's lists of extents are tens of
/// megabytes that live for a fraction of a second, and touching new memory costs a page fault
/// per 4 KiB page (on a virtual machine a few microseconds each, more when two threads fault at
/// once). On Linux a list of 2 MiB or more is aligned to 2 MiB and advised to use transparent
/// huge pages (`madvise(MADV_HUGEPAGE)`, as Embree's builders do), one fault per 2 MiB where
/// the kernel allows them; elsewhere, and for smaller lists, it is std::allocator.
///
/// While a build runs (kd_build_scope), a large list freed is kept for the next that fits in
/// it, rather than given back and taken anew: the kernel zeroes each new page it gives, and a
/// build frees and takes its lists level by level. The kept lists are given back when the
/// last running build ends.

#include <cstddef>
#include <cstdlib>
#include <memory>
#include <mutex>
#include <new>
#include <vector>

#if defined(__linux__) && __has_include(<sys/mman.h>)
#include <sys/mman.h>
#endif
#if defined(__SANITIZE_ADDRESS__) && __has_include(<sanitizer/asan_interface.h>)
#include <sanitizer/asan_interface.h>
#define RAYPROBE_KD_POISON(p, n) ASAN_POISON_MEMORY_REGION(p, n)
#define RAYPROBE_KD_UNPOISON(p, n) ASAN_UNPOISON_MEMORY_REGION(p, n)
#else
#define RAYPROBE_KD_POISON(p, n) ((void)(p), (void)(n))
#define RAYPROBE_KD_UNPOISON(p, n) ((void)(p), (void)(n))
#endif

namespace rayprobe::rsa::detail {

/// The size of a transparent huge page on x86-64 and the alignment of large lists.
inline constexpr std::size_t kd_huge_page = std::size_t{1} << 21;

/// The large blocks freed while builds run, kept for reuse until the last build ends.
class kd_block_cache {
 public:
  /// At most this many bytes are kept (and 256 blocks): a build's peak memory grows by that
  /// much at most.
  static constexpr std::size_t kept_limit = std::size_t{128} << 20;

  static kd_block_cache& instance() {
    static kd_block_cache c;
    return c;
  }

  /// The smallest kept block of at least `bytes` and at most twice as many, taken out of the
  /// cache; null if none. (A larger one would waste more than the list holds.)
  void* take(std::size_t bytes) {
    const std::lock_guard<std::mutex> lock(m_);
    std::size_t best = blocks_.size();
    for (std::size_t i = 0; i < blocks_.size(); ++i)
      if (blocks_[i].bytes >= bytes && blocks_[i].bytes / 2 <= bytes && (best == blocks_.size() || blocks_[i].bytes < blocks_[best].bytes))
        best = i;
    if (best == blocks_.size()) return nullptr;
    void* p = blocks_[best].p;
    RAYPROBE_KD_UNPOISON(p, blocks_[best].bytes);
    kept_ -= blocks_[best].bytes;
    blocks_[best] = blocks_.back();
    blocks_.pop_back();
    return p;
  }
  /// Keeps block p of `bytes` if a build runs and the cache has room; else false.
  bool keep(void* p, std::size_t bytes) noexcept {
    const std::lock_guard<std::mutex> lock(m_);
    if (builds_ == 0 || kept_ + bytes > kept_limit || blocks_.size() == blocks_.capacity())
      return false;
    blocks_.push_back({p, bytes});
    kept_ += bytes;
    RAYPROBE_KD_POISON(p, bytes);  // under AddressSanitizer a kept block is freed memory
    return true;
  }
  /// The bytes kept now.
  std::size_t kept() {
    const std::lock_guard<std::mutex> lock(m_);
    return kept_;
  }
  void enter() {
    const std::lock_guard<std::mutex> lock(m_);
    if (builds_++ == 0) blocks_.reserve(kd_kept_blocks);
  }
  void leave() noexcept {
    std::vector<block> drop;
    {
      const std::lock_guard<std::mutex> lock(m_);
      if (--builds_ == 0) {
        drop.swap(blocks_);
        kept_ = 0;
      }
    }
    for (const block& b : drop) {
      RAYPROBE_KD_UNPOISON(b.p, b.bytes);
      std::free(b.p);
    }
  }

 private:
  static constexpr std::size_t kd_kept_blocks = 256;
  struct block {
    void* p;
    std::size_t bytes;
  };
  std::mutex m_;
  std::vector<block> blocks_;
  std::size_t kept_ = 0;
  int builds_ = 0;
};

/// While it lives, the large lists freed are kept for reuse (kd_block_cache).
struct kd_build_scope {
  kd_build_scope() { kd_block_cache::instance().enter(); }
  ~kd_build_scope() { kd_block_cache::instance().leave(); }
  kd_build_scope(const kd_build_scope&) = delete;
  kd_build_scope& operator=(const kd_build_scope&) = delete;
};

/// std::allocator, but for allocations of kd_huge_page bytes or more on Linux: whole huge
/// pages, aligned, advised to use huge pages, and reused while a build runs.
template <class T>
struct kd_allocator {
  using value_type = T;

  kd_allocator() noexcept = default;
  template <class U>
  kd_allocator(const kd_allocator<U>&) noexcept {}  // NOLINT: converting, as std::allocator

  T* allocate(std::size_t n) {
#if defined(MADV_HUGEPAGE)
    if (n >= kd_huge_page / sizeof(T)) {
      const std::size_t bytes = whole_pages(n);
      void* p = kd_block_cache::instance().take(bytes);
      if (p != nullptr) return static_cast<T*>(p);
      if (posix_memalign(&p, kd_huge_page, bytes) != 0) throw std::bad_alloc();
      (void)madvise(p, bytes, MADV_HUGEPAGE);  // a hint only
      return static_cast<T*>(p);
    }
#endif
    return std::allocator<T>{}.allocate(n);
  }
  void deallocate(T* p, std::size_t n) noexcept {
#if defined(MADV_HUGEPAGE)
    if (n >= kd_huge_page / sizeof(T)) {
      if (!kd_block_cache::instance().keep(p, whole_pages(n))) std::free(p);
      return;
    }
#endif
    std::allocator<T>{}.deallocate(p, n);
  }

  /// The bytes of n elements rounded up to whole huge pages: a list's last part would
  /// otherwise be faulted in 4 KiB pages (on average 1 MiB of each list, 256 faults).
  static std::size_t whole_pages(std::size_t n) {
    if (n > (static_cast<std::size_t>(-1) - kd_huge_page) / sizeof(T)) throw std::bad_array_new_length();
    return (n * sizeof(T) + kd_huge_page - 1) / kd_huge_page * kd_huge_page;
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
