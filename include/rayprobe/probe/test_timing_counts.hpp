#pragma once
/// \file probe/test_timing_counts.hpp
/// test_timing_counts: a third Counts type for traversals written against query_counts'
/// interface (step, leaf, inner, test). It counts nothing; it times the RSA's own intersection
/// tests in the RSA's own run with the cycle counter — T_IT by per-call timers:
///
///   each test's time is the cycle-counter interval from the previous leaf() or test() call of
///   the same query to its own test() call (the test and the loop step that fetches its object);
///   a test before any leaf() of its query is not timed, nor one whose interval exceeds
///   max_test_ticks (the thread was preempted).
///
/// Each interval holds the cost of the counter read that ends it, which overlaps the work
/// around it, so a read pair timed back to back (cycle_pair_ticks) overstates it. The cost is
/// measured in context instead: the intervals of half the elementary nodes, chosen by a coin per
/// node (so first and later tests of a node fall in both halves alike), hold one more read
/// (paired), and
///   c = mean(paired) − mean(single),  T_IT = Σ intervals − c · (single + 2 · paired),
/// scaled by the tests made over the tests timed (estimate_test_time). Committed into the
/// test_ticks / timed_tests and paired_test_ticks / paired_tests counters at the query's end. The
/// run is slowed by the reads, so it is a run of its own, never the run that gives TR.

#include <algorithm>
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

  std::uint64_t last = 0;          ///< cycle counter at the query's last leaf or test (0: none)
  std::uint64_t ticks = 0;         ///< ticks of the timed single-read intervals
  std::uint64_t paired_ticks = 0;  ///< ticks of the timed intervals with an extra read
  std::uint32_t timed = 0, paired = 0;
  std::uint32_t dropped = 0;  ///< intervals over max_test_ticks (not timed)
  bool pair = false;          ///< whether this node's intervals hold an extra read
  std::uint64_t sink = 0;     ///< keeps the extra reads

  RAYPROBE_ALWAYS_INLINE void step(step_kind k) {
    if (k != step_kind::generic) enter();
  }
  RAYPROBE_ALWAYS_INLINE void leaf(std::size_t) { enter(); }
  RAYPROBE_ALWAYS_INLINE void inner() {}
  RAYPROBE_ALWAYS_INLINE void test(bool) {
    const std::uint64_t now = cycle_clock::now();
    if (last != 0) {
      if (RAYPROBE_UNLIKELY(now - last >= max_test_ticks)) {
        ++dropped;
      } else if (pair) {
        paired_ticks += now - last;
        ++paired;
      } else {
        ticks += now - last;
        ++timed;
      }
    }
    open(now);
  }
  static constexpr bool counting = false;  ///< this type counts no S or D figure

 private:
  // Enters an elementary node: tosses its coin and opens its first interval.
  RAYPROBE_ALWAYS_INLINE void enter() {
    std::uint64_t& x = coin();  // xorshift64
    x ^= x << 13;
    x ^= x >> 7;
    x ^= x << 17;
    pair = (x >> 63) != 0;
    open(cycle_clock::now());
  }
  // Starts an interval at `now`; in a paired node, with a second read right away.
  RAYPROBE_ALWAYS_INLINE void open(std::uint64_t now) {
    last = now;
    if (pair) sink += cycle_clock::now();
  }
  static std::uint64_t& coin() {
    static thread_local std::uint64_t state = 0x9E3779B97F4A7C15ull;
    return state;
  }
};

/// Commits one query's test times into this thread's counters.
inline void commit(query_kind, bool, const test_timing_counts& c) {
  if ((c.timed | c.paired) == 0) return;
  detail::thread_block& b = detail::this_thread_block();
  b.add(counter::test_ticks, c.ticks);
  b.add(counter::timed_tests, c.timed);
  b.add(counter::paired_test_ticks, c.paired_ticks);
  b.add(counter::paired_tests, c.paired);
}

/// What the per-call timers of a test-timed run give: T_IT and how much of the timed intervals
/// the subtracted reads made.
struct test_time_estimate {
  double seconds = -1;     ///< T_IT (negative: nothing timed, or a kind of interval missing)
  double read_share = 0;   ///< the reads' share of the timed intervals' ticks, in [0, 1]
  double test_ticks = 0;   ///< a test's mean ticks, the reads subtracted
  double read_ticks = 0;   ///< one read's cost in context, ticks
};

/// T_IT from the counts `d` of a test-timed run, for a run that made `tests` tests (the counted
/// run's): the intervals less the reads' in-context cost, scaled to every test.
inline test_time_estimate estimate_test_time(const counts& d, double tests) {
  test_time_estimate e;
  const double n1 = static_cast<double>(d[counter::timed_tests]);
  const double n2 = static_cast<double>(d[counter::paired_tests]);
  if (n1 == 0 || n2 == 0) return e;
  const double s1 = static_cast<double>(d[counter::test_ticks]);
  const double s2 = static_cast<double>(d[counter::paired_test_ticks]);
  const double read = s2 / n2 - s1 / n1;  // one counter read, in context
  const double reads = read * (n1 + 2 * n2);
  const double t = std::max(s1 + s2 - reads, 0.0);
  e.read_ticks = read;
  e.test_ticks = t / (n1 + n2);
  e.read_share = s1 + s2 > 0 ? std::min(std::max(reads / (s1 + s2), 0.0), 1.0) : 0.0;
  e.seconds = t * cycle_clock::seconds_per_tick() * (tests / (n1 + n2));
  return e;
}

}  // namespace rayprobe
