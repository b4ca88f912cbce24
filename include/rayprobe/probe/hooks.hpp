#pragma once
/// \file probe/hooks.hpp
/// Macros for intrusive instrumentation of a traversal; with RAYPROBE_ENABLE=0 each is ((void)0)
/// and its arguments are not evaluated. With RAYPROBE_ENABLE=1 each counts while the run-time
/// switch is on (set_hooks_active, which the probe sets by its phase) and is one predictable
/// branch otherwise, so one compilation serves the counted and the timed runs.
///
///     RAYPROBE_QUERY_BEGIN(rayprobe::query_kind::primary);
///     while (node) {
///       if (node->is_leaf()) {
///         RAYPROBE_STEP_LEAF(node->count);
///         for (auto* o : node->objects()) { bool h = o->hit(ray); RAYPROBE_TEST(h); }
///       } else {
///         RAYPROBE_STEP_GENERIC();
///       }
///     }
///     RAYPROBE_QUERY_END(found != nullptr);

#include "config.hpp"
#include "counters.hpp"
#include "test_timing_counts.hpp"

namespace rayprobe::detail {

// Each hook counts only while the run-time switch says count (set_hook_mode; the probe's phase),
// times the tests between it and the next hook in a probe's T_IT run (time_tests), and is one
// predictable branch when off.
/// This thread's test timer for hook_mode::time_tests (the probe resets and commits it per query).
inline test_timing_counts& hook_timer() {
  static thread_local test_timing_counts t;
  return t;
}
RAYPROBE_COLD inline void hook_timed_step(step_kind k) { hook_timer().step(k); }
RAYPROBE_COLD inline void hook_timed_leaf(std::size_t refs) { hook_timer().leaf(refs); }
RAYPROBE_COLD inline void hook_timed_test(bool success) { hook_timer().test(success); }

RAYPROBE_ALWAYS_INLINE void hook_step(step_kind k) {
  const std::uint8_t m = hooks_mode();
  if (RAYPROBE_LIKELY(m == 0)) return;  // laid out for the timed runs
  if (RAYPROBE_UNLIKELY(m == 2)) return hook_timed_step(k);
  pending_counts& p = pending;
  ++p.steps;
  p.elementary_steps += k != step_kind::generic;
  p.empty_steps += k == step_kind::empty_elementary;
}
RAYPROBE_ALWAYS_INLINE void hook_leaf(std::size_t refs) {
  const std::uint8_t m = hooks_mode();
  if (RAYPROBE_LIKELY(m == 0)) return;
  if (RAYPROBE_UNLIKELY(m == 2)) return hook_timed_leaf(refs);
  pending_counts& p = pending;
  ++p.steps;
  ++p.elementary_steps;
  p.empty_steps += refs == 0;
}
RAYPROBE_ALWAYS_INLINE void hook_test(bool success) {
  const std::uint8_t m = hooks_mode();
  if (RAYPROBE_LIKELY(m == 0)) return;
  if (RAYPROBE_UNLIKELY(m == 2)) return hook_timed_test(success);
  pending_counts& p = pending;
  ++p.tests;
  p.successes += success;
}
RAYPROBE_ALWAYS_INLINE void hook_begin(query_kind k) { pending.kind = k; }
RAYPROBE_ALWAYS_INLINE void hook_end(bool hit) {
  if (RAYPROBE_UNLIKELY(hooks_live())) end_query(pending.kind, hit);
}
RAYPROBE_ALWAYS_INLINE void hook_node_new() { pending.nodes_created += hooks_live(); }
RAYPROBE_ALWAYS_INLINE void hook_node_delete() { pending.nodes_deleted += hooks_live(); }

}  // namespace rayprobe::detail

#if RAYPROBE_ENABLE
/// Starts a query of the given rayprobe::query_kind on this thread.
#define RAYPROBE_QUERY_BEGIN(kind) ::rayprobe::detail::hook_begin(kind)
/// Ends this thread's open query; `hit` says whether it found an object.
#define RAYPROBE_QUERY_END(hit) ::rayprobe::detail::hook_end(static_cast<bool>(hit))
/// Counts a traversal step into a node of the given rayprobe::step_kind.
#define RAYPROBE_STEP(kind) ::rayprobe::detail::hook_step(kind)
/// Counts a step into a generic (inner) node.
#define RAYPROBE_STEP_GENERIC() ::rayprobe::detail::hook_step(::rayprobe::step_kind::generic)
/// Counts a step into an elementary node holding `refs` object references (empty when 0).
#define RAYPROBE_STEP_LEAF(refs) ::rayprobe::detail::hook_leaf(static_cast<std::size_t>(refs))
/// Counts one ray-object intersection test; `success` says whether it met the object.
#define RAYPROBE_TEST(success) ::rayprobe::detail::hook_test(static_cast<bool>(success))
/// Counts a NEW NODE operation of a dynamic structure.
#define RAYPROBE_NODE_NEW() ::rayprobe::detail::hook_node_new()
/// Counts a DELETE NODE operation of a dynamic structure.
#define RAYPROBE_NODE_DELETE() ::rayprobe::detail::hook_node_delete()
/// Commits this thread's counts made outside any query (e.g. by a build).
#define RAYPROBE_FLUSH() ::rayprobe::detail::commit_pending()
#else
#define RAYPROBE_QUERY_BEGIN(kind) ((void)0)
#define RAYPROBE_QUERY_END(hit) ((void)0)
#define RAYPROBE_STEP(kind) ((void)0)
#define RAYPROBE_STEP_GENERIC() ((void)0)
#define RAYPROBE_STEP_LEAF(refs) ((void)0)
#define RAYPROBE_TEST(success) ((void)0)
#define RAYPROBE_NODE_NEW() ((void)0)
#define RAYPROBE_NODE_DELETE() ((void)0)
#define RAYPROBE_FLUSH() ((void)0)
#endif
