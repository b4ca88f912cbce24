#pragma once
/// \file rsa/leaf_tests.hpp
/// The tests of a leaf's objects, counted (c.leaf, then c.test per object): for a closest-hit
/// query, whose interval shrinks to each nearer hit (of equal distances the lower id wins), and
/// for an any-hit query, which ends at the first object met. Shared by the BVH (rsa/bvh.hpp) and
/// the BVH the Embree adapter's builder makes.

#include <cstdint>

#include "../probe/config.hpp"
#include "../scene/prepared.hpp"
#include "shooter.hpp"

namespace rayprobe::rsa {

/// Tests the objects ids[0, count) for the closest hit within [q.tmin, q.tmax]; q.tmax shrinks
/// to it. rs is the query's ray set-up (prepared_scene::setup). True when best changed.
template <class Counts>
RAYPROBE_ALWAYS_INLINE bool closest_in_leaf(const scene::prepared_scene& s,
                                            const std::uint32_t* ids, std::uint32_t count, ray& q,
                                            const scene::prepared_scene::ray_setup& rs,
                                            closest_hit& best, Counts& c) {
  c.leaf(count);
  bool changed = false;
  for (std::uint32_t i = 0; i < count; ++i) {
    const std::uint32_t id = ids[i];
    scene::hit h;
    const bool ok = s.intersect(id, q, rs, h);
    c.test(ok);
    if (ok && (!best.found() || h.t < best.hit.t || (h.t == best.hit.t && id < best.id))) {
      best.id = id;
      best.hit = h;
      q.tmax = h.t;
      changed = true;
    }
  }
  return changed;
}

/// Tests the objects ids[0, count) for any hit within [r.tmin, r.tmax]: the first met, or
/// no_object. rs is the query's ray set-up.
template <class Counts>
RAYPROBE_ALWAYS_INLINE std::uint32_t any_in_leaf(const scene::prepared_scene& s,
                                                 const std::uint32_t* ids, std::uint32_t count,
                                                 const ray& r,
                                                 const scene::prepared_scene::ray_setup& rs,
                                                 Counts& c) {
  c.leaf(count);
  for (std::uint32_t i = 0; i < count; ++i) {
    const bool ok = s.occludes(ids[i], r, rs);
    c.test(ok);
    if (ok) return ids[i];
  }
  return no_object;
}

}  // namespace rayprobe::rsa
