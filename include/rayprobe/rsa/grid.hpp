#pragma once
/// \file rsa/grid.hpp
/// The uniform grid RSA: the scene box divided into equal cells, each cell listing the objects
/// whose surface meets it (by the rule below), traversed cell by cell along the ray by the 3D-DDA
/// of J. Amanatides and A. Woo, "A fast voxel traversal algorithm for ray tracing", Eurographics
/// '87.
///
/// Settings: `rule` = regular | woo | klimaszewski (default woo; see
/// rsa/detail/grid_resolution.hpp), `D` = cells per object (default 1, the reference setting),
/// `mailbox` = 0 | 1 (default 0, as in the method's reference measurements; 1 skips an object
/// already tested for the same ray, and a skip is not a test), `overlap` = exact | box (which
/// cells reference an object: those its surface meets, scene/overlap.hpp, or those its bounding
/// box meets). Exact overlap needs the objects' shapes, which a prepared scene does not keep:
/// built from the prepared scene alone the grid can only use `box`, its default then.
///
/// Which cells reference an object (overlap=exact). Each point of the grid's box belongs to one
/// cell: along each axis the cell k with plane k <= x < plane k + 1 (the last cell also holds its
/// upper plane), which is also the cell the traversal puts a ray lying in a cell plane in
/// (detail::grid_frame::index). A polygon (triangle, polygon, patch) is referenced by the cells
/// its points belong to: by every cell it meets, except a cell it meets only in the cell's upper
/// face on a plane inside the box (a vertex, an edge or the whole polygon lying in that face),
/// whose points belong to the next cell. So a triangle with a vertex or edge exactly on a cell
/// plane is in the cells its area is in, and in the cells above the plane that hold the vertex
/// or edge; a polygon lying in a cell plane is in the cells above it (in the last cells for the
/// box's upper face). A ray crossing a plane visits the cells on both sides, and a ray lying in
/// it the cells above, so any ray that meets the object on the plane visits a cell holding it;
/// only a ray crossing a cell edge or corner exactly, in an order of the planes that passes by
/// the cell holding a touching vertex or edge, can pass an object it meets there, and then only
/// an object it merely touches (moved by any amount to one side it would miss). A polygon that
/// misses the cell but passes within the cells' growth (below) is kept, as a margin for rounding.
/// Spheres and cones are in every cell their surface meets, touching or not.
///
/// A grid has no generic nodes and one elementary node per cell: entering a cell is one step
/// (c.leaf with the cell's reference count). Closest hit tests every object of a cell with the
/// current best distance as tmax and stops after the first cell whose exit distance is at least
/// the best distance; any-hit stops at the first occluder. Cells are grown by 1e-9 of the scene's
/// size when objects are assigned, so that rounding in the traversal never skips an object.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

// settings.hpp first: it names rayprobe::detail as `detail`, which must not yet find rsa::detail.
#include "settings.hpp"
#include "shooter.hpp"

#include "../probe/census.hpp"
#include "../probe/counters.hpp"
#include "../probe/error.hpp"
#include "../scene/aabb.hpp"
#include "../scene/overlap.hpp"
#include "../scene/prepared.hpp"
#include "../scene/scene.hpp"
#include "detail/grid_cells.hpp"
#include "detail/grid_mailbox.hpp"
#include "grid_resolution.hpp"

namespace rayprobe::rsa {

/// The uniform grid RSA (see the file comment for its settings).
class grid {
 public:
  /// Over a prepared scene alone: cells reference objects by bounding box (overlap=box).
  explicit grid(std::shared_ptr<const scene::prepared_scene> s, const settings& set = {})
      : grid(std::move(s), nullptr, set) {}
  /// Over a prepared scene and the scene it was prepared from (same objects in the same order):
  /// cells reference objects by exact overlap unless overlap=box is set.
  grid(std::shared_ptr<const scene::prepared_scene> s, const scene::scene& source,
       const settings& set = {})
      : grid(std::move(s), &source, set) {}

  /// Nearest hit in [r.tmin, r.tmax]; of equal distances the lower id.
  template <class Counts>
  closest_hit closest(const ray& r, Counts& c) const {
    closest_hit best;
    ray q = r;
    detail::mailbox* mb = mailbox_ ? &begin_query() : nullptr;
    const scene::prepared_scene::ray_setup rs = scene_->setup(r);
    traverse(r, [&](std::uint64_t cell, double t_exit) {
      const std::uint32_t first = cells_.offsets[cell], last = cells_.offsets[cell + 1];
      c.leaf(last - first);
      for (std::uint32_t k = first; k < last; ++k) {
        const std::uint32_t id = cells_.refs[k];
        if (mb && !mb->first_visit(id)) continue;
        scene::hit h;
        const bool ok = scene_->intersect(id, q, rs, h);
        c.test(ok);
        if (ok && (h.t < q.tmax || id < best.id)) {
          best.id = id;
          best.hit = h;
          q.tmax = h.t;
        }
      }
      // Nothing in a later cell can be nearer than a hit at or before this cell's exit.
      return q.tmax <= t_exit;
    });
    return best;
  }

  /// An object meeting the ray in [r.tmin, r.tmax] (the first found along the ray), or
  /// no_object.
  template <class Counts>
  std::uint32_t occluded(const ray& r, Counts& c) const {
    std::uint32_t found = no_object;
    detail::mailbox* mb = mailbox_ ? &begin_query() : nullptr;
    const scene::prepared_scene::ray_setup rs = scene_->setup(r);
    traverse(r, [&](std::uint64_t cell, double) {
      const std::uint32_t first = cells_.offsets[cell], last = cells_.offsets[cell + 1];
      c.leaf(last - first);
      for (std::uint32_t k = first; k < last; ++k) {
        const std::uint32_t id = cells_.refs[k];
        if (mb && !mb->first_visit(id)) continue;
        const bool ok = scene_->occludes(id, r, rs);
        c.test(ok);
        if (ok) {
          found = id;
          return true;
        }
      }
      return false;
    });
    return found;
  }

  /// NG 0, NE cells, NEE empty cells, NER references.
  rayprobe::census census() const {
    rayprobe::census c;
    const std::uint64_t n = cell_count();
    for (std::uint64_t i = 0; i < n; ++i)
      c.add_elementary(cells_.offsets[i + 1] - cells_.offsets[i]);
    return c;
  }
  /// With every setting, e.g. "grid:rule=woo,D=1,mailbox=0,overlap=exact".
  std::string name() const { return name_; }

  /// Cells along x, y, z.
  const std::array<std::uint32_t, 3>& resolution() const { return frame_.n; }
  /// Number of cells.
  std::uint64_t cell_count() const {
    return std::uint64_t{frame_.n[0]} * frame_.n[1] * frame_.n[2];
  }
  /// The box the cells divide (the scene box, padded on flat axes, grown for woo's cubes).
  scene::aabb bounds() const { return box_; }
  /// Object ids of cell (x, y, z), ascending.
  std::vector<std::uint32_t> objects_in(std::uint32_t x, std::uint32_t y, std::uint32_t z) const {
    const std::uint64_t c = (std::uint64_t{z} * frame_.n[1] + y) * frame_.n[0] + x;
    return {cells_.refs.begin() + cells_.offsets[c], cells_.refs.begin() + cells_.offsets[c + 1]};
  }
  /// The resolution rule used.
  grid_rule rule() const { return rule_; }
  /// Whether exact overlap decided the cells' references.
  bool exact_overlap() const { return exact_; }
  /// The prepared scene.
  const scene::prepared_scene& scene() const { return *scene_; }

 private:
  grid(std::shared_ptr<const scene::prepared_scene> s, const scene::scene* source,
       const settings& set);

  detail::mailbox& begin_query() const {
    detail::mailbox& m = detail::thread_mailbox(mailbox_key_, scene_->size());
    m.begin();
    return m;
  }

  /// Walks the cells the ray crosses within [tmin, tmax] in order, calling
  /// visit(cell, t_exit) for each (t_exit: where the ray leaves it) until visit returns true.
  template <class Visit>
  RAYPROBE_ALWAYS_INLINE void traverse(const ray& r, Visit&& visit) const;

  std::shared_ptr<const scene::prepared_scene> keep_;
  const scene::prepared_scene* scene_ = nullptr;
  grid_rule rule_ = grid_rule::woo;
  bool mailbox_ = false;
  bool exact_ = false;
  std::uint64_t mailbox_key_ = 0;
  scene::aabb box_;
  detail::grid_frame frame_;
  detail::grid_cells cells_;
  std::string name_;
};

inline grid::grid(std::shared_ptr<const scene::prepared_scene> s, const scene::scene* source,
                  const settings& set)
    : keep_(std::move(s)), scene_(keep_.get()) {
  if (!scene_) RAYPROBE_THROW(usage_error("rayprobe.rsa", "grid: no prepared scene given"));
  const std::string rule = set.get_choice("rule", {"regular", "woo", "klimaszewski"}, "woo");
  rule_ = rule == "regular" ? grid_rule::regular
          : rule == "woo"   ? grid_rule::woo
                            : grid_rule::klimaszewski;
  const double density = set.get_double("D", 1.0, 1e-6, 1e6);
  mailbox_ = set.get_int("mailbox", 0, 0, 1) != 0;
  const std::string overlap = set.get_choice("overlap", {"exact", "box"}, source ? "exact" : "box");
  exact_ = overlap == "exact";
  if (exact_ && !source)
    set.fail("overlap=exact needs the source scene (build the grid from the scene as well)");
  set.check_unused();
  name_ = set.canonical("grid");
  if (source && source->objects.size() != scene_->size())
    RAYPROBE_THROW(usage_error(
        "rayprobe.rsa", "grid: the source scene has " + std::to_string(source->objects.size()) +
                            " objects, the prepared scene " + std::to_string(scene_->size())));
  mailbox_key_ = detail::next_mailbox_key();

  const auto n = static_cast<std::uint32_t>(scene_->size());
  const rsa::grid_layout layout = rsa::resolve_layout(
      rule_, density, scene_->scene_bounds(), n,
      rule_ == grid_rule::klimaszewski ? rsa::typical_extent(*scene_) : scene::vec3(0));
  box_ = layout.box;
  frame_ = detail::grid_frame(layout);
  const scene::vec3 size =
      box_.empty() ? scene::vec3(0) : glm::max(glm::abs(box_.lo), glm::abs(box_.hi));
  const double eps = 1e-9 * std::max(box_.diagonal(), std::max(size.x, std::max(size.y, size.z)));
  if (exact_) {
    auto test = [source](std::uint32_t id, const scene::aabb& grown, const scene::aabb& cell,
                         unsigned upper) {
      const scene::shape& g = source->objects[id].geometry;
      return scene::overlaps(g, grown) && !scene::touches_only_faces(g, cell, upper);
    };
    cells_ = detail::build_cells(frame_, *scene_, eps, &test);
  } else {
    using no_test = bool (*)(std::uint32_t, const scene::aabb&, const scene::aabb&, unsigned);
    cells_ = detail::build_cells<no_test>(frame_, *scene_, eps, nullptr);
  }
}

template <class Visit>
RAYPROBE_ALWAYS_INLINE void grid::traverse(const ray& r_in, Visit&& visit) const {
  if (!scene::finite_ray(r_in)) return;
  // A direction too small (or too large) to invert is scaled by a power of two, which is exact:
  // the ray crosses the same cells, and its parameters scale back by the same power. Without it
  // a subnormal direction counts as parallel to every plane and never leaves its first cell.
  // (ldexp, since the power itself may lie beyond double's range.)
  const double m = std::max({std::abs(r_in.dir.x), std::abs(r_in.dir.y), std::abs(r_in.dir.z)});
  int k = 0;  // the ray's direction times 2^k
  if (m != 0 && (m < 0x1p-500 || m > 0x1p500)) k = -std::ilogb(m);
  ray r = r_in;
  if (k != 0) {
    for (int i = 0; i < 3; ++i) r.dir[i] = std::ldexp(r_in.dir[i], k);
    r.tmin = std::ldexp(r_in.tmin, -k);
    r.tmax = std::ldexp(r_in.tmax, -k);
  }
  double t0, t1;
  if (!scene::clip(box_, r, t0, t1)) return;
  std::uint32_t idx[3];
  int step[3];
  double inv[3], next[3];
  std::int64_t stride[3] = {1, std::int64_t{frame_.n[0]},
                            std::int64_t{frame_.n[0]} * std::int64_t{frame_.n[1]}};
  std::uint64_t cell = 0;
  for (int i = 0; i < 3; ++i) {
    const double d = r.dir[i];
    inv[i] = 1.0 / d;
    // A component too small to invert moves the ray by nothing measurable: parallel.
    const bool moves = d != 0 && std::abs(inv[i]) <= std::numeric_limits<double>::max();
    const double p = moves ? r.origin[i] + t0 * d : r.origin[i];
    idx[i] = frame_.index(i, p);
    cell += idx[i] * stride[i];
    if (!moves) {
      step[i] = 0;
      next[i] = scene::infinity;
    } else if (d > 0) {
      step[i] = 1;
      next[i] = (frame_.plane(i, idx[i] + 1) - r.origin[i]) * inv[i];
    } else {
      step[i] = -1;
      next[i] = (frame_.plane(i, idx[i]) - r.origin[i]) * inv[i];
    }
  }
  for (;;) {
    const int a = next[0] <= next[1] ? (next[0] <= next[2] ? 0 : 2) : (next[1] <= next[2] ? 1 : 2);
    const double t_exit = next[a];
    if (visit(cell, k ? std::ldexp(t_exit, k) : t_exit)) return;  // in the caller's parameter
    if (t_exit >= t1) return;
    if (step[a] > 0) {
      if (++idx[a] >= frame_.n[a]) return;
      cell += stride[a];
      next[a] = (frame_.plane(a, idx[a] + 1) - r.origin[a]) * inv[a];
    } else {
      if (idx[a] == 0) return;
      --idx[a];
      cell -= stride[a];
      next[a] = (frame_.plane(a, idx[a]) - r.origin[a]) * inv[a];
    }
  }
}

}  // namespace rayprobe::rsa
