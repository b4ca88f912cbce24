#pragma once
/// \file rsa/kdtree.hpp
/// The kd-tree RSA: a surface-area-heuristic kd-tree built in O(N log N) after Wald & Havran
/// (2006) — binned planes in the large nodes, the exact event sweep in the small ones — with
/// split clipping of every kind of object, traversed front to back with a stack and a mailbox.
///
/// Settings (`kdtree:ci=1,ct=1,eb=0.9,depth=25,clip=perfect,mb=1,bin=1024,faces=1`) — SAH
/// costs, empty bonus, depth, mailbox, clipping, binning, face planes; `threads`, the build's
/// (in the name only when given) — and the traversal's rules: docs/kdtree.md.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "../probe/census.hpp"
#include "../probe/error.hpp"
#include "../scene/aabb.hpp"
#include "../scene/prepared.hpp"
#include "../scene/scene.hpp"
#include "detail/kdtree_build.hpp"
#include "detail/kdtree_node.hpp"
#include "settings.hpp"
#include "shooter.hpp"

namespace rayprobe::rsa {

namespace detail {
template <class S, class = void>
struct kd_has_vertices : std::false_type {};
template <class S>
struct kd_has_vertices<
    S, std::void_t<decltype(std::declval<const S&>().vertices(std::uint32_t{}).size())>>
    : std::true_type {};

/// The polygon vertices a prepared scene gives, if it gives any.
template <class S>
kd_vertex_source kd_vertices_of(const S& s) {
  if constexpr (kd_has_vertices<S>::value) {
    return [&s](std::uint32_t id, std::vector<scene::vec3>& out) {
      auto&& v = s.vertices(id);
      out.assign(v.begin(), v.end());
      return out.size() >= 3;
    };
  } else {
    (void)s;
    return {};
  }
}

/// The polygon vertices of a source scene's objects.
inline kd_vertex_source kd_vertices_of_source(const scene::scene& src) {
  return [&src](std::uint32_t id, std::vector<scene::vec3>& out) {
    const scene::shape& g = src.objects[id].geometry;
    if (const auto* p = std::get_if<scene::polygon>(&g)) {
      out = p->vertices;
    } else if (const auto* pp = std::get_if<scene::patch>(&g)) {
      out = pp->vertices;
    } else {
      return false;
    }
    return out.size() >= 3;
  };
}
}  // namespace detail

/// SAH kd-tree (Wald–Havran O(N log N) build, perfect splits, front-to-back stack traversal).
class kdtree {
 public:
  /// Over a prepared scene (kept alive by the RSA), with settings ct, ci, eb, depth, clip, mb,
  /// bin, faces, threads.
  explicit kdtree(std::shared_ptr<const scene::prepared_scene> s, const settings& set = {})
      : keep_(std::move(s)) {
    if (!keep_) RAYPROBE_THROW(usage_error("rayprobe.rsa", "kdtree: no prepared scene given"));
    init(set, detail::kd_vertices_of(*keep_), {});
  }
  /// As above, taking the polygons' vertices for perfect splits from the scene `source` was
  /// prepared from (only during the build).
  kdtree(std::shared_ptr<const scene::prepared_scene> s, const settings& set,
         const scene::scene& source)
      : keep_(std::move(s)) {
    if (!keep_) RAYPROBE_THROW(usage_error("rayprobe.rsa", "kdtree: no prepared scene given"));
    if (source.objects.size() != keep_->size())
      RAYPROBE_THROW(usage_error(
          "rayprobe.rsa", "kdtree: the source scene has " + std::to_string(source.objects.size()) +
                              " objects, the prepared scene " + std::to_string(keep_->size())));
    init(set, detail::kd_vertices_of_source(source),
         [&source](std::uint32_t id) { return &source.objects[id].geometry; });
  }

  /// Nearest hit in [r.tmin, r.tmax]; of equal distances the lower id.
  template <class Counts>
  closest_hit closest(const ray& r, Counts& c) const {
    closest_hit best;
    traverse<false>(r, c, best);
    return best;
  }
  /// Some object meeting the ray in [r.tmin, r.tmax] (the first found front to back), or
  /// no_object.
  template <class Counts>
  std::uint32_t occluded(const ray& r, Counts& c) const {
    closest_hit best;
    traverse<true>(r, c, best);
    return best.id;
  }

  /// NG inner nodes, NE leaves (NG + 1), NEE empty leaves, NER references.
  rayprobe::census census() const { return census_; }
  /// "kdtree:" with every setting's value, e.g.
  /// "kdtree:ci=1,ct=1,eb=0.9,depth=25,clip=perfect,mb=1,bin=1024,faces=1".
  std::string name() const { return name_; }
  /// The prepared scene.
  const scene::prepared_scene& scene() const { return *keep_; }
  /// The build parameters used.
  const detail::kd_params& params() const { return params_; }
  /// Depth of the deepest leaf (the root has depth 0).
  int depth() const { return depth_; }
  /// The nodes, depth first from the root at 0.
  const detail::kd_nodes& nodes() const { return nodes_; }
  /// The leaves' object references.
  const detail::kd_ids& references() const { return refs_; }

 private:
  struct stack_entry {
    std::uint32_t node;
    double tmin, tmax;
    double emin, emax;  ///< rounding bounds of tmin and tmax (the slack of the plane that set each)
  };
  static constexpr int stack_size = detail::kd_max_depth_limit + 4;

  void init(const settings& set, const detail::kd_vertex_source& verts,
            const detail::kd_shape_source& shapes) {
    const std::size_t n = keep_->size();
    params_.ci = set.get_double("ci", 1.0, 1e-300, 1e300);
    params_.ct = set.get_double("ct", 1.0, 0.0, 1e300);
    params_.eb = set.get_double("eb", 0.9, 1e-300, 1.0);
    const int auto_depth =
        n > 1 ? static_cast<int>(std::lround(8.0 + 1.3 * std::log2(double(n)))) : 0;
    params_.max_depth = set.get_int("depth", std::min(auto_depth, detail::kd_max_depth_limit), 0,
                                    detail::kd_max_depth_limit);
    const std::string clip = set.get_choice("clip", {"perfect", "polygons", "box"},
                                            shapes  ? "perfect"
                                            : verts ? "polygons"
                                                    : "box");
    if (clip == "perfect" && !shapes)
      set.fail(
          "clip=perfect needs the source scene's shapes: build the kdtree with its source scene");
    if (clip == "polygons" && !verts)
      set.fail(
          "clip=polygons needs the polygons' vertices: build the kdtree with its source scene");
    params_.clip = clip == "perfect"    ? detail::kd_clip::perfect
                   : clip == "polygons" ? detail::kd_clip::polygons
                                        : detail::kd_clip::box;
    mailbox_ = set.get_int("mb", 1, 0, 1) == 1;
    params_.bin_above =
        static_cast<std::size_t>(set.get_int("bin", 1024, 0, std::numeric_limits<int>::max()));
    params_.faces = set.get_int("faces", 1, 0, 1) == 1;
    // The build's threads change no node of the tree, so the name has them only when given.
    const unsigned threads =
        set.has("threads") ? static_cast<unsigned>(set.get_int("threads", 0, 0, 4096)) : 0u;
    set.check_unused();
    name_ = set.canonical("kdtree");

    detail::kd_builder b(*keep_, params_, verts, shapes);
    b.run(nodes_, refs_, threads);
    // The census by one pass over the nodes (every node of the array is in the tree), the
    // depth as the build saw it: a walk of the tree took 0.15 s of balls:7's 5.4 s build.
    for (const detail::kd_node& nd : nodes_) {
      if (nd.leaf())
        census_.add_elementary(nd.count());
      else
        census_.add_generic();
    }
    depth_ = b.depth();
    box_ = keep_->scene_bounds();
    for (int k = 0; k < 3; ++k) {
      lo_[k] = box_.lo[k];
      hi_[k] = box_.hi[k];
      abs_box_[k] = std::max(std::abs(lo_[k]), std::abs(hi_[k]));
    }
  }

  /// The ray's interval clipped to the scene box by slabs, as scene::clip does (widened by a few
  /// ulps; a ±0 component keeps the slab all or nothing); false when it misses.
  RAYPROBE_ALWAYS_INLINE bool clip_root(const double* o, const double* d, const double* inv,
                                        double& t0, double& t1) const {
    constexpr double widen = 1.0 + 4.0 * std::numeric_limits<double>::epsilon();
    for (int k = 0; k < 3; ++k) {
      if (d[k] == 0) {
        if (!(lo_[k] <= o[k] && o[k] <= hi_[k])) return false;
        continue;
      }
      double tn = (lo_[k] - o[k]) * inv[k];
      double tf = (hi_[k] - o[k]) * inv[k];
      if (tn > tf) std::swap(tn, tf);
      tf *= tf > 0 ? widen : 1.0 / widen;
      tn *= tn > 0 ? 1.0 / widen : widen;
      t0 = tn > t0 ? tn : t0;
      t1 = tf < t1 ? tf : t1;
    }
    return t0 <= t1;
  }

  template <bool Any, class Counts>
  void traverse(const ray& r, Counts& c, closest_hit& best) const {
    if (mailbox_)
      traverse<Any, true>(r, c, best);
    else
      traverse<Any, false>(r, c, best);
  }

  template <bool Any, bool Mail, class Counts>
  void traverse(const ray& r, Counts& c, closest_hit& best) const {
    if (nodes_.empty() || box_.empty()) return;
    // Plain arrays: glm's operator[] is a switch.
    const double o[3] = {r.origin.x, r.origin.y, r.origin.z};
    const double d[3] = {r.dir.x, r.dir.y, r.dir.z};
    const double inv[3] = {1.0 / d[0], 1.0 / d[1], 1.0 / d[2]};
    double tmin = r.tmin, tmax = r.tmax;
    if (!clip_root(o, d, inv, tmin, tmax)) return;
    // Rounding bounds of tmin and tmax: 0 for the root's clip (widened already), a plane's slack
    // once that plane has cut the interval, since its tplane may be off by that much.
    double emin = 0, emax = 0;
    const scene::prepared_scene& s = *keep_;
    const scene::prepared_scene::ray_setup rs = s.setup(r);
    const detail::kd_node* nodes = nodes_.data();
    const std::uint32_t* refs = refs_.data();
    ray q = r;  // [r.tmin, best hit so far]
    stack_entry stack[stack_size];
    constexpr double slack_ulps = 8.0 * std::numeric_limits<double>::epsilon();
    constexpr double slack_limit = std::numeric_limits<double>::max();
    // A plane's slack, slack_ulps·(|split| + |o_k|)·|inv_k|, bounded once per query by the
    // largest |split| on axis k, that of the scene box's farther face.
    double slack_k[3];
    for (int k = 0; k < 3; ++k)
      slack_k[k] = slack_ulps * (abs_box_[k] + std::abs(o[k])) * std::abs(inv[k]);
    int sp = 0;
    std::uint32_t node = 0;
    // The query's own mailbox (mb=1): the last object tested in each of its slots, by id.
    constexpr std::uint32_t slots = Mail ? 16 : 1;
    [[maybe_unused]] std::uint32_t mail[slots];
    scene::hit h;  // written by successful tests only
    if constexpr (Mail)
      for (std::uint32_t& m : mail) m = no_object;
    for (;;) {
      const detail::kd_node* nd = nodes + node;
      while (!nd->leaf()) {
        c.inner();
        const int k = nd->axis();
        const double split = nd->split;
        const std::uint32_t left = node + 1, right = nd->right();
        if (RAYPROBE_UNLIKELY(d[k] == 0)) {
          // Parallel to the plane: the origin's side, or both sides when in the plane.
          if (o[k] < split) {
            node = left;
          } else if (o[k] > split) {
            node = right;
          } else {
            stack[sp++] = {right, tmin, tmax, emin, emax};
            node = left;
          }
        } else {
          const double tplane = (split - o[k]) * inv[k];
          // The near child holds the ray for t < tplane: the left one when d > 0.
          const bool left_first = d[k] > 0;
          const std::uint32_t first = left_first ? left : right;
          const std::uint32_t second = left_first ? right : left;
          // A plane within a few ulps of position beyond either end of the interval still
          // takes both children: a ray through a leaf's edge or corner (a shared vertex on a
          // perfect split) meets that leaf at a single t, and an exact test may place the hit
          // an ulp outside the object's box, which the rounding of tplane would otherwise skip.
          // (A NaN slack, from an infinite inv, takes both children too.)
          // The interval's ends carry the rounding of the planes that set them (another axis,
          // whose slack may be far larger): a ray through a corner of two planes compares two
          // tplanes, each off by its own slack.
          const double slack = slack_k[k];
          if (tplane > tmax + (slack + emax)) {
            node = first;
          } else if (tplane < tmin - (slack + emin)) {
            node = second;
          } else {
            const double e = slack <= slack_limit ? slack : 0;  // not a NaN or inf slack
            stack[sp++] = {second, tplane, tmax, e, emax};
            node = first;
            tmax = tplane;
            emax = e;
          }
        }
        nd = nodes + node;
      }
      const std::uint32_t count = nd->count();
      c.leaf(count);
      const std::uint32_t* ids = refs + nd->first;
      for (std::uint32_t j = 0; j < count; ++j) {
        const std::uint32_t id = ids[j];
        if constexpr (Mail) {
          // Tested before in this query: the answer cannot have changed (tmax only shrinks).
          if (mail[id & (slots - 1)] == id) continue;
          mail[id & (slots - 1)] = id;
        }
        if constexpr (Any) {
          const bool ok = s.occludes(id, r, rs);
          c.test(ok);
          if (ok) {
            best.id = id;
            return;
          }
        } else {
          const bool ok = s.intersect(id, q, rs, h);
          c.test(ok);
          if (ok && (h.t < q.tmax || !best.found() || id < best.id)) {
            best.id = id;
            best.hit = h;
            q.tmax = h.t;
          }
        }
      }
      // Next: the nearest pushed node that can still hold a nearer hit.
      for (;;) {
        if (sp == 0) return;
        const stack_entry& e = stack[--sp];
        if (e.tmin > q.tmax) continue;
        node = e.node;
        tmin = e.tmin;
        emin = e.emin;
        tmax = e.tmax;
        emax = e.emax;
        if (q.tmax <
            tmax) {  // a hit's distance, exact: the cell beyond it cannot hold a nearer one
          tmax = q.tmax;
          emax = 0;
        }
        break;
      }
    }
  }

  std::shared_ptr<const scene::prepared_scene> keep_;
  detail::kd_params params_;
  detail::kd_nodes nodes_;  ///< in the build's allocator: huge pages for a large tree
  detail::kd_ids refs_;
  scene::aabb box_;
  double lo_[3] = {0, 0, 0}, hi_[3] = {0, 0, 0};
  double abs_box_[3] = {0, 0, 0};  ///< the largest |coordinate| of the scene box per axis
  rayprobe::census census_;
  std::string name_;
  int depth_ = 0;
  bool mailbox_ = false;
};

}  // namespace rayprobe::rsa
