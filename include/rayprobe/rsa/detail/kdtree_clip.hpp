#pragma once
/// \file rsa/detail/kdtree_clip.hpp
/// The extent of a sphere or a cone inside a kd-tree node ("split clipping" for the curved
/// kinds; polygons are clipped by scene::clipped_bounds).
///
/// A sphere: the box of the solid ball cut by the node's box, exact but for rounding, which is
/// taken outwards. On axis k the ball meets the box's slab at x_k = t when the nearest point of
/// the box's cross-section is within sqrt(r² − (t − c_k)²) of the centre, so the ball's part in
/// the box spans c_k ± sqrt(r² − d²) there, d the distance from the centre to the box on the two
/// other axes. A cone: nothing when its open surface cannot meet the node's box (scene::overlaps,
/// conservative) grown by `grow`; else the box of the part of it whose axis can reach the node.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>

#include "../../scene/aabb.hpp"
#include "../../scene/clip.hpp"
#include "../../scene/overlap.hpp"
#include "../../scene/scene.hpp"

namespace rayprobe::rsa::detail {

/// The source shape of object id, or nullptr when it is not known.
using kd_shape_source = std::function<const scene::shape*(std::uint32_t)>;

/// Box of the solid ball (c, r) inside box b, within b and widened by a few ulps for rounding;
/// empty when the ball misses b.
inline scene::aabb kd_ball_extent(const scene::vec3& c, double r, const scene::aabb& b) {
  if (b.empty()) return scene::aabb{};
  constexpr double eps = std::numeric_limits<double>::epsilon();
  double gap2[3];
  for (int k = 0; k < 3; ++k) {
    const double g = c[k] < b.lo[k] ? b.lo[k] - c[k] : (c[k] > b.hi[k] ? c[k] - b.hi[k] : 0.0);
    gap2[k] = g * g;
  }
  const double r2 = r * r;
  scene::aabb out;
  for (int k = 0; k < 3; ++k) {
    const double d2 = gap2[(k + 1) % 3] + gap2[(k + 2) % 3];
    // r² − d² with its rounding (a few ulps of the larger term) on the ball's side.
    const double h2 = r2 - d2 + 16.0 * eps * (r2 + d2);
    if (h2 < 0) return scene::aabb{};
    const double h = std::sqrt(h2) * (1.0 + 4.0 * eps) + 4.0 * eps * std::abs(c[k]);
    out.lo[k] = std::max(b.lo[k], c[k] - h);
    out.hi[k] = std::min(b.hi[k], c[k] + h);
    if (out.lo[k] > out.hi[k]) return scene::aabb{};
  }
  return out;
}

/// The cone's extent inside box b: nothing when its surface cannot meet b grown by grow;
/// otherwise the box of the part of its surface whose axis points can reach b, cut by b and
/// by the cone's box `bounds`. A surface point at axis parameter s lies within
/// r(s)·sqrt(1 − a_k²) of the axis point on axis k (a the unit axis), so only the axis
/// segment [s0, s1] inside b grown by those reaches b, and the surface over [s0, s1] lies in
/// the boxes of its two rim circles there (a truncated cone's box is its rims'). Rounding is
/// taken outwards: [s0, s1] widened by 2^-30, the extents by grow and a relative 2^-40.
inline scene::aabb kd_cone_extent(const scene::cone& c, const scene::aabb& bounds,
                                  const scene::aabb& b, double grow) {
  const scene::aabb x = scene::intersection(bounds, b);
  if (x.empty()) return x;
  scene::aabb g = b;
  g.lo -= scene::vec3(grow);
  g.hi += scene::vec3(grow);
  if (!scene::overlaps(c, g)) return scene::aabb{};
  const scene::vec3 d = c.apex - c.base;
  const double len2 = glm::dot(d, d);
  const double rmax = std::max(std::abs(c.base_radius), std::abs(c.apex_radius));
  if (!(len2 > 0) || !std::isfinite(len2) || !std::isfinite(rmax)) return x;
  constexpr double rel = 0x1p-40, s_pad = 0x1p-30;
  double across[3];  // per axis, the rim circles' reach per unit radius
  for (int k = 0; k < 3; ++k)
    across[k] = std::min(1.0, std::sqrt(std::max(0.0, 1.0 - d[k] * d[k] / len2)) + rel);
  double s0 = 0, s1 = 1;
  for (int k = 0; k < 3; ++k) {
    const double reach = rmax * across[k];
    const double lo = g.lo[k] - reach, hi = g.hi[k] + reach;
    if (d[k] == 0) {
      if (c.base[k] < lo || c.base[k] > hi) return x;  // the overlap test said otherwise
      continue;
    }
    double t0 = (lo - c.base[k]) / d[k], t1 = (hi - c.base[k]) / d[k];
    if (t0 > t1) std::swap(t0, t1);
    s0 = std::max(s0, t0);
    s1 = std::min(s1, t1);
  }
  if (!(s0 <= s1)) return x;  // rounding: keep the cone's box
  s0 = std::max(0.0, s0 - s_pad);
  s1 = std::min(1.0, s1 + s_pad);
  scene::aabb out;
  for (const double s : {s0, s1}) {
    const scene::vec3 centre = c.base + s * d;
    const double r = std::abs(c.base_radius + s * (c.apex_radius - c.base_radius));
    for (int k = 0; k < 3; ++k) {
      const double h = r * across[k] + grow + rel * (std::abs(centre[k]) + r);
      out.lo[k] = std::min(out.lo[k], centre[k] - h);
      out.hi[k] = std::max(out.hi[k], centre[k] + h);
    }
  }
  return scene::intersection(out, x);
}

/// The extent inside b of a sphere or a cone (shape s, box `bounds`); for other kinds the box
/// cut by b.
inline scene::aabb kd_curved_extent(const scene::shape& s, const scene::aabb& bounds,
                                    const scene::aabb& b, double grow) {
  if (const auto* sp = std::get_if<scene::sphere>(&s)) {
    // Within the box as well: the ball's extent never exceeds it but for the widening.
    return scene::intersection(kd_ball_extent(sp->center, sp->radius, b), bounds);
  }
  if (const auto* c = std::get_if<scene::cone>(&s)) return kd_cone_extent(*c, bounds, b, grow);
  return scene::intersection(bounds, b);
}

}  // namespace rayprobe::rsa::detail
