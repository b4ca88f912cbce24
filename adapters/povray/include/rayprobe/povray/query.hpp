#pragma once
/// \file povray/query.hpp
/// The per-thread side of the hooks: the kind and ray-tree depth a spawn site gives the next
/// query, the open query (its closest-hit top-level object, its recording or replay), and the
/// scope of one per-object intersection routine.
///
/// Counting conventions for POV-Ray-style tracers:
/// * a query is one call of the scene's closest-hit routine (the traversal entry), of the kind its
///   spawn site named (ray-kind flags are inherited by child rays, so the kind is set where a ray
///   is made, not read from the ray); a query with no spawn site is `other`;
/// * a test is one call of a per-object routine for a top-level object while a query is open (or
///   armed, for a shadow cache tested outside the structure); calls nested inside it (a bounded_by
///   test, CSG children) belong to that test; it succeeds when it found an intersection the routine
///   accepts;
/// * the recorded answer is the top-level object whose successful test gave the smallest depth
///   (first one on ties, as the traversals keep the first of equal depths).

#include <cstdint>
#include <limits>

#include "rayprobe/clock.hpp"
#include "rayprobe/counters.hpp"
#include "rayprobe/hooks.hpp"
#include "session.hpp"

namespace rayprobe::povray {
// Bodies below depend on RAYPROBE_ENABLE: one copy per setting (config.hpp).
RAYPROBE_SWITCHED_BEGIN

namespace detail {

/// A thread's hook state.
struct thread_state {
  query_kind next_kind = query_kind::other;  ///< kind of the next query, from its spawn site
  std::uint32_t next_depth = 0;              ///< ray-tree depth of the next query
  bool open = false;                         ///< a query is open
  bool armed = false;                        ///< the next test counts outside a query
  std::uint32_t in_test = 0;                 ///< depth of nested per-object routines
  const void* best = nullptr;                ///< top-level object of the closest successful test
  double best_depth = 0;                     ///< its depth
};
inline thread_local thread_state tls{};

}  // namespace detail

/// Names the kind (and ray-tree depth) of the next query this thread issues.
inline void next_query(query_kind k, std::uint32_t depth = 0) {
  detail::tls.next_kind = k;
  detail::tls.next_depth = depth;
}
/// Takes the kind a spawn site named for the next query, leaving `other`.
inline query_kind take_spawn_kind() {
  const query_kind k = detail::tls.next_kind;
  detail::tls.next_kind = query_kind::other;
  return k;
}
/// Makes the next per-object test count although no query is open (a cache tested before the
/// structure); its counts join the next query on this thread.
inline void arm_test() {
  if (session::instance().active() && !detail::tls.open) detail::tls.armed = true;
}
/// A query answered by a cache outside the structure (one armed test, a hit): counted as a query
/// of kind k, not recorded (a replay repeats the same cache test).
inline void cache_answered([[maybe_unused]] query_kind k) {
  if (!session::instance().active()) return;
  detail::tls.armed = false;
  RAYPROBE_QUERY_BEGIN(k);
  RAYPROBE_QUERY_END(true);
}
/// Counts a traversal step into a generic node of the open query.
RAYPROBE_ALWAYS_INLINE void step_generic() {
  if (detail::tls.open) RAYPROBE_STEP_GENERIC();
}
/// Counts a traversal step into an elementary node of the open query holding `refs` references.
RAYPROBE_ALWAYS_INLINE void step_leaf([[maybe_unused]] std::size_t refs) {
  if (detail::tls.open) RAYPROBE_STEP_LEAF(refs);
}

/// One closest-hit query: from the traversal entry to its return. `best_depth` is the caller's
/// closest depth, set to the query's limit on entry and lowered by every accepted hit, so the
/// query hit when it ends below its entry value. Origin and direction are anything indexable by
/// 0..2; they go, quantised, into the fingerprint with the kind and the ray-tree depth.
class query_scope {
 public:
  template <class Origin, class Direction>
  query_scope(const double& best_depth, const Origin& o, const Direction& d)
      : best_(best_depth) {
    session& s = session::instance();
    detail::thread_state& t = detail::tls;
    kind_ = t.next_kind;
    const std::uint32_t depth = t.next_depth;
    t.next_kind = query_kind::other;
    t.next_depth = 0;
    if (!s.active() || t.open) return;  // outside the render window, or nested
    live_ = true;
    entry_ = best_depth;
    t.open = true;
    t.armed = false;
    t.best = nullptr;
    t.best_depth = std::numeric_limits<double>::infinity();
    RAYPROBE_QUERY_BEGIN(kind_);
    if (s.mode() == run_mode::record || s.mode() == run_mode::replay) {
      fingerprint f;
      f.add(o[0], o[1]).add(o[2], d[0]).add(d[1], d[2]);  // pairs: one conversion each
      f.add_int(static_cast<std::uint32_t>(kind_)).add_int(depth);
      fp_ = f.value();
      keyed_ = s.next_key(key_);
      if (keyed_ && s.mode() == run_mode::replay) {
        replaying_ = true;
        const std::int32_t id = s.replay_in()->next(key_, fp_);
        recorded_ = s.object_at(id);
        recorded_id_ = id;
      }
    }
  }
  ~query_scope() {
    if (!live_) return;
    session& s = session::instance();
    detail::thread_state& t = detail::tls;
    const bool hit = best_ < entry_;
    if (keyed_ && s.mode() == run_mode::record && s.recording_out()) {
      std::int32_t id = no_id;
      if (hit) {
        id = s.id_of(t.best);
        if (id == no_id) s.count_unattributed();
      }
      s.recording_out()->append(key_, record{id, fp_});
    }
    if (replaying_ && recorded_id_ != no_id && !hit) s.count_answer_mismatch();
    t.open = false;
    t.best = nullptr;
    RAYPROBE_QUERY_END(hit);
  }
  query_scope(const query_scope&) = delete;
  query_scope& operator=(const query_scope&) = delete;

  /// Whether the traversal must be skipped: answer by one test of recorded<T>() (none: no hit).
  bool replaying() const { return replaying_; }
  /// The recorded top-level object, as the tracer's object pointer type (nullptr: none).
  template <class T>
  T recorded() const {
    return static_cast<T>(const_cast<void*>(recorded_));
  }
  /// The query's kind.
  query_kind kind() const { return kind_; }

 private:
  const double& best_;
  double entry_ = 0;
  query_kind kind_ = query_kind::other;
  bool live_ = false, keyed_ = false, replaying_ = false;
  query_key key_{};
  std::uint32_t fp_ = 0;
  const void* recorded_ = nullptr;
  std::int32_t recorded_id_ = no_id;
};

/// One call of a per-object intersection routine for `object`. Counts as a test when a query is
/// open (or a test armed) and no other test is running on this thread; met(depth) marks each
/// intersection the routine accepts. In replay mode the test is timed (cycle clock).
class test_scope {
 public:
  explicit test_scope(const void* object) : object_(object) {
    detail::thread_state& t = detail::tls;
    if (t.in_test != 0 || !(t.open || t.armed)) return;
    t.armed = false;
    ++t.in_test;
    live_ = true;
    timed_ = session::instance().mode() == run_mode::replay;
    if (timed_) start_ = cycle_clock::now();
  }
  ~test_scope() {
    if (!live_) return;
    if (timed_) {
      const std::uint64_t dt = cycle_clock::now() - start_;
      ::rayprobe::detail::pending.test_ticks += dt;
      ++::rayprobe::detail::pending.timed_tests;
    }
    detail::thread_state& t = detail::tls;
    --t.in_test;
    RAYPROBE_TEST(met_);
    if (met_ && depth_ < t.best_depth) {
      t.best_depth = depth_;
      t.best = object_;
    }
  }
  test_scope(const test_scope&) = delete;
  test_scope& operator=(const test_scope&) = delete;

  /// The routine accepted an intersection at `depth` (the last call gives the closest).
  void met(double depth) {
    if (!live_) return;
    if (!met_ || depth < depth_) depth_ = depth;
    met_ = true;
  }

 private:
  const void* object_;
  bool live_ = false, timed_ = false, met_ = false;
  double depth_ = 0;
  std::uint64_t start_ = 0;
};

/// The build of the acceleration structure over `objects`: timed (wall); when it ends, the render
/// window opens with the objects' ids. `method` is read at the end (a tracer may fall back to no
/// structure for few objects): 0 none, 1 bounding box tree, 2 BSP tree.
template <class Object, class Method>
class build_scope {
 public:
  build_scope(const std::vector<Object*>& objects, const Method& method)
      : objects_(objects), method_(method), start_(steady_clock::now()) {
    session::instance().clear_census();
  }
  ~build_scope() {
    session& s = session::instance();
    s.set_build_time(static_cast<double>(steady_clock::now() - start_) * 1e-9);
    const char* names[] = {"none", "bbox", "bsp"};
    const int m = static_cast<int>(method_);
    const char* structure = m >= 0 && m <= 2 ? names[m] : "other";
    if (m == 0) s.set_census(census{});
    s.start_render(objects_, structure);
  }
  build_scope(const build_scope&) = delete;
  build_scope& operator=(const build_scope&) = delete;

 private:
  const std::vector<Object*>& objects_;
  const Method& method_;
  std::uint64_t start_;
};

/// A stand-in for query_scope when the hooks are compiled out: never replays.
struct no_query {
  static constexpr bool replaying() { return false; }
  template <class T>
  static constexpr T recorded() {
    return nullptr;
  }
};

RAYPROBE_SWITCHED_END
}  // namespace rayprobe::povray
