#pragma once
/// \file rsa/detail/kdtree_build.hpp
/// The SAH kd-tree build of Wald & Havran, "On building fast kd-trees for ray tracing, and on
/// doing that in O(N log N)" (2006): one event list per node, sorted once at the root, holding a
/// start and an end event (or one planar event) per object and axis; each node sweeps it once
/// to find the cheapest plane, classifies the objects left, right or both in one pass, and splits
/// the list in order, so only the few objects that straddle the plane are re-clipped and sorted.
///
/// An object's extent in a node is its clipped polygon's box for polygons and patches ("perfect
/// splits", Sutherland–Hodgman, scene/clip.hpp) and its box intersected with the node's box for
/// spheres and cones. A plane on the node's boundary is a candidate only for the flat objects
/// lying in it (a floor on the scene box's bottom face), which it puts alone into a flat child;
/// with no flat objects there it would make an empty child of zero volume, which the
/// empty-space factor could otherwise prefer for ever.
///
/// On several threads the binned levels are built first, down to nodes small enough to share
/// out, each pass over a large node's extents (binning, partition) done in chunks on every
/// thread; the subtrees of those nodes are then built on the threads at once, each into arrays
/// of its own, and laid out in depth-first order as one build would have: the tree is the same,
/// node for node, whatever the thread count.

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <deque>
#include <functional>
#include <iterator>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "../../probe/error.hpp"
#include "../../scene/aabb.hpp"
#include "../../scene/clip.hpp"
#include "../../scene/prepared.hpp"
#include "../../tp/work_units.hpp"
#include "kdtree_bins.hpp"
#include "kdtree_clip.hpp"
#include "build_memory.hpp"
#include "kdtree_node.hpp"

namespace rayprobe::rsa::detail {

/// Polygon vertices of object id: fills out and returns true for polygons and patches, false
/// for other kinds.
using kd_vertex_source = std::function<bool(std::uint32_t, std::vector<scene::vec3>&)>;

/// An event of the sweep: where an object's extent starts or ends on an axis, or that it is
/// flat there (planar).
struct kd_event {
  double pos;
  std::uint32_t obj;
  std::uint8_t axis;
  std::uint8_t type;  ///< kd_end, kd_planar or kd_start: the order of equal positions

  /// Uninitialised: a list is sized before it is written (distribute).
  kd_event() noexcept {}  // NOLINT: no member initialised on purpose
  kd_event(double p, std::uint32_t o, std::uint8_t a, std::uint8_t t) noexcept
      : pos(p), obj(o), axis(a), type(t) {}
};
inline constexpr std::uint8_t kd_end = 0, kd_planar = 1, kd_start = 2;
/// A node's events.
using kd_events = build_vector<kd_event>;
/// A subtree's nodes and references while it is built.
using kd_nodes = build_vector<kd_node>;
using kd_ids = build_vector<std::uint32_t>;

/// The order of one axis's events: position, then end < planar < start. A function object, so
/// that std::sort inlines it (a function pointer is called per comparison).
struct kd_before_on_axis_order {
  bool operator()(const kd_event& a, const kd_event& b) const {
    return a.pos < b.pos || (a.pos == b.pos && a.type < b.type);
  }
};
inline constexpr kd_before_on_axis_order kd_before_on_axis{};

/// The event's position as an unsigned key in the order of the doubles (-0 as +0).
inline std::uint64_t kd_position_key(double pos) {
  std::uint64_t b;
  const double p = pos == 0 ? 0.0 : pos;
  std::memcpy(&b, &p, sizeof b);
  return (b >> 63) != 0 ? ~b : b | (std::uint64_t{1} << 63);
}

/// Sorts one axis's events [first, last) in kd_before_on_axis order (events equal in position
/// and type in any order), by a radix sort for many: a pass by type, then one per byte of the
/// position's key from the lowest, skipping the bytes every event shares; tmp is scratch.
inline void kd_sort_axis(kd_event* first, kd_event* last, kd_events& tmp) {
  const auto m = static_cast<std::size_t>(last - first);
  if (m < 256) {
    std::sort(first, last, kd_before_on_axis);
    return;
  }
  std::uint32_t count[9][256] = {};  // [0..7]: the key's bytes; [8]: the type
  for (const kd_event* e = first; e != last; ++e) {
    const std::uint64_t k = kd_position_key(e->pos);
    for (int b = 0; b < 8; ++b) ++count[b][(k >> (8 * b)) & 0xffu];
    ++count[8][e->type];
  }
  tmp.resize(m);
  kd_event* from = first;
  kd_event* to = tmp.data();
  for (const int pass : {8, 0, 1, 2, 3, 4, 5, 6, 7}) {  // the type first: each pass is stable
    std::uint32_t* c = count[pass];
    const std::uint32_t some = pass == 8 ? from->type
                                         : static_cast<std::uint32_t>(
                                               (kd_position_key(from->pos) >> (8 * pass)) & 0xffu);
    if (c[some] != m) {  // not every event has this byte
      std::uint32_t at = 0;
      for (int v = 0; v < 256; ++v) {
        const std::uint32_t n = c[v];
        c[v] = at;
        at += n;
      }
      for (const kd_event* e = from; e != from + m; ++e) {
        const std::uint32_t v =
            pass == 8 ? e->type
                      : static_cast<std::uint32_t>((kd_position_key(e->pos) >> (8 * pass)) & 0xffu);
        to[c[v]++] = *e;
      }
      std::swap(from, to);
    }
  }
  if (from != first) std::copy(from, from + m, first);
}

/// Axis, then kd_before_on_axis.
inline bool operator<(const kd_event& a, const kd_event& b) {
  if (a.axis != b.axis) return a.axis < b.axis;
  return kd_before_on_axis(a, b);
}

/// The largest event list (in events) a finished node hands back to the pool for reuse.
inline constexpr std::size_t kd_pool_keep = std::size_t{1} << 16;

/// Subtrees per thread a parallel build shares out (the largest waiting first), so that the
/// threads finish together.
inline constexpr std::size_t kd_tasks_per_thread = 8;

/// The most nodes and references a kd-tree holds.
inline constexpr std::size_t kd_max_nodes = std::size_t{1} << 30;
inline constexpr std::size_t kd_max_refs = 0xffffffffu;

/// Builds the node and reference arrays of a kd-tree.
class kd_builder {
 public:
  kd_builder(const scene::prepared_scene& s, const kd_params& p, const kd_vertex_source& v,
             const kd_shape_source& shapes = {})
      : s_(s), p_(p), shapes_(p.clip == kd_clip::perfect ? shapes : kd_shape_source{}) {
    const scene::aabb& sb = s.scene_bounds();
    if (!sb.empty()) {
      double size = sb.diagonal();
      for (int k = 0; k < 3; ++k) size = std::max({size, std::abs(sb.lo[k]), std::abs(sb.hi[k])});
      grow_ = 1e-9 * size;  // as the grid grows its cells for the overlap test
    }
    // The polygons' first vertices, listed from the first polygon on: a scene without polygons
    // lists none (8 bytes an object, each new page of them a page fault).
    const std::size_t n = s.size();
    std::vector<scene::vec3> tmp;
    for (std::size_t i = 0; i < n; ++i) {
      tmp.clear();
      if (p_.clip != kd_clip::box && v && v(static_cast<std::uint32_t>(i), tmp) &&
          tmp.size() >= 3) {
        if (vfirst_.empty()) vfirst_.assign(n + 1, 0);
        vall_.insert(vall_.end(), tmp.begin(), tmp.end());
      }
      if (!vfirst_.empty()) vfirst_[i + 1] = vall_.size();
    }
    vf_ = vfirst_.empty() ? nullptr : vfirst_.data();
    va_ = vall_.data();
    scratch();
  }
  kd_builder(const kd_builder&) = delete;
  kd_builder& operator=(const kd_builder&) = delete;

  /// The depth of the deepest leaf of the tree run built (the root's is 0).
  int depth() const { return deepest_; }

  /// Builds the tree into nodes (depth first, root at 0) and refs; with more than one thread
  /// and more than p.parallel_above objects, the subtrees below the binned levels on `threads`
  /// threads (0: the hardware's count). The tree is the same for any count.
  void run(kd_nodes& nodes, kd_ids& refs, unsigned threads = 1) {
    deepest_ = 0;
    nodes.clear();
    refs.clear();
    const scene::aabb box = s_.scene_bounds();
    const std::size_t n = s_.size();
    threads = tp::thread_count(threads, n);
    if (threads <= 1 || n <= p_.parallel_above) {
      kd_refs all;
      all.reserve(n);
      for (std::uint32_t id = 0; id < n; ++id) {
        const scene::aabb b = extent(id, box);
        if (!b.empty()) all.push_back({b, id});
      }
      nodes_ = &nodes;
      refs_ = &refs;
      build_binned(all, box, 0);
      nodes.shrink_to_fit();  // grown by doubling: up to twice the memory the tree needs
      refs.shrink_to_fit();
      return;
    }
    // A builder per thread (this one the first), with scratch of its own.
    team_.clear();
    for (unsigned u = 1; u < threads; ++u)
      team_.push_back(std::unique_ptr<kd_builder>(new kd_builder(*this, worker_tag{})));
    struct disband {
      kd_builder& b;
      ~disband() {
        b.team_.clear();
        b.sharing_ = false;
      }
    } on_exit{*this};
    kd_refs all = root_extents(box);
    // The binned levels down to nodes of share_below_ objects, each pass over a node's extents
    // shared out in chunks to every thread; each node of that size becomes a task in its place,
    // whose subtree is built afterwards by one thread, the largest waiting task first.
    share_below_ = std::max(p_.bin_above, all.size() / (kd_tasks_per_thread * threads));
    kd_nodes top;
    kd_ids no_refs;  // the binned levels make no leaf: every node that would is a task
    nodes_ = &top;
    refs_ = &no_refs;
    tasks_.clear();
    sharing_ = true;
    build_binned(all, box, 0);
    sharing_ = false;
    // The largest task first (of equal ones the first made), so that the threads finish together.
    std::vector<std::size_t> order(tasks_.size());
    for (std::size_t t = 0; t < order.size(); ++t) order[t] = t;
    std::stable_sort(order.begin(), order.end(), [this](std::size_t a, std::size_t b) {
      return tasks_[a].refs.size() > tasks_[b].refs.size();
    });
    on_chunks(order.size(), [&](kd_builder& w, std::size_t, std::size_t i) {
      task& t = tasks_[order[i]];
      w.nodes_ = &t.nodes;
      w.refs_ = &t.out_refs;
      // Room for several nodes and references an object, so that the arrays rarely grow (each
      // growth a copy into new pages): of a large reservation only the pages written are
      // touched, and the arrays are freed once copied into the tree's.
      t.nodes.reserve(4 * t.refs.size() + 64);
      t.out_refs.reserve(4 * t.refs.size() + 64);
      w.build_binned(t.refs, t.box, t.depth);
    });
    for (const auto& w : team_) deepest_ = std::max(deepest_, w->deepest_);
    // Where each task's subtree lands, by a walk of the binned levels' nodes in depth-first
    // order; then the subtrees copied there on the threads.
    std::vector<std::int64_t> task_at(top.size(), -1);  // the task in each placeholder node
    std::size_t total = top.size() - tasks_.size(), total_refs = 0;  // less the placeholders
    for (std::size_t t = 0; t < tasks_.size(); ++t) {
      task_at[tasks_[t].node] = static_cast<std::int64_t>(t);
      total += tasks_[t].nodes.size();
      total_refs += tasks_[t].out_refs.size();
    }
    if (total > kd_max_nodes) too_many_nodes();
    if (total_refs > kd_max_refs) too_many_refs();
    nodes.resize(total);
    refs.resize(total_refs);
    std::size_t at = 0, ref_at = 0;
    lay_out(top, task_at, 0, nodes, at, ref_at);
    on_chunks(tasks_.size(), [&](kd_builder&, std::size_t, std::size_t i) {
      task& t = tasks_[i];
      const auto nb = static_cast<std::uint32_t>(t.at);
      const auto rb = static_cast<std::uint32_t>(t.ref_at);
      kd_node* out = nodes.data() + t.at;
      for (kd_node nd : t.nodes) {
        if (nd.leaf())
          nd.first += rb;
        else
          nd.word = (nd.word & 3u) | ((nd.right() + nb) << 2);
        *out++ = nd;
      }
      std::copy(t.out_refs.begin(), t.out_refs.end(), refs.begin() + static_cast<std::ptrdiff_t>(rb));
      kd_nodes().swap(t.nodes);
      kd_ids().swap(t.out_refs);
    });
    tasks_.clear();
  }

 private:
  struct split_choice {
    double cost = std::numeric_limits<double>::infinity();
    double pos = 0;
    int axis = -1;
    bool planar_left = true;
  };
  static constexpr std::uint8_t both_ = 0, left_ = 1, right_ = 2;

  /// A node of the binned levels whose subtree a thread of a parallel build makes: its
  /// objects' extents, box and depth, and its placeholder in the binned levels' nodes.
  struct task {
    kd_refs refs;
    scene::aabb box;
    int depth = 0;
    std::uint32_t node = 0;
    kd_nodes nodes;  ///< its subtree, root at 0
    kd_ids out_refs;  ///< and the subtree's references
    std::size_t at = 0, ref_at = 0;  ///< where they land in the tree's arrays
  };

  /// A builder for one thread of a parallel build: the owner's scene, settings and polygons,
  /// scratch of its own.
  struct worker_tag {};
  kd_builder(const kd_builder& owner, worker_tag)
      : s_(owner.s_), p_(owner.p_), shapes_(owner.shapes_), grow_(owner.grow_) {
    vf_ = owner.vf_;
    va_ = owner.va_;
    scratch();
  }

  /// Sizes the per-object sides and the event lists' pool.
  void scratch() {
    side_.assign(s_.size(), 0);
    // Two event lists per depth for the exact sweep's children, sized before any is lent out
    // (build holds references into it while it recurses).
    pool_.resize(2 * (static_cast<std::size_t>(std::max(p_.max_depth, 0)) + 2));
  }

  [[noreturn]] static void too_many_nodes() {
    RAYPROBE_THROW(rayprobe::resource_error("rayprobe.rsa", "kdtree: too many nodes"));
  }
  [[noreturn]] static void too_many_refs() {
    RAYPROBE_THROW(rayprobe::resource_error("rayprobe.rsa", "kdtree: too many references"));
  }

  /// Lays out the subtree of the binned levels' node i depth first from out[at]: writes its
  /// binned levels' nodes there, with their right children's indices where those land, and
  /// notes where each task's subtree goes (at) and its references (from ref_at on); returns
  /// the node's index in out.
  std::uint32_t lay_out(const kd_nodes& top, const std::vector<std::int64_t>& task_at,
                        std::uint32_t i, kd_nodes& out, std::size_t& at,
                        std::size_t& ref_at) {
    const auto me = static_cast<std::uint32_t>(at);
    if (task_at[i] >= 0) {
      task& t = tasks_[static_cast<std::size_t>(task_at[i])];
      t.at = at;
      t.ref_at = ref_at;
      at += t.nodes.size();
      ref_at += t.out_refs.size();
      return me;
    }
    const kd_node nd = top[i];
    ++at;
    lay_out(top, task_at, i + 1, out, at, ref_at);
    const std::uint32_t r = lay_out(top, task_at, nd.right(), out, at, ref_at);
    out[me] = nd;
    out[me].word = (nd.word & 3u) | (r << 2);
    return me;
  }

  /// Runs work(builder, thread, chunk) for every chunk in [0, chunks) on the team's threads,
  /// with the builder of the thread (0 to the team's size) that takes the chunk.
  template <class Work>
  void on_chunks(std::size_t chunks, Work&& work) {
    std::atomic<std::size_t> next{0};
    tp::run_units(team_.size() + 1, static_cast<unsigned>(team_.size() + 1), {},
                  [&](std::size_t u, const std::atomic<bool>& stop) {
                    kd_builder& w = u == 0 ? *this : *team_[u - 1];
                    for (std::size_t c;
                         !stop.load(std::memory_order_relaxed) && (c = next++) < chunks;)
                      work(w, u, c);
                  });
  }

  /// The extents of every object in the scene box, in id order, on the team's threads: each
  /// object's written in its place, then those of the objects outside the box (none but for
  /// degenerate ones) taken out.
  kd_refs root_extents(const scene::aabb& box) {
    const std::size_t n = s_.size(), chunk = std::size_t{1} << 14;
    kd_refs all(n);
    std::atomic<bool> some_empty{false};
    on_chunks((n + chunk - 1) / chunk, [&](kd_builder& w, std::size_t, std::size_t c) {
      const std::size_t end = std::min(n, (c + 1) * chunk);
      bool empty = false;
      for (auto id = static_cast<std::uint32_t>(c * chunk); id < end; ++id) {
        all[id] = {w.extent(id, box), id};
        empty = empty || all[id].box.empty();
      }
      if (empty) some_empty.store(true, std::memory_order_relaxed);
    });
    if (some_empty.load())
      all.erase(std::remove_if(all.begin(), all.end(), [](const kd_ref& r) { return r.box.empty(); }),
                all.end());
    return all;
  }

  /// In the binned levels of a parallel build: a placeholder node for a task of these extents.
  std::uint32_t share(kd_refs& refs, const scene::aabb& box, int depth) {
    const std::uint32_t me = new_node();
    tasks_.push_back({std::move(refs), box, depth, me, {}, {}, 0, 0});
    return me;
  }

  std::size_t vertex_count(std::uint32_t id) const {
    return vf_ != nullptr ? vf_[id + 1] - vf_[id] : 0;
  }

  /// Appends a node (filled in by make_leaf or set_inner once its subtrees are built).
  std::uint32_t new_node() {
    if (nodes_->size() >= kd_max_nodes) too_many_nodes();
    const auto me = static_cast<std::uint32_t>(nodes_->size());
    nodes_->emplace_back(0.0, 3u, 0u);  // an empty leaf until made otherwise
    return me;
  }

  /// Makes node me an inner node: plane p on axis k, the right child at index right.
  std::uint32_t set_inner(std::uint32_t me, int k, double p, std::uint32_t right) {
    kd_node& nd = (*nodes_)[me];
    nd.split = p;
    nd.word = static_cast<std::uint32_t>(k) | (right << 2);
    return me;
  }

  /// The object's extent inside box (empty when none of it is inside).
  scene::aabb extent(std::uint32_t id, const scene::aabb& box) {
    const std::size_t nv = vertex_count(id);
    if (nv >= 3) return scene::clipped_bounds(va_ + vf_[id], nv, box, clip_a_, clip_b_);
    if (shapes_) {
      const scene::shape_kind k = s_.kind(id);
      if (k == scene::shape_kind::sphere || k == scene::shape_kind::cone)
        if (const scene::shape* g = shapes_(id))
          return kd_curved_extent(*g, s_.bounds(id), box, grow_);
    }
    return scene::intersection(s_.bounds(id), box);
  }

  /// Appends the object's events on axis k (extent b).
  static void add_events(std::uint32_t id, const scene::aabb& b, std::uint8_t k,
                         kd_events& out) {
    const double lo = kd_at(b.lo, k), hi = kd_at(b.hi, k);
    // Constructed in place: a pushed temporary is written a field at a time and read back
    // whole, which stalls the copy until the parts' stores are done.
    if (lo == hi) {
      out.emplace_back(lo, id, k, kd_planar);
    } else {
      out.emplace_back(lo, id, k, kd_start);
      out.emplace_back(hi, id, k, kd_end);
    }
  }
  /// Appends the object's events on all three axes.
  static void add_events(std::uint32_t id, const scene::aabb& b, kd_events& out) {
    for (std::uint8_t k = 0; k < 3; ++k) add_events(id, b, k, out);
  }

  double cost(double pl, double pr, std::size_t nl, std::size_t nr) const {
    return kd_split_cost(p_, pl, pr, nl, nr);
  }

  /// A node of more than p_.bin_above objects chooses its plane by binning and partitions its
  /// objects' extents; a smaller one (or one binning finds no plane for) sorts their events and
  /// goes on by the exact sweep.
  /// In the binned levels of a parallel build (sharing_), a node of share_below_ objects or
  /// fewer, or one that goes on by the exact sweep, becomes a task.
  std::uint32_t build_binned(kd_refs& refs, const scene::aabb& box, int depth) {
    kd_bin_choice sp;
    const std::size_t n = refs.size();
    if (sharing_ && n <= share_below_) return share(refs, box, depth);
    // Per face, the flat objects' boxes' areas on it, for the flat children below.
    face_areas covered;
    if (n > p_.bin_above && depth < p_.max_depth && box.surface_area() > 0) {
      kd_bin_counts c;
      scan(refs, box, static_cast<int>(std::min<std::size_t>(kd_bins, 2 * n)), c, covered);
      sp = kd_best_bin(c, box, p_, n);
    }
    if (sp.axis < 0 || !(sp.cost < p_.ci * double(n))) {
      if (sharing_) return share(refs, box, depth);
      // The events axis by axis, each axis's sorted by position and type alone.
      kd_events events;
      events.reserve(6 * n);
      std::size_t from = 0;
      for (std::uint8_t k = 0; k < 3; ++k) {
        for (const kd_ref& r : refs) add_events(r.id, r.box, k, events);
        kd_sort_axis(events.data() + from, events.data() + events.size(), sort_tmp_);
        from = events.size();
      }
      kd_refs().swap(refs);
      return build(events, n, box, depth);
    }
    // A node that splits first puts the flat objects that cover one of its faces (a floor)
    // into a flat child of their own, whatever their cost here says: left in, they would sit in
    // every descendant cell along the face, where every ray through those cells tests one. (The
    // exact sweep, find_split, weighs a face plane by its cost; flat objects covering a face only
    // in part, as the gears' tops on gears:4's, cost more steps there than they save tests.)
    for (int k = 0; p_.faces && k < 3; ++k) {
      const double blo = kd_at(box.lo, k), bhi = kd_at(box.hi, k);
      if (!(bhi > blo)) continue;
      const int a = (k + 1) % 3, b = (k + 2) % 3;
      const double face_area =
          (kd_at(box.hi, a) - kd_at(box.lo, a)) * (kd_at(box.hi, b) - kd_at(box.lo, b));
      for (int side = 0; side < 2; ++side) {
        const double f = side == 0 ? blo : bhi;
        const double c = covered.a[k][side];
        if (!(c >= kd_face_cover * face_area) || !(c > 0)) continue;
        auto flat = [k, f](const kd_ref& r) {
          return kd_at(r.box.lo, k) == f && kd_at(r.box.hi, k) == f;
        };
        const std::uint32_t me = new_node();
        kd_refs fr, rest;
        rest.reserve(refs.size());
        for (const kd_ref& r : refs) (flat(r) ? fr : rest).push_back(r);
        kd_refs().swap(refs);
        scene::aabb fb = box;  // the flat child's box: the face
        fb.lo[k] = f;
        fb.hi[k] = f;
        const bool at_lo = f == blo;
        std::uint32_t right;
        if (at_lo) {
          build_binned(fr, fb, depth + 1);
          right = build_binned(rest, box, depth + 1);
        } else {
          build_binned(rest, box, depth + 1);
          right = build_binned(fr, fb, depth + 1);
        }
        return set_inner(me, k, f, right);
      }
    }
    const std::uint32_t me = new_node();
    const int k = sp.axis;
    const double p = sp.pos;
    scene::aabb bl = box, br = box;
    bl.hi[k] = p;
    br.lo[k] = p;
    if (wide(n)) {
      kd_refs rl, rr;
      split_wide(refs, k, p, bl, br, rl, rr);
      build_binned(rl, bl, depth + 1);
      const std::uint32_t right = build_binned(rr, br, depth + 1);
      return set_inner(me, k, p, right);
    }
    // The left child's extents overwrite the node's in place (at most one per object read so
    // far); the right child's go to a list of their own, reserved for about as many as the bins
    // counted there (a pass counting them exactly costs more than the rare list that grows).
    kd_refs rr;
    rr.reserve(std::min(n, sp.right + sp.right / 64 + 64));
    std::size_t w = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const kd_ref r = refs[i];
      const std::uint8_t side = side_of(r, k, p);
      if (side == left_) {
        refs[w++] = r;
      } else if (side == right_) {
        rr.push_back(r);
      } else {
        const scene::aabb xl = extent(r.id, bl);
        const scene::aabb xr = extent(r.id, br);
        if (!xl.empty()) refs[w++] = {xl, r.id};
        if (!xr.empty()) rr.push_back({xr, r.id});
      }
    }
    refs.resize(w);
    kd_refs rl;
    rl.swap(refs);
    build_binned(rl, bl, depth + 1);
    const std::uint32_t right = build_binned(rr, br, depth + 1);
    return set_inner(me, k, p, right);
  }

  /// The side of plane p on axis k an extent goes to: left when it ends at or below p (a flat
  /// extent in the plane too, as with planar_left), right when it starts at or above p, else
  /// both (clipped to each child).
  static std::uint8_t side_of(const kd_ref& r, int k, double p) {
    return kd_at(r.box.hi, k) <= p ? left_ : kd_at(r.box.lo, k) >= p ? right_ : both_;
  }

  /// Whether a node of n objects shares its passes out to the team: in the binned levels of a
  /// parallel build, over at least two chunks.
  bool wide(std::size_t n) const { return sharing_ && !team_.empty() && n >= 2 * p_.chunk; }

  /// Per face of a node's box (axis, low or high), the flat extents' boxes' areas on it
  /// (overlaps counted twice).
  struct face_areas {
    double a[3][2] = {{0, 0}, {0, 0}, {0, 0}};
    void add(const face_areas& o) {
      for (int k = 0; k < 3; ++k)
        for (int side = 0; side < 2; ++side) a[k][side] += o.a[k][side];
    }
  };

  /// The face areas on box of the flat extents among [first, last).
  static face_areas flat_areas(const kd_ref* first, const kd_ref* last, const scene::aabb& box) {
    face_areas out;
    for (const kd_ref* r = first; r != last; ++r)
      for (int k = 0; k < 3; ++k) {
        const double lo = kd_at(r->box.lo, k);
        if (lo != kd_at(r->box.hi, k)) continue;
        const int a = (k + 1) % 3, b = (k + 2) % 3;
        const double area = (kd_at(r->box.hi, a) - kd_at(r->box.lo, a)) *
                            (kd_at(r->box.hi, b) - kd_at(r->box.lo, b));
        if (lo == kd_at(box.lo, k)) out.a[k][0] += area;
        if (lo == kd_at(box.hi, k)) out.a[k][1] += area;
      }
    return out;
  }

  /// One pass over a node's extents: their counts in `bins` bins per axis over box into c, and
  /// (with face planes) the flat ones' areas on box's faces into covered, summed chunk by chunk
  /// in order, so that the sums are the same however the chunks are shared out.
  void scan(const kd_refs& refs, const scene::aabb& box, int bins, kd_bin_counts& c,
            face_areas& covered) {
    kd_start_bins(box, bins, c);
    const std::size_t n = refs.size(), chunk = std::max<std::size_t>(p_.chunk, 1);
    const std::size_t chunks = (n + chunk - 1) / chunk;
    // Chunk ch's counts into counts, and its face areas.
    auto pass = [&](std::size_t ch, kd_bin_counts& counts) {
      const kd_ref* const first = refs.data() + ch * chunk;
      const kd_ref* const last = refs.data() + std::min(n, (ch + 1) * chunk);
      kd_count_bins(first, last, counts);
      return p_.faces ? flat_areas(first, last, box) : face_areas{};
    };
    if (!wide(n)) {
      for (std::size_t ch = 0; ch < chunks; ++ch) covered.add(pass(ch, c));
      return;
    }
    std::vector<kd_bin_counts> per(team_.size() + 1, c);  // per thread
    std::vector<face_areas> part(chunks);                 // per chunk
    on_chunks(chunks, [&](kd_builder&, std::size_t u, std::size_t ch) { part[ch] = pass(ch, per[u]); });
    for (const kd_bin_counts& m : per) kd_add_bins(c, m);
    for (const face_areas& f : part) covered.add(f);
  }

  /// Splits a node's extents refs by plane p on axis k into its children's, rl (box bl) and rr
  /// (box br), in order, as the one-thread partition does, on the team's threads: per chunk,
  /// the counts of each side (the objects across the plane clipped to each child), then the
  /// extents written where the chunks before leave off.
  void split_wide(kd_refs& refs, int k, double p, const scene::aabb& bl, const scene::aabb& br,
                  kd_refs& rl, kd_refs& rr) {
    const std::size_t n = refs.size(), chunk = std::max<std::size_t>(p_.chunk, 1);
    const std::size_t chunks = (n + chunk - 1) / chunk;
    struct chunk_split {
      std::size_t nl = 0, nr = 0;    ///< extents to each side, then where they start there
      std::vector<kd_ref> sl, sr;    ///< the objects across the plane, clipped to each side
    };
    std::vector<chunk_split> out(chunks);
    const kd_ref* const r = refs.data();
    on_chunks(chunks, [&](kd_builder& w, std::size_t, std::size_t ch) {
      chunk_split& o = out[ch];
      const std::size_t end = std::min(n, (ch + 1) * chunk);
      for (std::size_t i = ch * chunk; i < end; ++i) {
        const std::uint8_t side = side_of(r[i], k, p);
        if (side == left_) {
          ++o.nl;
        } else if (side == right_) {
          ++o.nr;
        } else {
          const scene::aabb xl = w.extent(r[i].id, bl);
          const scene::aabb xr = w.extent(r[i].id, br);
          // An empty side is marked by an empty box (the object is listed on the other only).
          o.sl.push_back({xl, r[i].id});
          o.sr.push_back({xr, r[i].id});
          o.nl += !xl.empty();
          o.nr += !xr.empty();
        }
      }
    });
    std::size_t tl = 0, tr = 0;
    for (chunk_split& o : out) {
      const std::size_t l = o.nl, rn = o.nr;
      o.nl = tl;
      o.nr = tr;
      tl += l;
      tr += rn;
    }
    if (tl > kd_max_refs || tr > kd_max_refs) too_many_refs();
    rl.resize(tl);
    rr.resize(tr);
    on_chunks(chunks, [&](kd_builder&, std::size_t, std::size_t ch) {
      const chunk_split& o = out[ch];
      kd_ref* lo = rl.data() + o.nl;
      kd_ref* hi = rr.data() + o.nr;
      std::size_t s = 0;
      const std::size_t end = std::min(n, (ch + 1) * chunk);
      for (std::size_t i = ch * chunk; i < end; ++i) {
        const std::uint8_t side = side_of(r[i], k, p);
        if (side == left_) {
          *lo++ = r[i];
        } else if (side == right_) {
          *hi++ = r[i];
        } else {
          if (!o.sl[s].box.empty()) *lo++ = o.sl[s];
          if (!o.sr[s].box.empty()) *hi++ = o.sr[s];
          ++s;
        }
      }
    });
    kd_refs().swap(refs);
  }

  /// The sweep over the sorted events of all three axes: the cheapest plane of the node.
  split_choice find_split(const kd_events& e, std::size_t n,
                          const scene::aabb& box) const {
    split_choice face;  // the cheapest plane on the node's faces
    // The cheapest plane inside the node: its cost, and its first event's index (times two,
    // plus one where the flat objects there go left), held in a double so that the update is a
    // select: as a branch, whether a plane beats the best so far is often mispredicted.
    double best_cost = std::numeric_limits<double>::infinity();
    double best_at = 0;
    const scene::vec3 ext = box.extent();
    const double inv_sa = 1.0 / box.surface_area();
    std::size_t i = 0;
    for (int k = 0; k < 3; ++k) {
      const std::size_t m = axis_end(e, k);  // axis k's events are e[i, m)
      const double a = kd_at(ext, (k + 1) % 3), b = kd_at(ext, (k + 2) % 3);
      const double blo = kd_at(box.lo, k), bhi = kd_at(box.hi, k);
      const double ab = a * b, apb = a + b;
      std::size_t nl = 0, nr = n;
      while (i < m) {
        const double at = static_cast<double>(2 * i);
        const double p = e[i].pos;
        std::size_t pe = 0, pp = 0, ps = 0;  // events at p by type, counted in registers
        do {
          const std::uint8_t t = e[i].type;
          pe += t == kd_end;
          pp += t == kd_planar;
          ps += t == kd_start;
        } while (++i < m && e[i].pos == p);
        nr -= pp + pe;
        const bool inside = p > blo && p < bhi;
        // A face of the node holding flat objects (a floor on the scene box's bottom) is a
        // candidate too: the plane puts them alone into a flat child, so a ray tests them only
        // where it crosses that face, not in every cell above it. The other child has the
        // node's box and none of them, so its own face is no candidate again.
        if (inside || (pp > 0 && bhi > blo && (p == blo || p == bhi))) {
          const double pl = 2.0 * (ab + (p - blo) * apb) * inv_sa;
          const double pr = 2.0 * (ab + (bhi - p) * apb) * inv_sa;
          if (inside) {
            const double cl = cost(pl, pr, nl + pp, nr);
            const double cr = pp == 0 ? cl : cost(pl, pr, nl, nr + pp);
            const double c = std::min(cl, cr);
            const double here = cl <= cr ? at + 1 : at;
            best_at = c < best_cost ? here : best_at;
            best_cost = std::min(best_cost, c);
          } else {
            const bool at_lo = p == blo;
            const double c = at_lo ? cost(pl, pr, pp, nr) : cost(pl, pr, nl, pp);
            if (c < face.cost) {
              face.planar_left = at_lo;
              face.cost = c;
              face.pos = p;
              face.axis = k;
            }
          }
        }
        nl += ps + pp;
      }
    }
    // A face plane competes by its cost here. (Taking it whenever the node splits, as the
    // binned levels do, costs gears:4 a third more steps: its gears' flat faces meet the faces
    // of many small nodes.)
    if (p_.faces && face.axis >= 0 && face.cost < best_cost) return face;
    split_choice best;
    if (best_cost < std::numeric_limits<double>::infinity()) {
      const auto code = static_cast<std::size_t>(best_at);
      best.cost = best_cost;
      best.pos = e[code / 2].pos;
      best.axis = e[code / 2].axis;
      best.planar_left = (code & 1) != 0;
    }
    return best;
  }

  std::uint32_t make_leaf(std::uint32_t me, const kd_events& e, int depth) {
    deepest_ = std::max(deepest_, depth);
    const std::size_t first = refs_->size();
    for (const kd_event& ev : e)
      if (ev.axis == 0 && ev.type != kd_end) refs_->push_back(ev.obj);
    std::sort(refs_->begin() + static_cast<std::ptrdiff_t>(first), refs_->end());
    const std::size_t count = refs_->size() - first;
    if (count >= kd_max_nodes || refs_->size() > kd_max_refs) too_many_refs();
    kd_node& nd = (*nodes_)[me];
    nd.word = 3u | static_cast<std::uint32_t>(count << 2);
    nd.first = static_cast<std::uint32_t>(first);
    return me;
  }

  std::uint32_t build(kd_events& e, std::size_t n, const scene::aabb& box, int depth) {
    const std::uint32_t me = new_node();
    split_choice sp;
    if (n > 0 && depth < p_.max_depth && box.surface_area() > 0) sp = find_split(e, n, box);
    // Termination: no plane is cheaper than testing every object here.
    if (sp.axis < 0 || !(sp.cost < p_.ci * double(n))) return make_leaf(me, e, depth);

    const int k = sp.axis;
    const double p = sp.pos;
    const std::size_t ka = k == 0 ? 0 : axis_end(e, k - 1), kb = k == 2 ? e.size() : axis_end(e, k);
    std::size_t nl = 0, nr = 0;
    classify(e, ka, kb, p, sp.planar_left, nl, nr);
    scene::aabb bl = box, br = box;
    bl.hi[k] = p;
    br.lo[k] = p;
    // Objects on both sides: clipped to each child anew; their few events are sorted and
    // merged into the children's lists.
    kd_events& sl = sl_;
    kd_events& sr = sr_;
    sl.clear();
    sr.clear();
    for (const std::uint32_t id : straddle_) {
      const scene::aabb xl = extent(id, bl);
      if (!xl.empty()) {
        add_events(id, xl, sl);
        ++nl;
      }
      const scene::aabb xr = extent(id, br);
      if (!xr.empty()) {
        add_events(id, xr, sr);
        ++nr;
      }
    }
    std::sort(sl.begin(), sl.end());
    std::sort(sr.begin(), sr.end());
    // The children's lists are this depth's pair of the pool, reused from node to node: the
    // left subtree is built before the right child's list is read, and deeper nodes use
    // deeper pairs.
    const std::size_t d1 = 2 * static_cast<std::size_t>(depth + 1);
    kd_events& el = pool_[d1];
    kd_events& er = pool_[d1 + 1];
    distribute(e, sl, sr, el, er);
    // Done with this node's list: kept for the next node of its depth unless it is large (the
    // upper levels of an exact build), so the pool never holds much more than the small nodes'.
    if (e.capacity() > kd_pool_keep)
      kd_events().swap(e);
    else
      e.clear();
    build(el, nl, bl, depth + 1);
    const std::uint32_t right = build(er, nr, br, depth + 1);
    return set_inner(me, k, p, right);
  }

  /// The end of axis k's events in the sorted list.
  static std::size_t axis_end(const kd_events& e, int k) {
    return static_cast<std::size_t>(
        std::partition_point(e.begin(), e.end(), [k](const kd_event& ev) { return ev.axis <= k; }) -
        e.begin());
  }

  /// In one pass over the node's events on the split axis, e[ka, kb): sets side_ of every
  /// object of the node — left only, right only, or both sides of plane p — counts the objects
  /// on one side only into nl and nr, and lists those on both sides in straddle_. An object's
  /// start comes before its end (start < end, else it is planar): the start marks it right
  /// (at or above p) or both, and an end at or below p makes it left.
  void classify(const kd_events& e, std::size_t ka, std::size_t kb, double p,
                bool planar_left, std::size_t& nl, std::size_t& nr) {
    // Through local pointers and counters: a store to side_ (a char type) may alias any member.
    straddle_.resize(kb - ka);
    std::uint32_t* const out = straddle_.data();
    std::uint8_t* const side = side_.data();
    const kd_event* const ev = e.data();
    std::size_t ns = 0, l = 0, r = 0;
    // Without a branch on the type, which alternates at random along the axis: each event's
    // new mark for its object and its counts are selected by masks (the compiler turns plainer
    // selects back into branches).
    for (std::size_t i = ka; i < kb; ++i) {
      const double pos = ev[i].pos;
      const std::uint32_t obj = ev[i].obj;
      const std::uint32_t type = ev[i].type;
      const std::uint32_t was = side[obj];  // its start's mark, for an end event
      // All ones for the event's type, else zero.
      const std::uint32_t starts = 0u - std::uint32_t{type == kd_start};
      const std::uint32_t ends = 0u - std::uint32_t{type == kd_end};
      const std::uint32_t flat = ~(starts | ends);
      const std::uint32_t ge = pos >= p, le = pos <= p;
      const std::uint32_t below = pos < p || (pos == p && planar_left);  // a flat object: left
      const std::uint32_t at_end = was ^ ((was ^ left_) & (0u - le));   // left_ if le, else was
      side[obj] = static_cast<std::uint8_t>((starts & (ge * right_)) | (ends & at_end) |
                                            (flat & (right_ - below)));
      out[ns] = obj;  // kept only for an end above p of an object marked both at its start
      ns += ends & (le ^ 1u) & std::uint32_t{was == both_};
      l += (ends & le) | (flat & below);
      r += (starts & ge) | (flat & (below ^ 1u));
    }
    straddle_.resize(ns);
    nl += l;
    nr += r;
  }

  /// Splits the node's sorted events e into the children's sorted lists el and er by side_,
  /// merging in the straddling objects' new events sl and sr (sorted). Without a branch on the
  /// side, which is a coin toss on the axes other than the plane's: every event is written to
  /// both lists and kept where it belongs. A new event goes in before the first event of either
  /// side that follows it, which keeps each list sorted.
  void distribute(const kd_events& e, const kd_events& sl,
                  const kd_events& sr, kd_events& el,
                  kd_events& er) const {
    el.resize(e.size() + sl.size());  // at most every event of the node goes to either side
    er.resize(e.size() + sr.size());
    kd_event* const lo = el.data();
    kd_event* const hi = er.data();
    const std::size_t nsl = sl.size(), nsr = sr.size();
    std::size_t nl = 0, nr = 0, il = 0, ir = 0;
    for (const kd_event& ev : e) {
      while (il < nsl && sl[il] < ev) lo[nl++] = sl[il++];
      while (ir < nsr && sr[ir] < ev) hi[nr++] = sr[ir++];
      const std::uint8_t sd = side_[ev.obj];
      lo[nl] = ev;
      nl += sd == left_;
      hi[nr] = ev;
      nr += sd == right_;
    }
    while (il < nsl) lo[nl++] = sl[il++];
    while (ir < nsr) hi[nr++] = sr[ir++];
    el.resize(nl);
    er.resize(nr);
  }

  const scene::prepared_scene& s_;
  kd_params p_;
  kd_shape_source shapes_;
  double grow_ = 0;
  std::vector<std::size_t> vfirst_;  ///< polygons' first vertices in vall_ (the owner's only)
  std::vector<scene::vec3> vall_;
  const std::size_t* vf_ = nullptr;  ///< the owner's vfirst_ and vall_, on every thread
  const scene::vec3* va_ = nullptr;
  std::vector<std::uint8_t> side_;
  std::vector<scene::vec3> clip_a_, clip_b_;
  std::vector<std::uint32_t> straddle_;     ///< a node's objects on both sides of its plane
  int deepest_ = 0;  ///< the depth of the deepest leaf this builder made
  kd_events sl_, sr_;            ///< a node's straddlers' new events, per side
  kd_events sort_tmp_;           ///< the radix sort's scratch
  std::vector<kd_events> pool_;  ///< per depth d + 1, the children's lists of depth d
  kd_nodes* nodes_ = nullptr;
  kd_ids* refs_ = nullptr;
  bool sharing_ = false;         ///< building a parallel build's binned levels
  std::vector<std::unique_ptr<kd_builder>> team_;  ///< the other threads' builders, while sharing
  std::size_t share_below_ = 0;  ///< their nodes of this many objects or fewer become tasks
  std::deque<task> tasks_;
};

}  // namespace rayprobe::rsa::detail
