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
#include "build_memory.hpp"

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
  build_vector<bvh_node> nodes;
  build_vector<std::uint32_t> refs;
  int depth = 0;  ///< the deepest node's depth (the root is 0)
};

/// Depth from which every split is a median split; with at most 2^29 objects below it the tree
/// is then at most bvh_median_depth + 30 deep.
inline constexpr int bvh_median_depth = 64;
/// Traversal stack entries enough for any tree the build makes.
inline constexpr int bvh_stack_size = bvh_median_depth + 40;

/// The binned SAH build of one BVH: tasks of object ranges, each made a leaf or split in two.
class bvh_builder {
 public:
  bvh_builder(const scene::prepared_scene& s, const bvh_build_options& opt)
      : s_(s),
        opt_(opt),
        nb_(std::max(2, opt.bins)),
        bins_(nb_),
        right_area_(nb_),
        right_count_(nb_) {}

  bvh_arrays build() {
    const std::size_t n = s_.size();
    out_.refs.resize(n);
    for (std::size_t i = 0; i < n; ++i) out_.refs[i] = static_cast<std::uint32_t>(i);
    centroid_.resize(n);
    for (std::size_t i = 0; i < n; ++i)
      centroid_[i] = s_.bounds(static_cast<std::uint32_t>(i)).centroid();
    out_.nodes.reserve(n == 0 ? 1 : 2 * n - 1);
    out_.nodes.push_back(bvh_node{});
    if (n == 0) {  // one empty leaf with an empty box
      set_box(out_.nodes[0], scene::aabb{});
      out_.nodes[0].leaf = 1;
      return std::move(out_);
    }
    std::vector<task> tasks{{0, 0, static_cast<std::uint32_t>(n), 0}};
    while (!tasks.empty()) {
      const task t = tasks.back();
      tasks.pop_back();
      run(t, tasks);
    }
    return std::move(out_);
  }

 private:
  struct task {
    std::uint32_t node, begin, end;
    int depth;
  };
  struct bin {
    scene::aabb box;
    std::uint32_t count = 0;
  };
  /// The best binned split found: axis -1 when there is none.
  struct choice {
    int axis = -1, split = 0;
    double cost = 0;
  };

  /// Makes task t's node a leaf, or splits it and pushes its children's tasks.
  void run(const task& t, std::vector<task>& tasks) {
    out_.depth = std::max(out_.depth, t.depth);
    scene::aabb box, cbox;
    std::uint32_t* refs = out_.refs.data();
    for (std::uint32_t i = t.begin; i < t.end; ++i) {
      box.extend(s_.bounds(refs[i]));
      cbox.extend(centroid_[refs[i]]);
    }
    set_box(out_.nodes[t.node], box);
    const std::uint32_t count = t.end - t.begin;
    choice best;
    if (count > 1 && t.depth < bvh_median_depth)
      for (int axis = 0; axis < 3; ++axis) best_on_axis(t, box, cbox, axis, best);
    const bool forced = count > static_cast<std::uint32_t>(opt_.max_leaf);
    const bool split = count > 1 && (forced || (best.axis >= 0 && best.cost < opt_.ci * count));
    bvh_node& node = out_.nodes[t.node];
    if (!split) {
      node.leaf = 1;
      node.first = t.begin;
      node.count = static_cast<std::uint16_t>(count);
      return;
    }
    int axis = best.axis;
    const std::uint32_t mid = best.axis >= 0 ? partition(t, cbox, best) : median(t, cbox, axis);
    const auto child = static_cast<std::uint32_t>(out_.nodes.size());
    node.leaf = 0;
    node.count = 0;
    node.first = child;
    node.axis = static_cast<std::uint8_t>(axis);
    out_.nodes.push_back(bvh_node{});
    out_.nodes.push_back(bvh_node{});
    // Left on top: the array is in depth-first order, left subtree first.
    tasks.push_back({child + 1, mid, t.end, t.depth + 1});
    tasks.push_back({child, t.begin, mid, t.depth + 1});
  }

  /// The bin of a centroid coordinate c along an axis starting at lo.
  int bin_of(double c, double lo, double scale) const {
    return std::min(nb_ - 1, static_cast<int>((c - lo) * scale));
  }

  /// Updates `best` with the cheapest binned split of task t along `axis` (SAH cost
  /// ct + ci·(A_l·N_l + A_r·N_r)/A).
  void best_on_axis(const task& t, const scene::aabb& box, const scene::aabb& cbox, int axis,
                    choice& best) {
    const double lo = cbox.lo[axis], extent = cbox.hi[axis] - cbox.lo[axis];
    if (!(extent > 0)) return;
    const double scale = nb_ * (1 - 1e-6) / extent;
    const std::uint32_t* refs = out_.refs.data();
    for (bin& b : bins_) b = bin{};
    for (std::uint32_t i = t.begin; i < t.end; ++i) {
      const int k = bin_of(centroid_[refs[i]][axis], lo, scale);
      bins_[k].box.extend(s_.bounds(refs[i]));
      ++bins_[k].count;
    }
    scene::aabb acc;
    std::uint32_t cnt = 0;
    for (int k = nb_ - 1; k > 0; --k) {  // right side of split k: bins k .. nb-1
      acc.extend(bins_[k].box);
      cnt += bins_[k].count;
      right_area_[k] = acc.surface_area();
      right_count_[k] = cnt;
    }
    acc = scene::aabb{};
    cnt = 0;
    const double area = box.surface_area();
    const std::uint32_t count = t.end - t.begin;
    for (int k = 1; k < nb_; ++k) {  // split k: bins 0 .. k-1 left
      acc.extend(bins_[k - 1].box);
      cnt += bins_[k - 1].count;
      if (cnt == 0 || right_count_[k] == 0) continue;
      const double cost =
          area > 0
              ? opt_.ct +
                    opt_.ci * (acc.surface_area() * cnt + right_area_[k] * right_count_[k]) / area
              : opt_.ct + opt_.ci * count;
      if (best.axis < 0 || cost < best.cost) best = {axis, k, cost};
    }
  }

  /// Partitions task t's objects by the chosen bin split; returns the first right object.
  std::uint32_t partition(const task& t, const scene::aabb& cbox, const choice& c) {
    const double lo = cbox.lo[c.axis];
    const double scale = nb_ * (1 - 1e-6) / (cbox.hi[c.axis] - lo);
    std::uint32_t* refs = out_.refs.data();
    return static_cast<std::uint32_t>(
        std::partition(
            refs + t.begin, refs + t.end,
            [&](std::uint32_t id) { return bin_of(centroid_[id][c.axis], lo, scale) < c.split; }) -
        refs);
  }

  /// Splits task t at the median centroid along the longest centroid axis (any order when they
  /// all coincide); sets `axis`.
  std::uint32_t median(const task& t, const scene::aabb& cbox, int& axis) {
    axis = cbox.longest_axis();
    const int a = axis;
    const std::uint32_t mid = t.begin + (t.end - t.begin) / 2;
    std::uint32_t* refs = out_.refs.data();
    std::nth_element(
        refs + t.begin, refs + mid, refs + t.end, [&](std::uint32_t x, std::uint32_t y) {
          return centroid_[x][a] < centroid_[y][a] || (centroid_[x][a] == centroid_[y][a] && x < y);
        });
    return mid;
  }

  const scene::prepared_scene& s_;
  const bvh_build_options& opt_;
  const int nb_;
  bvh_arrays out_;
  build_vector<scene::vec3> centroid_;
  std::vector<bin> bins_;
  std::vector<double> right_area_;
  std::vector<std::uint32_t> right_count_;
};

/// Builds the BVH of every object of s.
inline bvh_arrays build_bvh(const scene::prepared_scene& s, const bvh_build_options& opt) {
  return bvh_builder(s, opt).build();
}

}  // namespace rayprobe::rsa::detail
