#pragma once
/// \file rsa/bvh.hpp
/// The BVH RSA: a binary bounding volume hierarchy built by binned SAH with SAH-terminated
/// leaves, traversed with a stack in front-to-back order.
///
/// Settings: ct (traversal cost, default 1), ci (intersection cost, default 1), leaf (most objects
/// in a leaf, default 8), bins (SAH bins per axis, default 16), e.g. `bvh:ct=1,ci=1,leaf=8`.
///
/// Counting (docs/method.md §2): the root's box is tested before the traversal starts (a ray that
/// misses it takes no step); then every node entered — descended into, or popped from the stack
/// and not culled — is one step: c.inner() for an inner node (whose two child-box tests belong to
/// that step), c.leaf(count) for a leaf. A stack entry whose box entry distance lies beyond the
/// current closest hit is dropped unread, so it is no step.

#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "../probe/census.hpp"
#include "../probe/error.hpp"
#include "../scene/prepared.hpp"
#include "bvh_node.hpp"
#include "detail/bvh_build.hpp"
#include "settings.hpp"
#include "shooter.hpp"

namespace rayprobe::rsa {

/// Bounding volume hierarchy over a prepared scene.
class bvh {
 public:
  /// Builds over the prepared scene (kept alive by the RSA) with the settings ct, ci, leaf, bins.
  explicit bvh(std::shared_ptr<const scene::prepared_scene> s, const settings& set = {});

  /// Nearest hit in [r.tmin, r.tmax]; of equal distances the lower id.
  template <class Counts>
  closest_hit closest(const ray& r, Counts& c) const;
  /// Any object met in [r.tmin, r.tmax] (the first found), or no_object.
  template <class Counts>
  std::uint32_t occluded(const ray& r, Counts& c) const;

  /// NG inner nodes, NE leaves (NE = NG + 1), NEE 0 (1 for an empty scene), NER = N.
  rayprobe::census census() const;
  /// E.g. "bvh:ct=1,ci=1,leaf=8,bins=16".
  std::string name() const { return name_; }
  /// The prepared scene.
  const scene::prepared_scene& scene() const { return *scene_; }
  /// Depth of the deepest node (the root is 0).
  int depth() const { return depth_; }
  /// The root as child 0 of a pair whose child 1 is an empty box (for tests and tools).
  const rsa::bvh_pair& root() const { return root_; }
  /// The inner nodes, each with its two children (for tests and tools).
  const std::vector<rsa::bvh_pair>& pairs() const { return pairs_; }
  /// The object ids the leaves refer to.
  const std::vector<std::uint32_t>& refs() const { return refs_; }

 private:
  /// Rays no object test can hit (a non-finite component, or an empty interval).
  static bool unusable(const ray& r) {
    const double s = r.origin.x + r.origin.y + r.origin.z + r.dir.x + r.dir.y + r.dir.z;
    return !(s - s == 0) || !(r.tmin <= r.tmax);
  }

  std::shared_ptr<const scene::prepared_scene> keep_;
  const scene::prepared_scene* scene_;
  rsa::bvh_pair root_;
  std::vector<rsa::bvh_pair> pairs_;
  std::vector<std::uint32_t> refs_;
  int depth_ = 0;
  std::string name_;
};

inline bvh::bvh(std::shared_ptr<const scene::prepared_scene> s, const settings& set)
    : keep_(std::move(s)), scene_(keep_.get()) {
  if (!scene_) RAYPROBE_THROW(usage_error("rayprobe.rsa", "bvh: no prepared scene given"));
  detail::bvh_build_options o;
  o.ct = set.get_double("ct", 1.0, 0.0, 1e30);
  o.ci = set.get_double("ci", 1.0, 0.0, 1e30);
  o.max_leaf = set.get_int("leaf", 8, 1, 65535);
  o.bins = set.get_int("bins", 16, 2, 1024);
  if (!(o.ci > 0)) set.fail("ci must be > 0, got " + rayprobe::number::shortest(o.ci));
  set.check_unused();
  name_ = set.canonical("bvh");
  detail::bvh_arrays a = detail::build_bvh(*scene_, o);
  refs_ = std::move(a.refs);
  depth_ = a.depth;

  // Inner nodes keep their depth-first order; each becomes a pair holding its children.
  const std::vector<rsa::bvh_node>& nodes = a.nodes;
  std::vector<std::uint32_t> index(nodes.size(), 0);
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
  rsa::set_empty_child(root_, 1);
  if (refs_.empty())
    rsa::set_empty_child(root_, 0);  // an empty scene: nothing is ever entered
  else
    link(root_, 0, 0);
}

template <class Counts>
closest_hit bvh::closest(const ray& r, Counts& c) const {
  closest_hit best;
  if (unusable(r)) return best;
  const rsa::box_ray br(r);
  const rsa::bvh_pair* pairs = pairs_.data();
  const std::uint32_t* refs = refs_.data();
  double entry[2];
  if (!(rsa::hit_pair(root_, br, r.tmin, r.tmax, entry) & 1u)) return best;

  ray q = r;  // q.tmax shrinks to the closest hit so far
  struct item {
    std::uint32_t child, count;
    double entry;
  };
  item stack[detail::bvh_stack_size];
  int sp = 0;
  std::uint32_t cur = root_.child[0], count = root_.count[0];
  for (;;) {
    if (count != 0) {
      c.leaf(count);
      for (std::uint32_t i = cur, e = cur + count; i < e; ++i) {
        const std::uint32_t id = refs[i];
        scene::hit h;
        const bool ok = scene_->intersect(id, q, h);
        c.test(ok);
        if (ok && (!best.found() || h.t < best.hit.t || (h.t == best.hit.t && id < best.id))) {
          best.id = id;
          best.hit = h;
          q.tmax = h.t;
        }
      }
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
    // Next: the nearest stacked node not beyond the closest hit.
    for (;;) {
      if (sp == 0) return best;
      --sp;
      if (stack[sp].entry <= q.tmax) break;
    }
    cur = stack[sp].child;
    count = stack[sp].count;
  }
}

template <class Counts>
std::uint32_t bvh::occluded(const ray& r, Counts& c) const {
  if (unusable(r)) return no_object;
  const rsa::box_ray br(r);
  const rsa::bvh_pair* pairs = pairs_.data();
  const std::uint32_t* refs = refs_.data();
  double entry[2];
  if (!(rsa::hit_pair(root_, br, r.tmin, r.tmax, entry) & 1u)) return no_object;
  struct item {
    std::uint32_t child, count;
  };
  item stack[detail::bvh_stack_size];
  int sp = 0;
  std::uint32_t cur = root_.child[0], count = root_.count[0];
  for (;;) {
    if (count != 0) {
      c.leaf(count);
      for (std::uint32_t i = cur, e = cur + count; i < e; ++i) {
        const bool ok = scene_->occludes(refs[i], r);
        c.test(ok);
        if (ok) return refs[i];
      }
    } else {
      c.inner();
      const rsa::bvh_pair& p = pairs[cur];
      const unsigned m = rsa::hit_pair(p, br, r.tmin, r.tmax, entry);
      if (m == 3u) {
        const int k = entry[1] < entry[0];
        stack[sp++] = {p.child[1 - k], p.count[1 - k]};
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
    if (sp == 0) return no_object;
    --sp;
    cur = stack[sp].child;
    count = stack[sp].count;
  }
}

inline rayprobe::census bvh::census() const {
  rayprobe::census c;
  if (refs_.empty()) {
    c.add_elementary(0);
    return c;
  }
  c.add_generic(pairs_.size());
  if (root_.count[0] != 0) c.add_elementary(root_.count[0]);
  for (const rsa::bvh_pair& p : pairs_)
    for (int k = 0; k < 2; ++k)
      if (p.count[k] != 0) c.add_elementary(p.count[k]);
  return c;
}

}  // namespace rayprobe::rsa
