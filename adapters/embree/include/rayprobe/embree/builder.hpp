#pragma once
/// \file embree/builder.hpp
/// Mode 3, Embree's builder with our traversal: rtcBuildBVH (SAH; at quality high with spatial
/// splits, which may put an object in several leaves) makes a binary BVH through our create-node,
/// set-children, set-bounds, create-leaf and split-primitive callbacks; the tree is then laid out
/// as the reference BVH's node pairs (rsa/detail/bvh_node.hpp) and traversed by an instrumented
/// ordered stack traversal over prepared_scene's exact tests. All of S and D are observable.
///
/// Settings: quality (low, medium, high; default high), leaf (most references in a leaf, 1..32,
/// default 8), ct and ci (Embree's traversal and intersection costs, default 1 and 1), e.g.
/// `embree-bvh:quality=high,leaf=8,ct=1,ci=1`. A primitive split divides the object's box at the
/// plane (a box, not a clip of the object: conservative). The tree is at most 64 levels deep.
///
/// Counting, as for the reference BVH (the counting conventions of docs/method.md §2): the root's
/// box is tested before the traversal starts (a ray that misses it takes no step); each node popped
/// from the stack whose entry distance is not beyond the closest hit so far is one step, c.inner()
/// for an inner node (its two child-box tests belong to it) and c.leaf(count) for a leaf; an entry
/// beyond the closest hit is dropped unread (no step).

#include <cstdint>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include <embree3/rtcore.h>

#include <rayprobe/probe/census.hpp>
#include <rayprobe/rsa/bvh_node.hpp>
#include <rayprobe/rsa/leaf_tests.hpp>
#include <rayprobe/rsa/settings.hpp>
#include <rayprobe/rsa/shooter.hpp>
#include <rayprobe/scene/prepared.hpp>

#include "detail/query.hpp"
#include "device.hpp"
#include "native.hpp"

namespace rayprobe::embree {

/// A BVH built by Embree's builder, traversed by our instrumented traversal (mode 3).
class builder_bvh {
 public:
  /// Deepest tree accepted (Embree's maxDepth).
  static constexpr unsigned max_depth = 64;

  /// Builds over the prepared scene on a new device made with `device_config`.
  explicit builder_bvh(std::shared_ptr<const scene::prepared_scene> p,
                       const rsa::settings& set = rsa::settings("embree-bvh"),
                       const std::string& device_config = "");

  /// Nearest hit in [r.tmin, r.tmax]; of equal distances the lower id.
  template <class Counts>
  closest_hit closest(const ray& r, Counts& c) const;
  /// Any object met in [r.tmin, r.tmax] (the first found), or no_object.
  template <class Counts>
  std::uint32_t occluded(const ray& r, Counts& c) const;
  /// NG inner nodes, NE leaves (NE = NG + 1), NEE 0 (1 for an empty scene), NER references
  /// (≥ N; more with spatial splits).
  rayprobe::census census() const;
  /// E.g. "embree-bvh:quality=high,leaf=8,ct=1,ci=1".
  std::string name() const { return name_; }
  /// Depth of the deepest node (the root is 0).
  int depth() const { return depth_; }
  /// The inner nodes as pairs of children (for tests and tools).
  const std::vector<rsa::bvh_pair>& pairs() const { return pairs_; }
  /// The object ids the leaves refer to.
  const std::vector<std::uint32_t>& refs() const { return refs_; }

 private:
  // The tree as Embree's callbacks make it, in memory of Embree's allocator.
  struct build_node {
    bool leaf;
  };
  struct build_inner : build_node {
    unsigned children = 0;
    build_node* child[2] = {nullptr, nullptr};
    RTCBounds box[2];
  };
  struct build_leaf : build_node {
    std::uint32_t count;
    std::uint32_t* ids() { return reinterpret_cast<std::uint32_t*>(this + 1); }
  };
  static void* create_node(RTCThreadLocalAllocator a, unsigned children, void*);
  static void set_children(void* node, void** child, unsigned children, void*);
  static void set_bounds(void* node, const RTCBounds** bounds, unsigned children, void*);
  static void* create_leaf(RTCThreadLocalAllocator a, const RTCBuildPrimitive* prims, std::size_t n,
                           void*);
  static void split(const RTCBuildPrimitive* prim, unsigned dim, float pos, RTCBounds* left,
                    RTCBounds* right, void*);
  static void set_child(rsa::bvh_pair& p, int k, const RTCBounds& b);
  void lay_out(const build_node* root, const RTCBounds& root_box);

  std::shared_ptr<const scene::prepared_scene> keep_;
  const scene::prepared_scene* scene_;
  rsa::bvh_pair root_;
  std::vector<rsa::bvh_pair> pairs_;
  std::vector<std::uint32_t> refs_;
  int depth_ = 0;
  std::string name_;
};

inline void* builder_bvh::create_node(RTCThreadLocalAllocator a, unsigned children, void*) {
  if (children > 2) return nullptr;  // asked for a binary tree
  void* m = rtcThreadLocalAlloc(a, sizeof(build_inner), 16);
  auto* n = new (m) build_inner;
  n->leaf = false;
  n->children = children;
  return n;
}

inline void builder_bvh::set_children(void* node, void** child, unsigned children, void*) {
  auto* n = static_cast<build_inner*>(node);
  for (unsigned i = 0; i < children && i < 2; ++i) n->child[i] = static_cast<build_node*>(child[i]);
}

inline void builder_bvh::set_bounds(void* node, const RTCBounds** bounds, unsigned children,
                                    void*) {
  auto* n = static_cast<build_inner*>(node);
  for (unsigned i = 0; i < children && i < 2; ++i) n->box[i] = *bounds[i];
}

inline void* builder_bvh::create_leaf(RTCThreadLocalAllocator a, const RTCBuildPrimitive* prims,
                                      std::size_t n, void*) {
  void* m = rtcThreadLocalAlloc(a, sizeof(build_leaf) + n * sizeof(std::uint32_t), 16);
  auto* l = new (m) build_leaf;
  l->leaf = true;
  l->count = static_cast<std::uint32_t>(n);
  for (std::size_t i = 0; i < n; ++i) l->ids()[i] = prims[i].primID;
  return l;
}

inline void builder_bvh::split(const RTCBuildPrimitive* prim, unsigned dim, float pos,
                               RTCBounds* left, RTCBounds* right, void*) {
  const RTCBounds b{prim->lower_x, prim->lower_y, prim->lower_z, 0,
                    prim->upper_x, prim->upper_y, prim->upper_z, 0};
  *left = *right = b;
  (&left->upper_x)[dim] = pos;
  (&right->lower_x)[dim] = pos;
}

inline void builder_bvh::set_child(rsa::bvh_pair& p, int k, const RTCBounds& b) {
  const float lo[3] = {b.lower_x, b.lower_y, b.lower_z}, hi[3] = {b.upper_x, b.upper_y, b.upper_z};
  for (int a = 0; a < 3; ++a) {
    p.box[a][k] = lo[a];
    p.box[a][2 + k] = hi[a];
  }
}

inline builder_bvh::builder_bvh(std::shared_ptr<const scene::prepared_scene> p,
                                const rsa::settings& set, const std::string& device_config)
    : keep_(std::move(p)), scene_(keep_.get()) {
  if (!scene_)
    RAYPROBE_THROW(usage_error("rayprobe.embree", "embree-bvh: no prepared scene given"));
  const std::string quality = set.get_choice("quality", {"low", "medium", "high"}, "high");
  const int leaf = set.get_int("leaf", 8, 1, RTC_BUILD_MAX_PRIMITIVES_PER_LEAF);
  const double ct = set.get_double("ct", 1.0, 1e-6, 1e6);
  const double ci = set.get_double("ci", 1.0, 1e-6, 1e6);
  set.check_unused();
  name_ = set.canonical("embree-bvh");
  rsa::set_empty_child(root_, 0);
  rsa::set_empty_child(root_, 1);
  const std::size_t n = scene_->size();
  if (n == 0) return;

  // Spatial splits (quality high) need room for the fragments.
  const RTCBuildQuality q = build_quality(quality);
  std::vector<RTCBuildPrimitive> prims(q == RTC_BUILD_QUALITY_HIGH ? 2 * n : n);
  RTCBounds all{0, 0, 0, 0, 0, 0, 0, 0};
  for (std::uint32_t i = 0; i < n; ++i) {
    const scene::aabb& b = scene_->bounds(i);
    RTCBuildPrimitive& e = prims[i];
    e.lower_x = rsa::round_down(b.lo.x);
    e.lower_y = rsa::round_down(b.lo.y);
    e.lower_z = rsa::round_down(b.lo.z);
    e.upper_x = rsa::round_up(b.hi.x);
    e.upper_y = rsa::round_up(b.hi.y);
    e.upper_z = rsa::round_up(b.hi.z);
    e.geomID = 0;
    e.primID = i;
    const float lo[3] = {e.lower_x, e.lower_y, e.lower_z},
                hi[3] = {e.upper_x, e.upper_y, e.upper_z};
    for (int a = 0; a < 3; ++a) {
      (&all.lower_x)[a] = i == 0 ? lo[a] : std::min((&all.lower_x)[a], lo[a]);
      (&all.upper_x)[a] = i == 0 ? hi[a] : std::max((&all.upper_x)[a], hi[a]);
    }
  }

  device dev(device_config);
  bvh_handle bvh(rtcNewBVH(dev.get()));
  dev.check("rtcNewBVH");
  RTCBuildArguments args = rtcDefaultBuildArguments();
  args.byteSize = sizeof(args);
  args.buildQuality = q;
  args.buildFlags = RTC_BUILD_FLAG_NONE;
  args.maxBranchingFactor = 2;
  args.maxDepth = max_depth;
  args.sahBlockSize = 1;
  args.minLeafSize = 1;
  args.maxLeafSize = static_cast<unsigned>(leaf);
  args.traversalCost = static_cast<float>(ct);
  args.intersectionCost = static_cast<float>(ci);
  args.bvh = bvh.get();
  args.primitives = prims.data();
  args.primitiveCount = n;
  args.primitiveArrayCapacity = prims.size();
  args.createNode = &create_node;
  args.setNodeChildren = &set_children;
  args.setNodeBounds = &set_bounds;
  args.createLeaf = &create_leaf;
  args.splitPrimitive = &split;
  args.userPtr = nullptr;
  void* root = rtcBuildBVH(&args);
  dev.check("rtcBuildBVH");
  if (!root) RAYPROBE_THROW(rayprobe::error("rayprobe.embree", "rtcBuildBVH returned no tree"));
  lay_out(static_cast<const build_node*>(root), all);
}

inline void builder_bvh::lay_out(const build_node* root, const RTCBounds& root_box) {
  // Depth first; a pair is made for each inner node when it is reached, its children linked as
  // they are laid out.
  struct item {
    const build_node* node;
    std::uint32_t parent;  // index in pairs_ (the root's parent is root_)
    int slot;
    int depth;
  };
  std::vector<item> stack{{root, 0, 0, 0}};
  set_child(root_, 0, root_box);
  while (!stack.empty()) {
    const item it = stack.back();
    stack.pop_back();
    rsa::bvh_pair& parent = it.depth == 0 ? root_ : pairs_[it.parent];
    depth_ = std::max(depth_, it.depth);
    if (it.depth > static_cast<int>(max_depth))
      RAYPROBE_THROW(rayprobe::error("rayprobe.embree", "rtcBuildBVH made a tree deeper than " +
                                                            std::to_string(max_depth) + " levels"));
    if (it.node->leaf) {
      auto* l = const_cast<build_leaf*>(static_cast<const build_leaf*>(it.node));
      if (l->count == 0) {
        rsa::set_empty_child(parent, it.slot);  // never entered
        continue;
      }
      parent.child[it.slot] = static_cast<std::uint32_t>(refs_.size());
      parent.count[it.slot] = l->count;
      refs_.insert(refs_.end(), l->ids(), l->ids() + l->count);
      continue;
    }
    const auto* n = static_cast<const build_inner*>(it.node);
    const auto index = static_cast<std::uint32_t>(pairs_.size());
    parent.child[it.slot] = index;
    parent.count[it.slot] = 0;
    pairs_.emplace_back();  // `parent` may move: not used below
    rsa::bvh_pair& p = pairs_.back();
    rsa::set_empty_child(p, 0);
    rsa::set_empty_child(p, 1);
    for (unsigned k = 0; k < n->children && k < 2; ++k) {
      set_child(p, static_cast<int>(k), n->box[k]);
      stack.push_back({n->child[k], index, static_cast<int>(k), it.depth + 1});
    }
  }
}

template <class Counts>
closest_hit builder_bvh::closest(const ray& r, Counts& c) const {
  closest_hit best;
  if (detail::unusable(r) || refs_.empty()) return best;
  const rsa::box_ray br(r);
  double entry[2];
  if (!(rsa::hit_pair(root_, br, r.tmin, r.tmax, entry) & 1u)) return best;
  const scene::prepared_scene::ray_setup rs = scene_->setup(r);
  struct pending {
    std::uint32_t node, count;
    double entry;
  };
  pending stack[max_depth + 2];
  int top = 0;
  stack[top++] = {root_.child[0], root_.count[0], entry[0]};
  ray q = r;  // q.tmax: the closest hit so far
  while (top > 0) {
    const pending e = stack[--top];
    if (e.entry > q.tmax) continue;  // beyond the closest hit: dropped unread
    if (e.count != 0) {
      rsa::closest_in_leaf(*scene_, refs_.data() + e.node, e.count, q, rs, best, c);
      continue;
    }
    c.inner();
    const rsa::bvh_pair& p = pairs_[e.node];
    const unsigned m = rsa::hit_pair(p, br, q.tmin, q.tmax, entry);
    if (m == 3u) {
      const int near = entry[1] < entry[0] ? 1 : 0;
      stack[top++] = {p.child[1 - near], p.count[1 - near], entry[1 - near]};
      stack[top++] = {p.child[near], p.count[near], entry[near]};
    } else if (m != 0) {
      const int k = static_cast<int>(m >> 1);
      stack[top++] = {p.child[k], p.count[k], entry[k]};
    }
  }
  return best;
}

template <class Counts>
std::uint32_t builder_bvh::occluded(const ray& r, Counts& c) const {
  if (detail::unusable(r) || refs_.empty()) return rsa::no_object;
  const rsa::box_ray br(r);
  double entry[2];
  if (!(rsa::hit_pair(root_, br, r.tmin, r.tmax, entry) & 1u)) return rsa::no_object;
  const scene::prepared_scene::ray_setup rs = scene_->setup(r);
  struct pending {
    std::uint32_t node, count;
  };
  pending stack[max_depth + 2];
  int top = 0;
  stack[top++] = {root_.child[0], root_.count[0]};
  while (top > 0) {
    const pending e = stack[--top];
    if (e.count != 0) {
      const std::uint32_t id =
          rsa::any_in_leaf(*scene_, refs_.data() + e.node, e.count, r, rs, c);
      if (id != rsa::no_object) return id;
      continue;
    }
    c.inner();
    const rsa::bvh_pair& p = pairs_[e.node];
    const unsigned m = rsa::hit_pair(p, br, r.tmin, r.tmax, entry);
    if (m == 3u) {
      const int near = entry[1] < entry[0] ? 1 : 0;
      stack[top++] = {p.child[1 - near], p.count[1 - near]};
      stack[top++] = {p.child[near], p.count[near]};
    } else if (m != 0) {
      const int k = static_cast<int>(m >> 1);
      stack[top++] = {p.child[k], p.count[k]};
    }
  }
  return rsa::no_object;
}

inline rayprobe::census builder_bvh::census() const {
  return rsa::slot_census<2>(root_, pairs_, refs_.empty());
}

}  // namespace rayprobe::embree
