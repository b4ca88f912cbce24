#pragma once
/// \file rsa/detail/bvh_collapse.hpp
/// The 4-wide BVH from the binary one: each wide node takes an inner binary node's two children
/// and, while it has fewer than four, replaces the inner child of largest surface area by that
/// child's two children (the slots keep the binary tree's left-to-right order). Leaves are the
/// binary tree's leaves; wide nodes are stored in depth-first order, the root first.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "../bvh_node.hpp"
#include "../bvh_wide_node.hpp"
#include "bvh_build.hpp"

namespace rayprobe::rsa::detail {

/// Traversal stack entries enough for any collapsed tree: it is no deeper than the binary one,
/// and each node entered pushes at most three.
inline constexpr int bvh4_stack_size = 3 * bvh_stack_size;

/// The collapsed tree: its inner nodes and the deepest one's depth (the root is 0).
struct bvh4_arrays {
  build_vector<bvh4_node> nodes;
  int depth = 0;
};

/// Surface area of a built node's float box (half of it; only compared).
inline double half_area(const bvh_node& n) {
  const double x = static_cast<double>(n.box[3]) - n.box[0];
  const double y = static_cast<double>(n.box[4]) - n.box[1];
  const double z = static_cast<double>(n.box[5]) - n.box[2];
  return x * y + y * z + z * x;
}

/// Collapses the binary nodes under `root` (an inner node) into wide nodes appended to out.
class bvh_collapser {
 public:
  explicit bvh_collapser(const build_vector<bvh_node>& nodes) : nodes_(nodes) {}

  /// Makes the wide node of binary inner node b at depth `depth`; returns its index.
  std::uint32_t collapse(std::uint32_t b, int depth) {
    out_.depth = std::max(out_.depth, depth);
    std::uint32_t kids[4] = {nodes_[b].first, nodes_[b].first + 1, 0, 0};
    int n = 2;
    while (n < 4) {
      int pick = -1;
      for (int k = 0; k < n; ++k)
        if (!nodes_[kids[k]].leaf &&
            (pick < 0 || half_area(nodes_[kids[k]]) > half_area(nodes_[kids[pick]])))
          pick = k;
      if (pick < 0) break;
      const std::uint32_t first = nodes_[kids[pick]].first;
      for (int k = n; k > pick + 1; --k) kids[k] = kids[k - 1];
      kids[pick] = first;
      kids[pick + 1] = first + 1;
      ++n;
    }
    const auto index = static_cast<std::uint32_t>(out_.nodes.size());
    out_.nodes.emplace_back();
    for (int k = 0; k < 4; ++k) {
      if (k >= n) {
        set_empty_slot(out_.nodes[index], k);
        continue;
      }
      const bvh_node& c = nodes_[kids[k]];
      std::uint32_t child = c.first, count = c.count;
      if (!c.leaf) child = collapse(kids[k], depth + 1);  // may reallocate out_.nodes
      bvh4_node& w = out_.nodes[index];
      set_slot_box(w, k, c);
      w.child[k] = child;
      w.count[k] = c.leaf ? count : 0;
    }
    return index;
  }

  bvh4_arrays take() { return std::move(out_); }

 private:
  const build_vector<bvh_node>& nodes_;
  bvh4_arrays out_;
};

/// The 4-wide tree of a built binary tree whose root (nodes[0]) is an inner node.
inline bvh4_arrays collapse_bvh(const build_vector<bvh_node>& nodes) {
  bvh_collapser c(nodes);
  c.collapse(0, 0);
  return c.take();
}

}  // namespace rayprobe::rsa::detail
