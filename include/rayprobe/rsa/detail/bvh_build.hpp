#pragma once
/// \file rsa/detail/bvh_build.hpp
/// The BVH build: top-down binned SAH over the centroids (Wald, "On fast construction of
/// SAH-based bounding volume hierarchies", 2007), SAH-terminated leaves, a flat node array in
/// depth-first order with siblings adjacent.
///
/// A node becomes a leaf when its cost ci·n is at most the best split's ct + ci·(A_L·n_L +
/// A_R·n_R)/A, unless it holds more than max_leaf objects; then it is split anyway (by the best
/// binned split, or at the median centroid when all centroids coincide along every axis or the
/// tree grew deeper than median_depth). Each level costs O(n), so the build is O(N log N) for the
/// usual balanced splits; the median fallback bounds the depth, and with it the traversal stack.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "../../scene/aabb.hpp"
#include "../../scene/prepared.hpp"
#include "../bvh_node.hpp"

namespace rayprobe::rsa::detail {

/// What the build is told.
struct bvh_build_options {
  double ct = 1;     ///< cost of a traversal step
  double ci = 1;     ///< cost of an intersection test
  int max_leaf = 8;  ///< most objects a leaf may hold
  int bins = 16;     ///< bins per axis
};

/// The built arrays: nodes (the root first) and the object ids the leaves refer to.
struct bvh_arrays {
  std::vector<bvh_node> nodes;
  std::vector<std::uint32_t> refs;
  int depth = 0;  ///< the deepest node's depth (the root is 0)
};

/// Depth from which every split is a median split; with at most 2^29 objects below it the tree
/// is then at most bvh_median_depth + 30 deep.
inline constexpr int bvh_median_depth = 64;
/// Traversal stack entries enough for any tree the build makes.
inline constexpr int bvh_stack_size = bvh_median_depth + 40;

/// Builds the BVH of every object of s.
inline bvh_arrays build_bvh(const scene::prepared_scene& s, const bvh_build_options& opt) {
  using scene::aabb;
  using scene::vec3;
  const std::size_t n = s.size();
  bvh_arrays out;
  out.refs.resize(n);
  for (std::size_t i = 0; i < n; ++i) out.refs[i] = static_cast<std::uint32_t>(i);
  std::vector<vec3> centroid(n);
  for (std::size_t i = 0; i < n; ++i)
    centroid[i] = s.bounds(static_cast<std::uint32_t>(i)).centroid();

  out.nodes.reserve(n == 0 ? 1 : 2 * n - 1);
  out.nodes.push_back(bvh_node{});
  if (n == 0) {  // one empty leaf with an empty box
    set_box(out.nodes[0], aabb{});
    out.nodes[0].leaf = 1;
    return out;
  }

  struct task {
    std::uint32_t node, begin, end;
    int depth;
  };
  std::vector<task> tasks{{0, 0, static_cast<std::uint32_t>(n), 0}};
  const int nb = std::max(2, opt.bins);
  struct bin {
    aabb box;
    std::uint32_t count = 0;
  };
  std::vector<bin> bins(nb);
  std::vector<double> right_area(nb);
  std::vector<std::uint32_t> right_count(nb);
  std::uint32_t* refs = out.refs.data();

  while (!tasks.empty()) {
    const task t = tasks.back();
    tasks.pop_back();
    out.depth = std::max(out.depth, t.depth);
    aabb box, cbox;
    for (std::uint32_t i = t.begin; i < t.end; ++i) {
      box.extend(s.bounds(refs[i]));
      cbox.extend(centroid[refs[i]]);
    }
    set_box(out.nodes[t.node], box);
    const std::uint32_t count = t.end - t.begin;

    // The best binned split over the three axes.
    int best_axis = -1, best_split = 0;
    double best_cost = 0;
    const double area = box.surface_area();
    if (count > 1 && t.depth < bvh_median_depth) {
      for (int axis = 0; axis < 3; ++axis) {
        const double lo = cbox.lo[axis], extent = cbox.hi[axis] - cbox.lo[axis];
        if (!(extent > 0)) continue;
        const double scale = nb * (1 - 1e-6) / extent;
        for (bin& b : bins) b = bin{};
        for (std::uint32_t i = t.begin; i < t.end; ++i) {
          const int k = std::min(nb - 1, static_cast<int>((centroid[refs[i]][axis] - lo) * scale));
          bins[k].box.extend(s.bounds(refs[i]));
          ++bins[k].count;
        }
        aabb acc;
        std::uint32_t cnt = 0;
        for (int k = nb - 1; k > 0; --k) {  // right side of split k: bins k .. nb-1
          acc.extend(bins[k].box);
          cnt += bins[k].count;
          right_area[k] = acc.surface_area();
          right_count[k] = cnt;
        }
        acc = aabb{};
        cnt = 0;
        for (int k = 1; k < nb; ++k) {  // split k: bins 0 .. k-1 left
          acc.extend(bins[k - 1].box);
          cnt += bins[k - 1].count;
          if (cnt == 0 || right_count[k] == 0) continue;
          const double cost =
              area > 0
                  ? opt.ct +
                        opt.ci * (acc.surface_area() * cnt + right_area[k] * right_count[k]) / area
                  : opt.ct + opt.ci * count;
          if (best_axis < 0 || cost < best_cost) {
            best_axis = axis;
            best_split = k;
            best_cost = cost;
          }
        }
      }
    }

    const bool forced = count > static_cast<std::uint32_t>(opt.max_leaf);
    const bool split = count > 1 && (forced || (best_axis >= 0 && best_cost < opt.ci * count));
    bvh_node& node = out.nodes[t.node];
    if (!split) {
      node.leaf = 1;
      node.first = t.begin;
      node.count = static_cast<std::uint16_t>(count);
      continue;
    }

    std::uint32_t mid;
    int axis;
    if (best_axis >= 0) {
      axis = best_axis;
      const double lo = cbox.lo[axis];
      const double scale = nb * (1 - 1e-6) / (cbox.hi[axis] - lo);
      mid = static_cast<std::uint32_t>(
          std::partition(refs + t.begin, refs + t.end,
                         [&](std::uint32_t id) {
                           return std::min(nb - 1, static_cast<int>((centroid[id][axis] - lo) *
                                                                    scale)) < best_split;
                         }) -
          refs);
    } else {
      // Median centroid along the longest centroid axis (any order when they all coincide).
      axis = cbox.longest_axis();
      mid = t.begin + count / 2;
      std::nth_element(refs + t.begin, refs + mid, refs + t.end,
                       [&](std::uint32_t a, std::uint32_t b) {
                         return centroid[a][axis] < centroid[b][axis] ||
                                (centroid[a][axis] == centroid[b][axis] && a < b);
                       });
    }
    const auto child = static_cast<std::uint32_t>(out.nodes.size());
    node.leaf = 0;
    node.count = 0;
    node.first = child;
    node.axis = static_cast<std::uint8_t>(axis);
    out.nodes.push_back(bvh_node{});
    out.nodes.push_back(bvh_node{});
    // Left on top: the array is in depth-first order, left subtree first.
    tasks.push_back({child + 1, mid, t.end, t.depth + 1});
    tasks.push_back({child, t.begin, mid, t.depth + 1});
  }
  return out;
}

}  // namespace rayprobe::rsa::detail
