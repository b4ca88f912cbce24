#pragma once
/// \file povray/query.hpp
/// The per-thread side of the hooks: the kind and ray-tree depth a spawn site gives the next
/// query, the query site that hands the scene's closest-hit routine to the probe, and the scope
/// of one per-object intersection routine.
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
///   (first one on ties, as the traversals keep the first of equal depths);
/// * a shadow query the light's cache answers (its cached occluder tested first and hit) is a
///   query too: one test, no steps; a replay makes the same cache test (the tracer's own) and
///   then the ideal RSA's one test of the recorded object.

#include <cstdint>
#include <limits>
#include <type_traits>
#include <vector>

#include "rayprobe/probe/clock.hpp"
#include "rayprobe/probe/counters.hpp"
#include "rayprobe/probe/hooks.hpp"
#include "session.hpp"

namespace rayprobe::povray {
// Bodies below depend on RAYPROBE_ENABLE: one copy per setting (config.hpp).
RAYPROBE_SWITCHED_BEGIN

namespace detail {

/// A thread's hook state.
struct thread_state {
  query_kind next_kind = query_kind::other;  ///< kind of the next query, from its spawn site
  std::uint32_t next_depth = 0;              ///< ray-tree depth of the next query
  bool open = false;                         ///< a query is open (its site is inside the probe)
  bool armed = false;                        ///< the next test counts outside a query
  std::uint32_t in_test = 0;                 ///< depth of nested per-object routines
  const void* best = nullptr;                ///< top-level object of the closest successful test
  double best_depth = 0;                     ///< its depth
};
inline thread_local thread_state tls{};

/// The object type a site's single test takes (its one parameter).
template <class F>
struct test_object : test_object<decltype(&F::operator())> {};
template <class C, class R, class A>
struct test_object<R (C::*)(A) const> {
  using type = A;
};

template <class Test>
bool run_test(const void* site, std::int32_t id) {
  using object = typename test_object<Test>::type;
  const void* o = session::instance().object_at(id);
  if (!o) return false;
  return (*static_cast<const Test*>(site))(static_cast<object>(const_cast<void*>(o)));
}

/// The census of the structure being built (set_census), taken when its build ends.
inline census& census_now() {
  static census c;
  return c;
}

template <class Origin, class Direction>
std::uint32_t ray_fingerprint(const Origin& o, const Direction& d, std::uint32_t depth) {
  fingerprint f;
  f.add(o[0], o[1]).add(o[2], d[0]).add(d[1], d[2]);  // pairs: one conversion each
  return f.add_int(depth).value();
}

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

/// Whether the site must hand this query to the probe: a phase is open and no query is (the
/// site's routine called again by the probe runs its own body).
inline bool site_open() { return session::instance().live() && !detail::tls.open; }

/// The query site: answers the closest-hit query of the ray (origin, direction) by the probe's
/// phase. `rsa()` is the site's own routine (called again: the site is skipped while the query
/// is open), `test(object)` one test of a top-level object that updates the site's hit when it
/// is closer (true then). Returns whether the query hit.
template <class Origin, class Direction, class Rsa, class Test>
bool shoot(const Origin& origin, const Direction& direction, const Rsa& rsa, const Test& test) {
  session& s = session::instance();
  detail::thread_state& t = detail::tls;
  const query_kind kind = t.next_kind;
  const std::uint32_t depth = t.next_depth;
  t.next_kind = query_kind::other;
  t.next_depth = 0;
  if (RAYPROBE_UNLIKELY(!s.render_thread())) return rsa();
  const query q{&test, &detail::run_test<Test>, detail::ray_fingerprint(origin, direction, depth)};
  answer a;
  t.open = true;
  t.best = nullptr;
  t.best_depth = std::numeric_limits<double>::infinity();
  const bool hit = s.probe().shoot(kind, q, a, [&](const query&, answer& h) {
    const bool found = rsa();
    if (found) {
      h.id = s.id_of(t.best);
      if (RAYPROBE_UNLIKELY(h.id == no_id) && hooks_active())
        s.fail("a hit that no per-object test accepted (a RAYPROBE_POV_TEST/MET hook missing?)");
    }
    return found;
  });
  t.open = false;
  t.armed = false;
  t.best = nullptr;
  return hit;
}

/// Makes the next per-object test count although no query is open (a cache tested before the
/// structure); its counts join this thread's next query.
inline void arm_test() {
  if (session::instance().live() && hooks_active() && !detail::tls.open) detail::tls.armed = true;
}
/// A shadow query the light's cache answered (the armed test of `cached` hit): a query of the
/// probe whose answer is `cached`, at ray-tree depth `depth`; `test(object)` repeats the cache's
/// test (the replay's one test).
template <class Object, class Origin, class Direction, class Test>
void cache_answered(const Object* cached, const Origin& origin, const Direction& direction,
                    std::uint32_t depth, const Test& test) {
  if (!site_open()) return;
  detail::tls.armed = false;
  next_query(query_kind::shadow, depth);
  (void)shoot(
      origin, direction,
      [&] {
        detail::tls.best = cached;
        return true;
      },
      test);
}

/// Counts a traversal step into a generic node of the open query.
RAYPROBE_ALWAYS_INLINE void step_generic() {
  if (detail::tls.open) RAYPROBE_STEP_GENERIC();
}
/// Counts a traversal step into an elementary node of the open query holding `refs` references.
RAYPROBE_ALWAYS_INLINE void step_leaf([[maybe_unused]] std::size_t refs) {
  if (detail::tls.open) RAYPROBE_STEP_LEAF(refs);
}

/// One call of a per-object intersection routine for `object`. Counts as a test when the hooks
/// are on, a query is open (or a test armed) and no other test is running on this thread;
/// met(depth) marks each intersection the routine accepts.
class test_scope {
 public:
  explicit test_scope(const void* object) : object_(object) {
    detail::thread_state& t = detail::tls;
    if (RAYPROBE_LIKELY(!hooks_active()) || t.in_test != 0 || !(t.open || t.armed)) return;
    if (t.armed) {  // the cache's test: its object is the query's answer if it hits
      t.armed = false;
      t.best = nullptr;
      t.best_depth = std::numeric_limits<double>::infinity();
    }
    ++t.in_test;
    live_ = true;
  }
  ~test_scope() {
    if (!live_) return;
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
  bool live_ = false, met_ = false;
  double depth_ = 0;
};

/// The build of the acceleration structure over `objects`, timed in process CPU time (hooks
/// off); when it ends, the render window opens with the objects' ids. `method` is read at the
/// end (a tracer may fall back to no structure for few objects): 0 none, 1 bounding box tree,
/// 2 BSP tree. The census is the one set_census gave during the build.
template <class Object, class Method>
class build_scope {
 public:
  build_scope(const std::vector<Object*>& objects, const Method& method)
      : objects_(objects), method_(method) {
    detail::census_now() = census{};
    set_hooks_active(false);
  }
  ~build_scope() {
    const double seconds = cpu_.seconds();
    set_hooks_active(true);
    const char* names[] = {"none", "bbox", "bsp"};
    const int m = static_cast<int>(method_);
    session::instance().built(objects_, m >= 0 && m <= 2 ? names[m] : "other", seconds,
                              detail::census_now());
  }
  build_scope(const build_scope&) = delete;
  build_scope& operator=(const build_scope&) = delete;

 private:
  const std::vector<Object*>& objects_;
  const Method& method_;
  stopwatch<process_cpu_clock> cpu_;
};

/// The census of the structure being built.
inline void set_census(const census& c) { detail::census_now() = c; }

RAYPROBE_SWITCHED_END
}  // namespace rayprobe::povray
