#pragma once
/// \file embree/detail/query.hpp
/// What the Embree modes share: the per-query context handed through Embree to our callbacks,
/// rays converted to Embree's floats, and the user-geometry callbacks that call our exact tests.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>

#include <embree3/rtcore.h>

#include <rayprobe/probe/counters.hpp>
#include <rayprobe/probe/error.hpp>
#include <rayprobe/rsa/bvh_node.hpp>
#include <rayprobe/rsa/shooter.hpp>
#include <rayprobe/scene/aabb.hpp>
#include <rayprobe/scene/prepared.hpp>

namespace rayprobe::embree::detail {

using rsa::closest_hit;
using rsa::no_object;
using scene::ray;

/// Embree's ray parameter t' = (t − shift)·scale of the double ray's distance t; identity for
/// a ray given to Embree as it is (see to_embree).
struct ray_map {
  double shift = 0, scale = 1;
  /// The ray's own distances are too coarse (far origins) to map a hit to Embree's t' and back
  /// within the padding: the user callbacks then neither cap their tests by Embree's tfar nor
  /// lower it, and Embree traverses the whole clipped interval.
  bool coarse = false;
  /// The double ray's distance of Embree's parameter tp.
  double ray_t(float tp) const { return shift + static_cast<double>(tp) / scale; }
  /// Embree's parameter of the double ray's distance t, rounded up to a float.
  float embree_t_up(double t) const { return rsa::round_up((t - shift) * scale); }
};

/// The context of one query: Embree's context first (Embree hands its address to every
/// callback), then the double-precision ray, the best exact hit so far, the occluder found and
/// where tests are counted (null: not counted).
struct query_context {
  RTCIntersectContext embree;
  const ray* r = nullptr;
  closest_hit best;
  std::uint32_t any = no_object;
  rayprobe::query_counts* counts = nullptr;
  ray_map map;  ///< how Embree's parameter maps to the ray's distance (to_embree)
};
static_assert(offsetof(query_context, embree) == 0, "Embree's context must come first");

/// The query context of an Embree callback.
inline query_context& context_of(RTCIntersectContext* c) {
  return *reinterpret_cast<query_context*>(c);
}

/// Rays no object test can hit (a non-finite component, or an empty interval).
inline bool unusable(const ray& r) {
  const double s = r.origin.x + r.origin.y + r.origin.z + r.dir.x + r.dir.y + r.dir.z;
  return !(s - s == 0) || !(r.tmin <= r.tmax);
}

/// Largest ray component Embree's traversal takes: it asserts, and aborts the program, on one
/// beyond its FLT_LARGE (1.844e18 in float).
inline constexpr double largest_component = 1.8e18;

/// Refuses, with an error instead of Embree's abort, a ray with a component beyond
/// largest_component (the ray is finite).
inline void check_range(const scene::vec3& origin, const scene::vec3& dir) {
  for (int k = 0; k < 3; ++k)
    if (!(std::fabs(origin[k]) <= largest_component) || !(std::fabs(dir[k]) <= largest_component))
      RAYPROBE_THROW(usage_error("rayprobe.embree",
                                 "a ray with a component beyond 1.8e18 (origin " +
                                     std::to_string(origin[k]) + ", direction " +
                                     std::to_string(dir[k]) + " on axis " + std::to_string(k) +
                                     "): Embree's float traversal cannot take it"));
}

/// A scene's size for the adapter's tolerances: its diagonal, or its largest coordinate when it
/// lies far from the origin (0 for an empty scene).
inline double scene_size(const scene::prepared_scene& s) {
  const scene::aabb& b = s.scene_bounds();
  if (b.empty()) return 0;
  double m = b.diagonal();
  for (int i = 0; i < 3; ++i) m = std::max({m, std::abs(b.lo[i]), std::abs(b.hi[i])});
  return m;
}

/// The box padding for user geometry over a scene: 1e-5 of its size (scene_size), far above the
/// float rounding of a ray that crosses it (about 1e-7 of the same size).
inline double user_padding(const scene::prepared_scene& s) { return 1e-5 * scene_size(s); }

/// What a scene's queries are converted against: its box grown by the user boxes' padding, and
/// the origin magnitude beyond which a ray is moved to the box before Embree gets it.
struct ray_frame {
  scene::aabb box;  ///< the scene's bounds grown by `pad` (every object's box lies inside)
  double pad = 0;   ///< the user boxes' padding (user_padding)
  double far = 0;   ///< origins with a larger coordinate are moved (1e3 × the scene's size)
};

/// The frame of a prepared scene (its user boxes padded by user_padding).
inline ray_frame make_frame(const scene::prepared_scene& s) {
  ray_frame f;
  f.box = s.scene_bounds();
  if (f.box.empty()) return f;
  f.pad = user_padding(s);
  f.far = 1e3 * scene_size(s);
  for (int i = 0; i < 3; ++i) {
    f.box.lo[i] -= f.pad;
    f.box.hi[i] += f.pad;
  }
  return f;
}

/// A query as Embree gets it.
struct embree_ray {
  RTCRay ray;
  bool none = false;  ///< the ray misses the scene's box: no hit, Embree need not be asked
  ray_map map;        ///< Embree's parameter against the ray's distance
};

/// a·b − c·d with one rounding's error (Kahan's algorithm with fused multiply-adds).
inline double difference_of_products(double a, double b, double c, double d) {
  const double w = c * d;
  const double e = std::fma(-c, d, w);
  const double f = std::fma(a, b, -w);
  return f + e;
}

/// The ray in Embree's floats, the interval rounded outward (Embree's hits are then filtered by
/// nothing else: a black box answers for its own interval).
///
/// Embree takes only tnear ≥ 0 and works in floats, so a ray with a negative tmin, an origin
/// beyond frame.far, or a direction whose length is far from 1 (a float would lose it or its
/// precision) is moved first. Its line is written anew from a point p and the unit direction: p
/// is the point where the line crosses the plane through the box's centre across the
/// direction's largest axis, computed without the cancellation of o + t·d (p_j = o_j + (c_i −
/// o_i)·d_j/d_i with the 2×2 determinant o_j·d_i − o_i·d_j by Kahan's algorithm), or the origin
/// when that point's distance overflows. That line is clipped to the frame's
/// box and to the ray's [tmin, tmax]; Embree's origin is where it enters, less half the padding,
/// and its parameter the distance from there, t' = (t − shift)·scale. The double ray itself is
/// left as it was for the exact tests. A ray whose line misses the box is answered "no hit"
/// without Embree. Refuses (usage_error) what Embree still could not take: a component beyond
/// largest_component, which only a scene that far from the origin leaves.
inline embree_ray to_embree(const ray& r, const ray_frame& frame) {
  embree_ray q;
  RTCRay& e = q.ray;
  e.time = 0;
  e.mask = 0xFFFFFFFFu;
  e.id = 0;
  e.flags = 0;
  const double len2 = glm::dot(r.dir, r.dir);
  const bool origin_near =
      std::max({std::fabs(r.origin.x), std::fabs(r.origin.y), std::fabs(r.origin.z)}) <= frame.far;
  const bool plain = r.tmin >= 0 && len2 >= 1e-12 && len2 <= 1e12 && origin_near;
  if (plain) {
    check_range(r.origin, r.dir);
    e.org_x = static_cast<float>(r.origin.x);
    e.org_y = static_cast<float>(r.origin.y);
    e.org_z = static_cast<float>(r.origin.z);
    e.dir_x = static_cast<float>(r.dir.x);
    e.dir_y = static_cast<float>(r.dir.y);
    e.dir_z = static_cast<float>(r.dir.z);
    e.tnear = std::max(0.0f, rsa::round_down(r.tmin));
    e.tfar =
        rsa::round_up(std::min(r.tmax, static_cast<double>(std::numeric_limits<float>::max())));
    if (r.tmax == scene::infinity) e.tfar = std::numeric_limits<float>::infinity();
    return q;
  }
  q.none = true;
  if (frame.box.empty()) return q;
  // The direction scaled to a largest component of ±1 (no overflow or underflow), its length,
  // and the unit direction.
  int i = 0;
  for (int k = 1; k < 3; ++k)
    if (std::fabs(r.dir[k]) > std::fabs(r.dir[i])) i = k;
  const double m = std::fabs(r.dir[i]);
  if (!(m > 0)) return q;            // a zero direction meets nothing
  const scene::vec3 dn = r.dir / m;  // dn[i] = ±1
  const double ln = std::sqrt(glm::dot(dn, dn));
  const scene::vec3 unit = dn / ln;
  const double len = m * ln;
  if (!(len > 0) || !std::isfinite(len)) return q;  // no finite distance along it
  // p, a point of the line near the box at the ray's distance t_p: the line's point in the plane
  // x_i = c_i through the box's centre; or the origin itself, when it is near the box and that
  // point's distance is beyond double's range (a direction so small that the centre is farther
  // than 1.8e308, while hits nearer the origin are not).
  const double c = 0.5 * (frame.box.lo[i] + frame.box.hi[i]);
  double t_p = (c - r.origin[i]) / r.dir[i];  // relative accuracy
  const bool near = !std::isfinite(t_p) && origin_near;
  scene::vec3 p = r.origin;
  if (near) {
    t_p = 0;
  } else {
    p[i] = c;
    for (int j = 0; j < 3; ++j)
      if (j != i)
        p[j] = dn[i] * (difference_of_products(r.origin[j], dn[i], r.origin[i], dn[j]) + c * dn[j]);
  }
  if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) || !std::isfinite(t_p))
    return q;
  // Clip the line (p, unit) to the box, then to the ray's interval in the same parameter.
  ray local;
  local.origin = p;
  local.dir = unit;
  local.tmin = -scene::infinity;
  local.tmax = scene::infinity;
  double s0 = 0, s1 = 0;
  if (!scene::clip(frame.box, local, s0, s1)) return q;
  const double s_lo = r.tmin == -scene::infinity ? -scene::infinity : (r.tmin - t_p) * len;
  const double s_hi = r.tmax == scene::infinity ? scene::infinity : (r.tmax - t_p) * len;
  s0 = std::max(s0, s_lo);
  s1 = std::min(s1, s_hi);
  // Hits whose distance would be beyond double's range are none (as for the exact tests).
  if (len < 1)
    s1 = std::min(s1, std::numeric_limits<double>::max() * len * (1 - 1e-12) - t_p * len);
  if (!(s0 <= s1)) return q;
  // Embree's origin: where the line enters, less half the padding for the rounding of a moved
  // point; an origin near the box that the interval starts at is not moved (its distance from
  // the entry may not be representable as a shift).
  const double start = near && s0 >= 0 && s0 - 0.5 * frame.pad < 0 ? 0.0 : s0 - 0.5 * frame.pad;
  const scene::vec3 o = p + start * unit;
  check_range(o, unit);
  q.none = false;
  q.map.shift = t_p + start / len;
  q.map.scale = len;
  // Distances near the ray's t are spaced by its ulp; coarser than a tenth of the padding, the
  // mapping of hits to t' cannot be trusted.
  const double ulp = std::ldexp(std::numeric_limits<double>::epsilon(),
                                std::ilogb(std::fabs(q.map.shift) + 1e-300));
  q.map.coarse = !(4 * ulp * len <= 0.1 * frame.pad);
  e.org_x = static_cast<float>(o.x);
  e.org_y = static_cast<float>(o.y);
  e.org_z = static_cast<float>(o.z);
  e.dir_x = static_cast<float>(unit.x);
  e.dir_y = static_cast<float>(unit.y);
  e.dir_z = static_cast<float>(unit.z);
  e.tnear = std::max(0.0f, rsa::round_down(s0 - start));
  e.tfar = rsa::round_up(s1 - start);
  return q;
}

/// Primitives of one Embree user geometry: primitive i is our object ids[i] (ids null: i).
/// Boxes are grown by `pad` on every side, since Embree traverses with the ray rounded to floats.
struct user_primitives {
  const scene::prepared_scene* scene = nullptr;
  const std::uint32_t* ids = nullptr;
  double pad = 0;
  std::uint32_t object(unsigned prim) const { return ids ? ids[prim] : prim; }
};

/// Embree bounds callback: the object's box, grown and rounded outward to floats.
inline void user_bounds(const RTCBoundsFunctionArguments* a) {
  const auto& u = *static_cast<const user_primitives*>(a->geometryUserPtr);
  const scene::aabb& b = u.scene->bounds(u.object(a->primID));
  a->bounds_o->lower_x = rsa::round_down(b.lo.x - u.pad);
  a->bounds_o->lower_y = rsa::round_down(b.lo.y - u.pad);
  a->bounds_o->lower_z = rsa::round_down(b.lo.z - u.pad);
  a->bounds_o->upper_x = rsa::round_up(b.hi.x + u.pad);
  a->bounds_o->upper_y = rsa::round_up(b.hi.y + u.pad);
  a->bounds_o->upper_z = rsa::round_up(b.hi.z + u.pad);
}

/// Embree intersect callback: our exact test on the double ray, up to the nearer of the best
/// exact hit and Embree's current tfar (a float hit of native geometry); a nearer hit (or one at
/// the same distance with a lower id) becomes the best, and Embree's tfar its distance rounded up.
inline void user_intersect(const RTCIntersectFunctionNArguments* a) {
  if (!a->valid[0]) return;
  const auto& u = *static_cast<const user_primitives*>(a->geometryUserPtr);
  query_context& q = context_of(a->context);
  const std::uint32_t id = u.object(a->primID);
  RTCRayN* er = RTCRayHitN_RayN(a->rayhit, a->N);
  ray r = *q.r;
  if (q.best.found()) r.tmax = std::min(r.tmax, q.best.hit.t);
  if (!q.map.coarse) r.tmax = std::min(r.tmax, q.map.ray_t(RTCRayN_tfar(er, a->N, 0)));
  scene::hit h;
  const bool ok = u.scene->intersect(id, r, h);
  if (q.counts) q.counts->test(ok);
  if (!ok) return;
  if (q.best.found() && !(h.t < q.best.hit.t || (h.t == q.best.hit.t && id < q.best.id))) return;
  q.best.id = id;
  q.best.hit = h;
  if (!q.map.coarse)
    RTCRayN_tfar(er, a->N, 0) = std::min(RTCRayN_tfar(er, a->N, 0), q.map.embree_t_up(h.t));
  RTCHitN* eh = RTCRayHitN_HitN(a->rayhit, a->N);
  RTCHitN_Ng_x(eh, a->N, 0) = static_cast<float>(h.geometric_normal.x);
  RTCHitN_Ng_y(eh, a->N, 0) = static_cast<float>(h.geometric_normal.y);
  RTCHitN_Ng_z(eh, a->N, 0) = static_cast<float>(h.geometric_normal.z);
  RTCHitN_u(eh, a->N, 0) = 0;
  RTCHitN_v(eh, a->N, 0) = 0;
  RTCHitN_primID(eh, a->N, 0) = a->primID;
  RTCHitN_geomID(eh, a->N, 0) = a->geomID;
  RTCHitN_instID(eh, a->N, 0, 0) = RTC_INVALID_GEOMETRY_ID;
}

/// Embree occluded callback: our exact any-hit test on the double ray; a hit ends the query
/// (tfar = -inf, Embree's convention) and names the occluder.
inline void user_occluded(const RTCOccludedFunctionNArguments* a) {
  if (!a->valid[0]) return;
  const auto& u = *static_cast<const user_primitives*>(a->geometryUserPtr);
  query_context& q = context_of(a->context);
  const std::uint32_t id = u.object(a->primID);
  const bool ok = u.scene->occludes(id, *q.r);
  if (q.counts) q.counts->test(ok);
  if (!ok) return;
  q.any = id;
  RTCRayN_tfar(a->ray, a->N, 0) = -std::numeric_limits<float>::infinity();
}

}  // namespace rayprobe::embree::detail
