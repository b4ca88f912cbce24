#pragma once
/// \file scene/detail/overlap_polygon.hpp
/// Polygon–box overlap for planar polygons of any vertex count, convex or not, on the model the
/// ray test uses (prepared_scene): the plane through the first vertex with Newell's normal, and
/// the polygon's outline projected along the normal's dominant axis.
///
/// The polygon meets the box when one of its edges meets the box, or else when one point of the
/// box's cross-section with the plane lies inside the polygon: if no edge meets the box, the
/// outline misses the (convex, connected) cross-section, which is then wholly inside or wholly
/// outside the polygon. This is exact for non-convex polygons too, where clipping the polygon
/// against the box would only be conservative.

#include <cmath>
#include <cstddef>
#include <vector>

#include <glm/geometric.hpp>

#include "../aabb.hpp"
#include "../intersect_math.hpp"

namespace rayprobe::scene::detail {

/// Whether the closed segment [p, q] meets the closed box (slab clipping of the parameter).
inline bool segment_overlaps_box(const vec3& p, const vec3& q, const aabb& box) {
  double t0 = 0, t1 = 1;
  const vec3 d = q - p;
  for (int i = 0; i < 3; ++i) {
    if (d[i] == 0) {
      if (p[i] < box.lo[i] || p[i] > box.hi[i]) return false;
      continue;
    }
    double a = (box.lo[i] - p[i]) / d[i];
    double b = (box.hi[i] - p[i]) / d[i];
    if (a > b) std::swap(a, b);
    t0 = std::fmax(t0, a);
    t1 = std::fmin(t1, b);
    if (t0 > t1) return false;
  }
  return true;
}

/// A point of the box on the plane n·x = offset, written to out; false when the plane misses
/// the box. The point is a corner on the plane or the plane's crossing of a box edge.
inline bool box_plane_point(const aabb& box, const vec3& n, double offset, vec3& out) {
  vec3 corner[8];
  double s[8];
  bool below = false, above = false;
  for (int k = 0; k < 8; ++k) {
    corner[k] =
        vec3(k & 1 ? box.hi.x : box.lo.x, k & 2 ? box.hi.y : box.lo.y, k & 4 ? box.hi.z : box.lo.z);
    s[k] = glm::dot(n, corner[k]) - offset;
    if (s[k] == 0) {
      out = corner[k];
      return true;
    }
    below = below || s[k] < 0;
    above = above || s[k] > 0;
  }
  if (!below || !above) return false;
  // The twelve edges join corners differing in one bit.
  for (int k = 0; k < 8; ++k)
    for (int bit = 1; bit < 8; bit <<= 1) {
      const int m = k | bit;
      if (m == k || (s[k] < 0) == (s[m] < 0)) continue;
      const double f = s[k] / (s[k] - s[m]);
      out = corner[k] + f * (corner[m] - corner[k]);
      // Keep the point in the box whatever the rounding.
      out = glm::clamp(out, box.lo, box.hi);
      return true;
    }
  return false;
}

/// The outline the ray test sees of the planar polygon v[0, n) (n >= 3): the vertices projected
/// along the dominant axis of Newell's normal and lifted back onto the plane through v[0],
/// written to out; returns the unit normal.
inline vec3 lifted_outline(const vec3* v, std::size_t n, std::vector<vec3>& out) {
  const vec3 normal = normalized_or(newell_normal(v, n), vec3(0, 0, 1));
  const double offset = glm::dot(normal, v[0]);
  const int drop = dominant_axis(normal);
  const int a0 = drop == 0 ? 1 : 0, a1 = drop == 2 ? 1 : 2;
  out.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    vec3 p = v[i];
    p[drop] = (offset - normal[a0] * p[a0] - normal[a1] * p[a1]) / normal[drop];
    out[i] = p;
  }
  return normal;
}

/// Whether the planar polygon v[0, n) (n >= 3) and the closed box meet, on the ray test's model
/// of the polygon (see the file comment). `scratch` holds the lifted vertices between calls.
inline bool polygon_overlaps_box(const vec3* v, std::size_t n, const aabb& box,
                                 std::vector<vec3>& scratch) {
  if (box.empty() || n < 3) return false;
  const vec3 normal = lifted_outline(v, n, scratch);
  const double offset = glm::dot(normal, v[0]);
  const int drop = dominant_axis(normal);
  const int a0 = drop == 0 ? 1 : 0, a1 = drop == 2 ? 1 : 2;
  aabb own;
  for (std::size_t i = 0; i < n; ++i) own.extend(scratch[i]);
  if (!own.overlaps(box)) return false;
  // The plane against the box.
  const vec3 c = box.centroid();
  const vec3 h = 0.5 * (box.hi - box.lo);
  const double reach =
      h.x * std::abs(normal.x) + h.y * std::abs(normal.y) + h.z * std::abs(normal.z);
  if (std::abs(glm::dot(normal, c) - offset) > reach) return false;
  for (std::size_t i = 0; i < n; ++i)
    if (segment_overlaps_box(scratch[i], scratch[i + 1 == n ? 0 : i + 1], box)) return true;
  vec3 q;
  if (!box_plane_point(box, normal, offset, q)) return false;
  const vec3* w = scratch.data();
  return crossings_inside(
      n, [w, a0](std::size_t i) { return w[i][a0]; }, [w, a1](std::size_t i) { return w[i][a1]; },
      q[a0], q[a1]);
}

}  // namespace rayprobe::scene::detail
