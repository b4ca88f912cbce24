#pragma once
/// \file test_timing_counts.hpp
/// test_timing_counts: a third Counts type for traversals written against query_counts'
/// interface (step, leaf, inner, test). It counts nothing; it times the RSA's own intersection
/// tests in the RSA's own run with the cycle counter — T_IT by per-call timers:
///
///   each test's time is the cycle-counter interval from the previous leaf() or test() call of
///   the same query to its own test() call (the test and the loop step that fetches its object);
///   a test before any leaf() of its query is not timed, nor one whose interval exceeds
///   max_test_ticks (the thread was preempted). Each interval holds one counter read, which the
///   caller subtracts (cycle_pair_ticks()), and scales by tests / timed tests.
///
/// Committed into the test_ticks and timed_tests counters (counters.hpp) at the query's end.
/// The run is distorted by the reads (about one per test and per elementary node), so it is a
/// run of its own, never the run that gives TR.

#include <cstddef>
#include <cstdint>

#include "clock.hpp"
#include "config.hpp"
#include "counters.hpp"

namespace rayprobe {

/// Times intersection tests from inside a traversal (see the file comment).
struct test_timing_counts {
  /// Intervals longer than this (about 20 µs at 3 GHz) are a preemption, not a test.
  static constexpr std::uint64_t max_test_ticks = std::uint64_t{1} << 16;

  std::uint64_t last = 0;   ///< cycle counter at the query's last leaf or test (0: none yet)
  std::uint64_t ticks = 0;  ///< ticks of the timed tests
  std::uint32_t timed = 0;  ///< tests timed

  RAYPROBE_ALWAYS_INLINE void step(step_kind k) {
    if (k != step_kind::generic) last = cycle_clock::now();
  }
  RAYPROBE_ALWAYS_INLINE void leaf(std::size_t) { last = cycle_clock::now(); }
  RAYPROBE_ALWAYS_INLINE void inner() {}
  RAYPROBE_ALWAYS_INLINE void test(bool) {
    const std::uint64_t now = cycle_clock::now();
    if (last != 0 && now - last < max_test_ticks) {
      ticks += now - last;
      ++timed;
    }
    last = now;
  }
  static constexpr bool counting = false;  ///< this type counts no S or D figure
};

/// Commits one query's test times into this thread's test_ticks and timed_tests.
inline void commit(query_kind, bool, const test_timing_counts& c) {
  if (c.timed == 0) return;
  detail::thread_block& b = detail::this_thread_block();
  b.add(counter::test_ticks, c.ticks);
  b.add(counter::timed_tests, c.timed);
}

}  // namespace rayprobe
