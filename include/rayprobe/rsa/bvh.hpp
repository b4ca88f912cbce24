#pragma once
/// \file rsa/bvh.hpp
/// The BVH RSA: a bounding volume hierarchy built by binned SAH with SAH-terminated leaves,
/// traversed with a stack in front-to-back order; by default collapsed into a 4-wide tree whose
/// four child boxes are tested at once in float (rsa/bvh_wide_node.hpp), or kept binary.
///
/// Settings: width (children per inner node: 4, the default, or 2 for the binary tree with its
/// double slab tests), ct (traversal cost of the SAH build, default 0.5 for width 4 and 1 for
/// width 2: a 4-wide step is cheaper per box), ci (intersection cost, default 1), leaf (most
/// objects in a leaf, default 8), bins (SAH bins per axis, default 16), e.g.
/// `bvh:width=2,ct=1,ci=1,leaf=8,bins=16` (the binary BVH as it was before the 4-wide one). The
/// 4-wide tree is the binary one built with the same settings, each node taking an inner binary
/// node's children and, for up to four, grandchildren (detail/bvh_collapse.hpp): the same leaves.
///
/// Counting (docs/method.md §2): the root's box is tested before the traversal starts (a ray that
/// misses it takes no step); then every node entered — descended into, or popped from the stack
/// and not culled — is one step: c.inner() for an inner node (whose two or four child-box tests
/// belong to that step), c.leaf(count) for a leaf. A stack entry whose box entry distance lies
/// beyond the current closest hit is dropped unread, so it is no step. In a 4-wide node a
/// closest-hit query enters the children met nearest first (by entry distance, equal ones in slot
/// order) and pushes the others so that they pop in that order; an any-hit query, which any
/// occluder ends, enters them in slot order, unsorted.

#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "../probe/census.hpp"
#include "../probe/error.hpp"
#include "../scene/prepared.hpp"
#include "bvh_node.hpp"
#include "bvh_wide_node.hpp"
#include "detail/bvh_build.hpp"
#include "detail/bvh_collapse.hpp"
#include "leaf_tests.hpp"
#include "settings.hpp"
#include "shooter.hpp"

namespace rayprobe::rsa {

/// Bounding volume hierarchy over a prepared scene.
class bvh {
 public:
  /// Builds over the prepared scene (kept alive by the RSA) with the settings width, ct, ci, leaf,
  /// bins.
  explicit bvh(std::shared_ptr<const scene::prepared_scene> s, const settings& set = {});

  /// Nearest hit in [r.tmin, r.tmax]; of equal distances the lower id.
  template <class Counts>
  closest_hit closest(const ray& r, Counts& c) const;
  /// Any object met in [r.tmin, r.tmax] (the first found), or no_object.
  template <class Counts>
  std::uint32_t occluded(const ray& r, Counts& c) const;

  /// NG inner nodes, NE leaves (NE = NG + 1 for width 2), NEE 0 (1 for an empty scene), NER = N.
  rayprobe::census census() const;
  /// E.g. "bvh:width=4,ct=0.5,ci=1,leaf=8,bins=16".
  std::string name() const { return name_; }
  /// The prepared scene.
  const scene::prepared_scene& scene() const { return *scene_; }
  /// Children per inner node: 2 or 4.
  int width() const { return width_; }
  /// Depth of the deepest inner node of the tree traversed (the root is 0).
  int depth() const { return depth_; }
  /// Width 2: the root as child 0 of a pair whose child 1 is an empty box (for tests and tools).
  const rsa::bvh_pair& root() const { return root_; }
  /// Width 2: the inner nodes, each with its two children (for tests and tools); empty for 4.
  const detail::build_vector<rsa::bvh_pair>& pairs() const { return pairs_; }
  /// Width 4: the root as slot 0 of a node whose other slots are empty (for tests and tools).
  const rsa::bvh4_node& root4() const { return root4_; }
  /// Width 4: the inner nodes (for tests and tools); empty for width 2.
  const detail::build_vector<rsa::bvh4_node>& nodes4() const { return nodes4_; }
  /// The object ids the leaves refer to.
  const detail::build_vector<std::uint32_t>& refs() const { return refs_; }

 private:
  /// Rays no object test can hit (a non-finite component, or an empty interval).
  static bool unusable(const ray& r) {
    const double s = r.origin.x + r.origin.y + r.origin.z + r.dir.x + r.dir.y + r.dir.z;
    return !(s - s == 0) || !(r.tmin <= r.tmax);
  }
  /// A stack entry: a child (as in bvh_pair and bvh4_node) and its box's entry distance.
  struct item {
    std::uint32_t child, count;
    double entry;
  };
  template <class Counts>
  closest_hit closest2(const ray& r, Counts& c) const;
  template <class Counts>
  std::uint32_t occluded2(const ray& r, Counts& c) const;
  template <class Boxes, class Counts>
  closest_hit closest4(const ray& r, const wide_ray& wr, Counts& c) const;
  template <class Boxes, class Counts>
  std::uint32_t occluded4(const ray& r, const wide_ray& wr, Counts& c) const;
  /// Enters the children of a 4-wide node met (mask m) for an any-hit query: the first in slot
  /// order becomes (cur, count), the others are pushed. False when none is met.
  static bool enter4_any(const bvh4_node& n, unsigned m, item* stack, int& sp, std::uint32_t& cur,
                         std::uint32_t& count);
  /// Enters the children of a 4-wide node met (mask m, entry distances e): the nearest becomes
  /// (cur, count), the others are pushed farthest first. False when none is met.
  template <class Entry>
  static bool enter4(const bvh4_node& n, unsigned m, const Entry* e, item* stack, int& sp,
                     std::uint32_t& cur, std::uint32_t& count);
  /// Pops the nearest stacked node whose entry is not beyond tmax (the closest hit so far) into
  /// (cur, count), dropping the others unread; false when the stack runs out.
  static bool pop_within(const item* stack, int& sp, double tmax, std::uint32_t& cur,
                         std::uint32_t& count) {
    for (;;) {
      if (sp == 0) return false;
      --sp;
      if (stack[sp].entry <= tmax) break;
    }
    cur = stack[sp].child;
    count = stack[sp].count;
    return true;
  }
  /// Pops the top of the stack into (cur, count); false when it is empty.
  static bool pop(const item* stack, int& sp, std::uint32_t& cur, std::uint32_t& count) {
    if (sp == 0) return false;
    --sp;
    cur = stack[sp].child;
    count = stack[sp].count;
    return true;
  }
  void link_pairs(const detail::build_vector<rsa::bvh_node>& nodes);

  std::shared_ptr<const scene::prepared_scene> keep_;
  const scene::prepared_scene* scene_;
  int width_ = 4;
  rsa::bvh_pair root_;
  detail::build_vector<rsa::bvh_pair> pairs_;  ///< in the builds' allocator, as nodes4_, refs_
  rsa::bvh4_node root4_;
  detail::build_vector<rsa::bvh4_node> nodes4_;
  bool boxes_fit_ = false;  // every box coordinate within ±wide_float_limit
  detail::build_vector<std::uint32_t> refs_;
  int depth_ = 0;
  std::string name_;
};

/// The float slab test with its interval (bvh_wide_node.hpp), for bvh::closest4 and occluded4.
struct bvh_float_boxes {
  using entry_type = float;
  const wide_ray& r;
  float t0, t1;
  bvh_float_boxes(const wide_ray& w, double tmin, double tmax)
      : r(w), t0(wide_lower(tmin)), t1(wide_upper(tmax)) {}
  unsigned test(const bvh4_node& n, float e[4]) const { return hit4_float(n, r, t0, t1, e); }
  void set_far(double t) { t1 = wide_upper(t); }
};
/// The double slab test with its interval, for the rays the float test does not take.
struct bvh_exact_boxes {
  using entry_type = double;
  const wide_ray& r;
  double t0, t1;
  bvh_exact_boxes(const wide_ray& w, double tmin, double tmax) : r(w), t0(tmin), t1(tmax) {}
  unsigned test(const bvh4_node& n, double e[4]) const { return hit4_exact(n, r, t0, t1, e); }
  void set_far(double t) { t1 = t; }
};

inline bvh::bvh(std::shared_ptr<const scene::prepared_scene> s, const settings& set)
    : keep_(std::move(s)), scene_(keep_.get()) {
  if (!scene_) RAYPROBE_THROW(usage_error("rayprobe.rsa", "bvh: no prepared scene given"));
  detail::bvh_build_options o;
  width_ = set.get_int("width", 4, 2, 4);
  if (width_ == 3) set.fail("width must be 2 or 4, got 3");
  o.ct = set.get_double("ct", width_ == 4 ? 0.5 : 1.0, 0.0, 1e30);
  o.ci = set.get_double("ci", 1.0, 0.0, 1e30);
  o.max_leaf = set.get_int("leaf", 8, 1, 65535);
  o.bins = set.get_int("bins", 16, 2, 1024);
  if (!(o.ci > 0)) set.fail("ci must be > 0, got " + rayprobe::number::shortest(o.ci));
  set.check_unused();
  name_ = set.canonical("bvh");
  detail::bvh_arrays a = detail::build_bvh(*scene_, o);
  refs_ = std::move(a.refs);
  depth_ = a.depth;
  const scene::aabb& sb = scene_->scene_bounds();
  boxes_fit_ = true;
  for (int i = 0; i < 3; ++i)
    boxes_fit_ = boxes_fit_ && std::abs(sb.lo[i]) <= wide_float_limit &&
                 std::abs(sb.hi[i]) <= wide_float_limit;
  rsa::set_empty_child(root_, 0);
  rsa::set_empty_child(root_, 1);
  for (int k = 0; k < 4; ++k) rsa::set_empty_slot(root4_, k);
  if (refs_.empty()) return;  // an empty scene: nothing is ever entered
  if (width_ == 2) {
    link_pairs(a.nodes);
    return;
  }
  rsa::set_slot_box(root4_, 0, a.nodes[0]);
  if (a.nodes[0].leaf) {
    root4_.child[0] = a.nodes[0].first;
    root4_.count[0] = a.nodes[0].count;
    depth_ = 0;
    return;
  }
  detail::bvh4_arrays w = detail::collapse_bvh(a.nodes);
  nodes4_ = std::move(w.nodes);
  depth_ = w.depth;
  root4_.child[0] = 0;
  root4_.count[0] = 0;
}

inline void bvh::link_pairs(const detail::build_vector<rsa::bvh_node>& nodes) {
  // Inner nodes keep their depth-first order; each becomes a pair holding its children.
  detail::build_vector<std::uint32_t> index(nodes.size(), 0);
  std::uint32_t inner = 0;
  for (std::size_t i = 0; i < nodes.size(); ++i)
    if (!nodes[i].leaf) index[i] = inner++;
  pairs_.resize(inner);
  auto link = [&](rsa::bvh_pair& p, int k, std::uint32_t c) {
    rsa::set_child_box(p, k, nodes[c]);
    p.child[k] = nodes[c].leaf ? nodes[c].first : index[c];
    p.count[k] = nodes[c].leaf ? nodes[c].count : 0;
  };
  for (std::size_t i = 0; i < nodes.size(); ++i)
    if (!nodes[i].leaf) {
      link(pairs_[index[i]], 0, nodes[i].first);
      link(pairs_[index[i]], 1, nodes[i].first + 1);
    }
  link(root_, 0, 0);
}

template <class Counts>
closest_hit bvh::closest(const ray& r, Counts& c) const {
  if (unusable(r)) return closest_hit{};
  if (width_ == 2) return closest2(r, c);
  const wide_ray wr(r, boxes_fit_);
  return wr.use_float ? closest4<bvh_float_boxes>(r, wr, c) : closest4<bvh_exact_boxes>(r, wr, c);
}

template <class Counts>
std::uint32_t bvh::occluded(const ray& r, Counts& c) const {
  if (unusable(r)) return no_object;
  if (width_ == 2) return occluded2(r, c);
  const wide_ray wr(r, boxes_fit_);
  return wr.use_float ? occluded4<bvh_float_boxes>(r, wr, c) : occluded4<bvh_exact_boxes>(r, wr, c);
}

template <class Counts>
closest_hit bvh::closest2(const ray& r, Counts& c) const {
  closest_hit best;
  const rsa::box_ray br(r);
  const rsa::bvh_pair* pairs = pairs_.data();
  double entry[2];
  if (!(rsa::hit_pair(root_, br, r.tmin, r.tmax, entry) & 1u)) return best;
  const scene::prepared_scene::ray_setup rs = scene_->setup(r);

  ray q = r;  // q.tmax shrinks to the closest hit so far
  item stack[detail::bvh_stack_size];
  int sp = 0;
  std::uint32_t cur = root_.child[0], count = root_.count[0];
  for (;;) {
    if (count != 0) {
      closest_in_leaf(*scene_, refs_.data() + cur, count, q, rs, best, c);
    } else {
      c.inner();
      const rsa::bvh_pair& p = pairs[cur];
      const unsigned m = rsa::hit_pair(p, br, q.tmin, q.tmax, entry);
      if (m == 3u) {
        const int k = entry[1] < entry[0];  // the nearer child first
        stack[sp++] = {p.child[1 - k], p.count[1 - k], entry[1 - k]};
        cur = p.child[k];
        count = p.count[k];
        continue;
      }
      if (m != 0) {
        const int k = static_cast<int>(m >> 1);
        cur = p.child[k];
        count = p.count[k];
        continue;
      }
    }
    if (!pop_within(stack, sp, q.tmax, cur, count)) return best;
  }
}

template <class Counts>
std::uint32_t bvh::occluded2(const ray& r, Counts& c) const {
  const rsa::box_ray br(r);
  const rsa::bvh_pair* pairs = pairs_.data();
  double entry[2];
  if (!(rsa::hit_pair(root_, br, r.tmin, r.tmax, entry) & 1u)) return no_object;
  const scene::prepared_scene::ray_setup rs = scene_->setup(r);
  item stack[detail::bvh_stack_size];
  int sp = 0;
  std::uint32_t cur = root_.child[0], count = root_.count[0];
  for (;;) {
    if (count != 0) {
      const std::uint32_t id = any_in_leaf(*scene_, refs_.data() + cur, count, r, rs, c);
      if (id != no_object) return id;
    } else {
      c.inner();
      const rsa::bvh_pair& p = pairs[cur];
      const unsigned m = rsa::hit_pair(p, br, r.tmin, r.tmax, entry);
      if (m == 3u) {
        const int k = entry[1] < entry[0];
        stack[sp++] = {p.child[1 - k], p.count[1 - k], 0.0};
        cur = p.child[k];
        count = p.count[k];
        continue;
      }
      if (m != 0) {
        const int k = static_cast<int>(m >> 1);
        cur = p.child[k];
        count = p.count[k];
        continue;
      }
    }
    if (!pop(stack, sp, cur, count)) return no_object;
  }
}

template <class Entry>
RAYPROBE_ALWAYS_INLINE bool bvh::enter4(const bvh4_node& n, unsigned m, const Entry* e, item* stack,
                                        int& sp, std::uint32_t& cur, std::uint32_t& count) {
  if (m == 0) return false;
  const int a = lowest_slot(m);
  m &= m - 1;
  if (m == 0) {  // one child met
    cur = n.child[a];
    count = n.count[a];
    return true;
  }
  const int b = lowest_slot(m);
  m &= m - 1;
  if (m == 0) {  // two: the nearer entered, the other pushed (a before b on equal entries)
    const int nearer = e[b] < e[a] ? b : a, farther = a + b - nearer;
    stack[sp++] = {n.child[farther], n.count[farther], double(e[farther])};
    cur = n.child[nearer];
    count = n.count[nearer];
    return true;
  }
  // Three or four: insertion sort by entry distance, equal ones in slot order.
  int s[4] = {a, b, lowest_slot(m), 0}, h = 3;
  m &= m - 1;
  if (m != 0) s[h++] = lowest_slot(m);
  for (int i = 1; i < h; ++i)
    for (int j = i; j > 0 && e[s[j]] < e[s[j - 1]]; --j) std::swap(s[j], s[j - 1]);
  for (int i = h - 1; i > 0; --i) stack[sp++] = {n.child[s[i]], n.count[s[i]], double(e[s[i]])};
  cur = n.child[s[0]];
  count = n.count[s[0]];
  return true;
}

RAYPROBE_ALWAYS_INLINE bool bvh::enter4_any(const bvh4_node& n, unsigned m, item* stack, int& sp,
                                            std::uint32_t& cur, std::uint32_t& count) {
  if (m == 0) return false;
  const int a = lowest_slot(m);
  cur = n.child[a];
  count = n.count[a];
  for (m &= m - 1; m != 0; m &= m - 1) {
    const int k = lowest_slot(m);
    stack[sp++] = {n.child[k], n.count[k], 0.0};
  }
  return true;
}

template <class Boxes, class Counts>
closest_hit bvh::closest4(const ray& r, const wide_ray& wr, Counts& c) const {
  closest_hit best;
  Boxes boxes(wr, r.tmin, r.tmax);
  typename Boxes::entry_type entry[4];
  if (!(boxes.test(root4_, entry) & 1u)) return best;
  const scene::prepared_scene::ray_setup rs = scene_->setup(r);
  const rsa::bvh4_node* nodes = nodes4_.data();
  ray q = r;  // q.tmax shrinks to the closest hit so far
  item stack[detail::bvh4_stack_size];
  int sp = 0;
  std::uint32_t cur = root4_.child[0], count = root4_.count[0];
  for (;;) {
    if (count != 0) {
      if (closest_in_leaf(*scene_, refs_.data() + cur, count, q, rs, best, c))
        boxes.set_far(q.tmax);
    } else {
      c.inner();
      const rsa::bvh4_node& n = nodes[cur];
      if (enter4(n, boxes.test(n, entry), entry, stack, sp, cur, count)) continue;
    }
    if (!pop_within(stack, sp, q.tmax, cur, count)) return best;
  }
}

template <class Boxes, class Counts>
std::uint32_t bvh::occluded4(const ray& r, const wide_ray& wr, Counts& c) const {
  Boxes boxes(wr, r.tmin, r.tmax);
  typename Boxes::entry_type entry[4];
  if (!(boxes.test(root4_, entry) & 1u)) return no_object;
  const scene::prepared_scene::ray_setup rs = scene_->setup(r);
  const rsa::bvh4_node* nodes = nodes4_.data();
  item stack[detail::bvh4_stack_size];
  int sp = 0;
  std::uint32_t cur = root4_.child[0], count = root4_.count[0];
  for (;;) {
    if (count != 0) {
      const std::uint32_t id = any_in_leaf(*scene_, refs_.data() + cur, count, r, rs, c);
      if (id != no_object) return id;
    } else {
      c.inner();
      const rsa::bvh4_node& n = nodes[cur];
      if (enter4_any(n, boxes.test(n, entry), stack, sp, cur, count)) continue;
    }
    if (!pop(stack, sp, cur, count)) return no_object;
  }
}

inline rayprobe::census bvh::census() const {
  return width_ == 2 ? rsa::slot_census<2>(root_, pairs_, refs_.empty())
                     : rsa::slot_census<4>(root4_, nodes4_, refs_.empty());
}

}  // namespace rayprobe::rsa
