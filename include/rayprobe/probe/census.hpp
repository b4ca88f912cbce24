#pragma once
/// \file probe/census.hpp
/// The S subset: NG, NE, NEE, NER of a data structure — by a walk over a static structure's nodes,
/// or as running maxima fed by the new/delete hooks of a dynamic one.

#include <algorithm>
#include <cstdint>
#include <mutex>
#include <vector>

#include "counters.hpp"

namespace rayprobe {

/// Static properties of a DS (docs/method.md §2, subset S).
struct census {
  std::uint64_t NG = 0;   ///< generic nodes
  std::uint64_t NE = 0;   ///< elementary nodes
  std::uint64_t NEE = 0;  ///< empty elementary nodes
  std::uint64_t NER = 0;  ///< object references held in elementary nodes

  /// Counts one generic node.
  void add_generic(std::uint64_t n = 1) { NG += n; }
  /// Counts one elementary node holding `refs` object references.
  void add_elementary(std::uint64_t refs) {
    ++NE;
    NEE += refs == 0;
    NER += refs;
  }
  friend bool operator==(const census& a, const census& b) {
    return a.NG == b.NG && a.NE == b.NE && a.NEE == b.NEE && a.NER == b.NER;
  }
  friend bool operator!=(const census& a, const census& b) { return !(a == b); }
};

/// Census of a tree by a depth-first walk from `root` without recursion.
/// `children(node, push)` calls push(child) for each child of a generic node and none for an
/// elementary one; `refs(node)` gives an elementary node's object reference count;
/// `is_elementary(node)` tells the two apart. Node is any copyable handle (pointer, index).
template <class Node, class IsElementary, class Children, class Refs>
census census_of_tree(Node root, IsElementary is_elementary, Children children, Refs refs) {
  census c;
  std::vector<Node> stack{root};
  while (!stack.empty()) {
    Node n = stack.back();
    stack.pop_back();
    if (is_elementary(n)) {
      c.add_elementary(static_cast<std::uint64_t>(refs(n)));
    } else {
      c.add_generic();
      children(n, [&](Node child) { stack.push_back(child); });
    }
  }
  return c;
}

/// Census of a dynamic DS: current values and the maximum each figure reached, fed on node
/// creation and deletion (and on a change of an elementary node's references). Thread-safe;
/// these events are rare next to traversal steps. Each call also counts the NEW/DELETE NODE
/// operation in this thread's counters.
class dynamic_census {
 public:
  /// A node was created: generic, or elementary with `refs` references.
  void on_create(step_kind kind, std::uint64_t refs = 0) {
    ++detail::pending.nodes_created;
    std::lock_guard<std::mutex> lock(m_);
    apply(kind, refs, +1);
  }
  /// A node was deleted: generic, or elementary with `refs` references.
  void on_delete(step_kind kind, std::uint64_t refs = 0) {
    ++detail::pending.nodes_deleted;
    std::lock_guard<std::mutex> lock(m_);
    apply(kind, refs, -1);
  }
  /// The current values.
  census current() const {
    std::lock_guard<std::mutex> lock(m_);
    return now_;
  }
  /// The maximum each figure reached since construction (the S subset of a dynamic DS).
  census maxima() const {
    std::lock_guard<std::mutex> lock(m_);
    return max_;
  }

 private:
  void apply(step_kind kind, std::uint64_t refs, int sign) {
    auto upd = [sign](std::uint64_t& v, std::uint64_t d) {
      v = sign > 0 ? v + d : v - std::min(v, d);
    };
    if (kind == step_kind::generic) {
      upd(now_.NG, 1);
    } else {
      upd(now_.NE, 1);
      upd(now_.NEE, refs == 0 ? 1 : 0);
      upd(now_.NER, refs);
    }
    max_.NG = std::max(max_.NG, now_.NG);
    max_.NE = std::max(max_.NE, now_.NE);
    max_.NEE = std::max(max_.NEE, now_.NEE);
    max_.NER = std::max(max_.NER, now_.NER);
  }
  mutable std::mutex m_;
  census now_, max_;
};

}  // namespace rayprobe
