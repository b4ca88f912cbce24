#pragma once
/// \file probe/counters.hpp
/// The computational model's counters: queries and hits by kind, intersection tests and successes,
/// traversal steps by node kind, node creation and deletion, and the ticks of timed decorators.
///
/// Counting is per thread. A traversal counts into a thread-local pending block of plain integers
/// (no atomics); the end of a query moves it into the thread's registered block, whose fields
/// only that thread writes (relaxed loads and stores, no read-modify-write), so totals() can merge
/// every live thread's block and the blocks of threads that have ended, at any time.

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <vector>

#include "config.hpp"

namespace rayprobe {

/// The kind of a ray shooting query; the testing procedure says which one it issues.
enum class query_kind : std::uint8_t { primary = 0, shadow, reflected, refracted, other };
/// Number of query kinds.
inline constexpr std::size_t query_kind_count = 5;
/// Every query kind, in report order.
inline constexpr std::array<query_kind, query_kind_count> all_query_kinds{
    query_kind::primary, query_kind::shadow, query_kind::reflected, query_kind::refracted,
    query_kind::other};

/// Name of a query kind: "primary", "shadow", "reflected", "refracted", "other".
inline const char* name(query_kind k) {
  constexpr const char* names[] = {"primary", "shadow", "reflected", "refracted", "other"};
  return names[static_cast<std::size_t>(k) % query_kind_count];
}

/// The kind of node a traversal step enters. An empty elementary node is also elementary.
enum class step_kind : std::uint8_t { generic = 0, elementary, empty_elementary };

/// One counter of the model; counts holds one value per counter.
enum class counter : std::uint8_t {
  primary_issued,
  primary_hit,
  shadow_issued,
  shadow_hit,
  reflected_issued,
  reflected_hit,
  refracted_issued,
  refracted_hit,
  other_issued,
  other_hit,
  tests,              ///< ray-object intersection tests
  successes,          ///< tests that met their object within [tmin, tmax]
  steps,              ///< traversal steps, all node kinds
  elementary_steps,   ///< steps into elementary nodes (empty ones included)
  empty_steps,        ///< steps into empty elementary nodes
  nodes_created,      ///< NEW NODE operations (dynamic structures)
  nodes_deleted,      ///< DELETE NODE operations
  query_ticks,        ///< cycle_clock ticks inside timed query decorators
  test_ticks,         ///< cycle_clock ticks inside timed test decorators
  timed_queries,      ///< queries whose time is in query_ticks
  timed_tests,        ///< tests whose time is in test_ticks
  paired_test_ticks,  ///< ticks of test intervals holding a second counter read
                      ///< (test_timing_counts)
  paired_tests,       ///< tests whose time is in paired_test_ticks
  count_              ///< number of counters (not a counter)
};
/// Number of counters.
inline constexpr std::size_t counter_count = static_cast<std::size_t>(counter::count_);

/// Report name of a counter, e.g. "tests", "primary_issued".
inline const char* name(counter c) {
  constexpr const char* names[] = {"primary_issued",
                                   "primary_hit",
                                   "shadow_issued",
                                   "shadow_hit",
                                   "reflected_issued",
                                   "reflected_hit",
                                   "refracted_issued",
                                   "refracted_hit",
                                   "other_issued",
                                   "other_hit",
                                   "tests",
                                   "successes",
                                   "steps",
                                   "elementary_steps",
                                   "empty_steps",
                                   "nodes_created",
                                   "nodes_deleted",
                                   "query_ticks",
                                   "test_ticks",
                                   "timed_queries",
                                   "timed_tests",
                                   "paired_test_ticks",
                                   "paired_tests"};
  static_assert(sizeof(names) / sizeof(names[0]) == counter_count);
  return names[static_cast<std::size_t>(c)];
}

/// The counter of queries issued of a kind.
constexpr counter issued_counter(query_kind k) {
  return static_cast<counter>(2 * static_cast<std::size_t>(k));
}
/// The counter of queries of a kind that hit an object.
constexpr counter hit_counter(query_kind k) {
  return static_cast<counter>(2 * static_cast<std::size_t>(k) + 1);
}

/// Values of all counters over some interval of execution (a run, a query, the difference of two
/// snapshots).
class counts {
 public:
  /// The value of one counter.
  std::uint64_t operator[](counter c) const { return v_[static_cast<std::size_t>(c)]; }
  /// The value of one counter, writable.
  std::uint64_t& operator[](counter c) { return v_[static_cast<std::size_t>(c)]; }

  /// Queries of kind k issued.
  std::uint64_t issued(query_kind k) const { return (*this)[issued_counter(k)]; }
  /// Queries of kind k that hit an object (for shadow queries: were occluded).
  std::uint64_t hits(query_kind k) const { return (*this)[hit_counter(k)]; }
  /// All queries, every kind (NRAYS).
  std::uint64_t queries() const {
    std::uint64_t n = 0;
    for (auto k : all_query_kinds) n += issued(k);
    return n;
  }
  /// All queries that hit, every kind.
  std::uint64_t hits() const {
    std::uint64_t n = 0;
    for (auto k : all_query_kinds) n += hits(k);
    return n;
  }

  counts& operator+=(const counts& o) {
    for (std::size_t i = 0; i < counter_count; ++i) v_[i] += o.v_[i];
    return *this;
  }
  friend counts operator+(counts a, const counts& b) { return a += b; }
  /// Difference of two snapshots (later - earlier).
  friend counts operator-(counts a, const counts& b) {
    for (std::size_t i = 0; i < counter_count; ++i) a.v_[i] -= b.v_[i];
    return a;
  }
  friend bool operator==(const counts& a, const counts& b) { return a.v_ == b.v_; }
  friend bool operator!=(const counts& a, const counts& b) { return !(a == b); }

  /// The raw values, indexed by counter.
  const std::array<std::uint64_t, counter_count>& values() const { return v_; }

 private:
  std::array<std::uint64_t, counter_count> v_{};
};

/// Per-query counts a traversal keeps in locals and commits once at the end of the query.
struct query_counts {
  std::uint32_t steps = 0;             ///< all traversal steps
  std::uint32_t elementary_steps = 0;  ///< steps into elementary nodes
  std::uint32_t empty_steps = 0;       ///< steps into empty elementary nodes
  std::uint32_t tests = 0;             ///< intersection tests
  std::uint32_t successes = 0;         ///< successful tests

  /// Counts a step into a node of the given kind.
  RAYPROBE_ALWAYS_INLINE void step(step_kind k) {
    ++steps;
    elementary_steps += k != step_kind::generic;
    empty_steps += k == step_kind::empty_elementary;
  }
  /// Counts a step into an elementary node holding `refs` object references.
  RAYPROBE_ALWAYS_INLINE void leaf(std::size_t refs) {
    ++steps;
    ++elementary_steps;
    empty_steps += refs == 0;
  }
  /// Counts a generic (inner) node step.
  RAYPROBE_ALWAYS_INLINE void inner() { ++steps; }
  /// Counts one intersection test and whether it succeeded.
  RAYPROBE_ALWAYS_INLINE void test(bool success) {
    ++tests;
    successes += success;
  }
  static constexpr bool counting = true;  ///< this type counts
};

/// What the hooks do, a run-time switch: nothing (a probe's timed runs and replays), count (at
/// start), or time the intersection tests between them (a probe's T_IT run, test_timing_counts).
enum class hook_mode : std::uint8_t { off = 0, count = 1, time_tests = 2 };

namespace detail {
/// The program's hook_mode; decorators and switched_counts count only in `count`. A plain
/// variable, not an atomic: it is set only between runs, while no query is open, and a run's
/// threads see the value set before it by the synchronisation that starts them, so a traversal
/// may keep it in a register: switched off, the hooks of bench_hooks' loop (25 steps and 4 tests a
/// query) cost 15.4% with an atomic load at each hook, nothing measurable with this.
inline std::uint8_t hooks_flag = 1;
RAYPROBE_ALWAYS_INLINE std::uint8_t hooks_mode() { return hooks_flag; }
RAYPROBE_ALWAYS_INLINE bool hooks_live() { return hooks_mode() == 1; }
}  // namespace detail

/// Sets what every hook of the program does (count at start). Set it only between runs, while no
/// query is open.
inline void set_hook_mode(hook_mode m) { detail::hooks_flag = static_cast<std::uint8_t>(m); }
/// Turns every hook, counting decorator and switched_counts on (count) or off at run time.
inline void set_hooks_active(bool on) { set_hook_mode(on ? hook_mode::count : hook_mode::off); }
/// Whether the hooks count.
inline bool hooks_active() { return detail::hooks_live(); }

/// The same interface as query_counts, doing nothing: instantiate a traversal with it for runs
/// whose counters must be compiled out.
struct no_counts {
  RAYPROBE_ALWAYS_INLINE void step(step_kind) {}
  RAYPROBE_ALWAYS_INLINE void leaf(std::size_t) {}
  RAYPROBE_ALWAYS_INLINE void inner() {}
  RAYPROBE_ALWAYS_INLINE void test(bool) {}
  static constexpr bool counting = false;  ///< this type does not count
};

/// query_counts behind the run-time switch (set_hooks_active): one traversal, instantiated once,
/// counts in a counted run and costs a predictable branch per hook in a timed one — the probe's
/// way, in which no traversal is compiled twice. The switch is read once per query.
struct switched_counts {
  query_counts q;
  bool live = detail::hooks_live();

  RAYPROBE_ALWAYS_INLINE void step(step_kind k) {
    if (RAYPROBE_UNLIKELY(live)) q.step(k);
  }
  RAYPROBE_ALWAYS_INLINE void leaf(std::size_t refs) {
    if (RAYPROBE_UNLIKELY(live)) q.leaf(refs);
  }
  RAYPROBE_ALWAYS_INLINE void inner() {
    if (RAYPROBE_UNLIKELY(live)) q.inner();
  }
  RAYPROBE_ALWAYS_INLINE void test(bool success) {
    if (RAYPROBE_UNLIKELY(live)) q.test(success);
  }
  static constexpr bool counting = true;  ///< this type counts (when the switch is on)
};

namespace detail {

/// A thread's registered counters: written only by the owning thread, read by anyone.
struct thread_block {
  std::array<std::atomic<std::uint64_t>, counter_count> v{};

  RAYPROBE_ALWAYS_INLINE void add(counter c, std::uint64_t n) {
    auto& a = v[static_cast<std::size_t>(c)];
    a.store(a.load(std::memory_order_relaxed) + n, std::memory_order_relaxed);
  }
  counts load() const {
    counts c;
    for (std::size_t i = 0; i < counter_count; ++i)
      c[static_cast<counter>(i)] = v[i].load(std::memory_order_relaxed);
    return c;
  }
};

/// The registry of live thread blocks and the merged totals of ended threads.
class registry {
 public:
  static registry& instance() {
    // Never destroyed: thread-local handles may detach during static destruction.
    static registry* r = new registry;
    return *r;
  }
  void attach(thread_block* b) {
    std::lock_guard<std::mutex> lock(m_);
    live_.push_back(b);
  }
  void detach(thread_block* b) {
    std::lock_guard<std::mutex> lock(m_);
    retired_ += b->load();
    for (auto& p : live_)
      if (p == b) {
        p = live_.back();
        live_.pop_back();
        break;
      }
  }
  counts totals() {
    std::lock_guard<std::mutex> lock(m_);
    counts c = retired_;
    for (auto* b : live_) c += b->load();
    return c;
  }
  void reset() {
    std::lock_guard<std::mutex> lock(m_);
    retired_ = counts{};
    for (auto* b : live_)
      for (auto& a : b->v) a.store(0, std::memory_order_relaxed);
  }
  std::size_t live_threads() {
    std::lock_guard<std::mutex> lock(m_);
    return live_.size();
  }

 private:
  std::mutex m_;
  std::vector<thread_block*> live_;
  counts retired_;
};

/// Counts made by hooks since this thread's last commit: plain integers, trivially initialised,
/// so access is a thread-pointer-relative load without a guard.
struct pending_counts {
  std::uint64_t steps, elementary_steps, empty_steps, tests, successes, nodes_created,
      nodes_deleted, test_ticks, timed_tests;
  query_kind kind;  ///< the kind given to the open query's begin hook
};
inline thread_local pending_counts pending{};

/// Moves pending counts into a thread block.
inline void commit_pending_into(pending_counts& p, thread_block& b) {
  b.add(counter::steps, p.steps);
  b.add(counter::elementary_steps, p.elementary_steps);
  b.add(counter::empty_steps, p.empty_steps);
  b.add(counter::tests, p.tests);
  b.add(counter::successes, p.successes);
  if (RAYPROBE_UNLIKELY(p.nodes_created | p.nodes_deleted | p.timed_tests)) {
    b.add(counter::nodes_created, p.nodes_created);
    b.add(counter::nodes_deleted, p.nodes_deleted);
    b.add(counter::test_ticks, p.test_ticks);
    b.add(counter::timed_tests, p.timed_tests);
  }
  const query_kind k = p.kind;
  p = pending_counts{};
  p.kind = k;
}

/// Registers this thread's block on first use and merges it into the totals when the thread ends.
struct thread_handle {
  thread_block block;
  thread_handle() { registry::instance().attach(&block); }
  ~thread_handle() {
    commit_pending_into(pending, block);  // counts made outside a query are kept too
    registry::instance().detach(&block);
  }
  thread_handle(const thread_handle&) = delete;
  thread_handle& operator=(const thread_handle&) = delete;
};

/// This thread's registered block.
inline thread_block& this_thread_block() {
  thread_local thread_handle h;
  return h.block;
}

/// Moves this thread's pending counts into its registered block.
inline void commit_pending() { commit_pending_into(pending, this_thread_block()); }

/// Ends a query of kind k: counts it (and its hit) and commits the pending counts.
inline void end_query(query_kind k, bool hit) {
  thread_block& b = this_thread_block();
  b.add(issued_counter(k), 1);
  b.add(hit_counter(k), hit ? 1 : 0);
  commit_pending();
}

}  // namespace detail

/// Totals over every thread since the start or the last reset_totals(): ended threads and the
/// committed counts of live ones. Exact once every thread's queries have ended.
inline counts totals() {
  detail::commit_pending();
  return detail::registry::instance().totals();
}

/// Sets every total to zero; call only while no other thread is counting.
inline void reset_totals() {
  detail::pending = detail::pending_counts{};
  detail::registry::instance().reset();
}

/// Commits one query's locally kept counts (from a traversal written with query_counts) as a query
/// of kind k that did or did not hit.
inline void commit(query_kind k, bool hit, const query_counts& q) {
  detail::thread_block& b = detail::this_thread_block();
  b.add(issued_counter(k), 1);
  b.add(hit_counter(k), hit ? 1 : 0);
  b.add(counter::steps, q.steps);
  b.add(counter::elementary_steps, q.elementary_steps);
  b.add(counter::empty_steps, q.empty_steps);
  b.add(counter::tests, q.tests);
  b.add(counter::successes, q.successes);
}

/// Commits one query instantiated with switched_counts, if its switch was on.
inline void commit(query_kind k, bool hit, const switched_counts& c) {
  if (c.live) commit(k, hit, c.q);
}

/// Commits one query instantiated with no_counts: nothing to do.
inline void commit(query_kind, bool, const no_counts&) {}

/// Counts over an interval: construct at its start, read elapsed() at its end.
class counts_since {
 public:
  counts_since() : start_(totals()) {}
  /// Counts added by every thread since construction.
  counts elapsed() const { return totals() - start_; }

 private:
  counts start_;
};

}  // namespace rayprobe
