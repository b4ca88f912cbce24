#pragma once
/// \file probe/decorators.hpp
/// Non-intrusive instrumentation: wrap a foreign structure's callables instead of editing them.
///
/// * count_tests(test)       — an intersection callable; counts tests and successes.
/// * count_queries(query)    — a closest-hit or any-hit query; counts queries and hits by kind and
///                             commits the counts its callees made during the query.
/// * count_inner(visit), count_leaves(visit, refs) — a traversal's inner- and leaf-node callables
///                             (as madmann91/bvh's intersect takes them); count traversal steps.
///
/// A result counts as a success / hit when it converts to true (bool, pointer, std::optional), or
/// as a given predicate says. With RAYPROBE_ENABLE=0 every factory returns the callable itself.

#include <cstddef>
#include <type_traits>
#include <utility>

#include "clock.hpp"
#include "config.hpp"
#include "counters.hpp"
#include "hooks.hpp"

namespace rayprobe {

/// The default success / hit predicate: contextual conversion to bool.
struct truthy {
  template <class R>
  constexpr bool operator()(const R& r) const {
    return static_cast<bool>(r);
  }
};

/// Whether a decorator also times each call (into the query_ticks / test_ticks counters).
enum class timing : bool { off = false, on = true };

/// Wraps an intersection callable: each call is one counted test.
template <class F, class Success = truthy, timing Timed = timing::off>
class counted_test {
 public:
  explicit counted_test(F f, Success s = {}) : f_(std::move(f)), ok_(std::move(s)) {}
  template <class... A>
  decltype(auto) operator()(A&&... args) {
    std::uint64_t t0 = 0;
    if constexpr (Timed == timing::on) t0 = cycle_clock::now();
    decltype(auto) r = f_(std::forward<A>(args)...);
    if constexpr (Timed == timing::on) {
      detail::pending.test_ticks += cycle_clock::now() - t0;
      ++detail::pending.timed_tests;
    }
    detail::hook_test(ok_(r));
    return r;
  }
  /// The wrapped callable.
  F& inner() { return f_; }

 private:
  F f_;
  Success ok_;
};

/// Wraps a query function; call it as q(kind, args...) and it counts one query of that kind.
template <class F, class Hit = truthy, timing Timed = timing::off>
class counted_query {
 public:
  explicit counted_query(F f, Hit h = {}) : f_(std::move(f)), hit_(std::move(h)) {}
  template <class... A>
  decltype(auto) operator()(query_kind kind, A&&... args) {
    std::uint64_t t0 = 0;
    if constexpr (Timed == timing::on) t0 = cycle_clock::now();
    decltype(auto) r = f_(std::forward<A>(args)...);
    if constexpr (Timed == timing::on) {
      const std::uint64_t dt = cycle_clock::now() - t0;
      detail::thread_block& b = detail::this_thread_block();
      b.add(counter::query_ticks, dt);
      b.add(counter::timed_queries, 1);
    }
    detail::end_query(kind, hit_(r));
    return r;
  }
  /// The wrapped callable.
  F& inner() { return f_; }

 private:
  F f_;
  Hit hit_;
};

/// Wraps a traversal callable called once per visit of a node of a fixed kind.
template <class F>
class counted_visit {
 public:
  counted_visit(F f, step_kind k) : f_(std::move(f)), kind_(k) {}
  template <class... A>
  decltype(auto) operator()(A&&... args) {
    detail::hook_step(kind_);
    return f_(std::forward<A>(args)...);
  }

 private:
  F f_;
  step_kind kind_;
};

/// Wraps a leaf-visit callable; refs(args...) gives the number of object references in the leaf.
template <class F, class Refs>
class counted_leaf_visit {
 public:
  counted_leaf_visit(F f, Refs r) : f_(std::move(f)), refs_(std::move(r)) {}
  template <class... A>
  decltype(auto) operator()(A&&... args) {
    detail::hook_leaf(static_cast<std::size_t>(refs_(args...)));
    return f_(std::forward<A>(args)...);
  }

 private:
  F f_;
  Refs refs_;
};

RAYPROBE_SWITCHED_BEGIN

/// Counts every call of an intersection callable as a test; success when the result is truthy.
template <class F, class Success = truthy>
auto count_tests(F f, Success s = {}) {
  if constexpr (enabled)
    return counted_test<F, Success>(std::move(f), std::move(s));
  else
    return f;
}
/// As count_tests, and also times each call with cycle_clock (adds a clock read pair per test).
template <class F, class Success = truthy>
auto time_tests(F f, Success s = {}) {
  if constexpr (enabled)
    return counted_test<F, Success, timing::on>(std::move(f), std::move(s));
  else
    return f;
}
/// Counts every call q(kind, args...) of a query function as a query of that kind.
template <class F, class Hit = truthy>
auto count_queries(F f, Hit h = {}) {
  if constexpr (enabled) {
    return counted_query<F, Hit>(std::move(f), std::move(h));
  } else {
    return [f = std::move(f)](query_kind, auto&&... a) mutable -> decltype(auto) {
      return f(std::forward<decltype(a)>(a)...);
    };
  }
}
/// As count_queries, and also times each query with cycle_clock (RSA time).
template <class F, class Hit = truthy>
auto time_queries(F f, Hit h = {}) {
  if constexpr (enabled) {
    return counted_query<F, Hit, timing::on>(std::move(f), std::move(h));
  } else {
    return [f = std::move(f)](query_kind, auto&&... a) mutable -> decltype(auto) {
      return f(std::forward<decltype(a)>(a)...);
    };
  }
}
/// Counts every call of an inner-node callable as a generic step.
template <class F>
auto count_inner(F f) {
  if constexpr (enabled)
    return counted_visit<F>(std::move(f), step_kind::generic);
  else
    return f;
}
/// Counts every call of a leaf callable as an elementary step (empty when refs(args...) is 0).
template <class F, class Refs>
auto count_leaves(F f, Refs refs) {
  if constexpr (enabled)
    return counted_leaf_visit<F, Refs>(std::move(f), std::move(refs));
  else
    return f;
}

RAYPROBE_SWITCHED_END

}  // namespace rayprobe
