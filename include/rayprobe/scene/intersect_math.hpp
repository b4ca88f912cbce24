#pragma once
/// \file scene/intersect_math.hpp
/// Small numeric pieces shared by the ray-object tests: interval check, stable quadratic roots,
/// Newell normals, dominant axes, and the crossings point-in-polygon test.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#include <glm/geometric.hpp>

#include "../probe/config.hpp"
#include "ray.hpp"

namespace rayprobe::scene {

/// True when the ray's origin and direction are finite (one sum: an infinity or a NaN anywhere
/// makes it non-finite).
RAYPROBE_ALWAYS_INLINE bool finite_ray(const ray& r) {
  const double s = r.origin.x + r.origin.y + r.origin.z + r.dir.x + r.dir.y + r.dir.z;
  return s - s == 0;
}

/// True when t lies in [r.tmin, r.tmax] and is finite; false for NaN.
RAYPROBE_ALWAYS_INLINE bool in_interval(double t, const ray& r) {
  return t >= r.tmin && t <= r.tmax && std::abs(t) <= std::numeric_limits<double>::max();
}

/// Roots of a·t² + 2·b·t + c = 0 in ascending order, computed without cancellation.
/// Returns how many finite roots were written (0, 1 or 2); a == 0 gives the linear root.
RAYPROBE_ALWAYS_INLINE int solve_quadratic(double a, double b, double c, double& t0, double& t1) {
  const double disc = b * b - a * c;
  if (!(disc >= 0)) return 0;
  const double q = -(b + std::copysign(std::sqrt(disc), b));
  if (q == 0) {
    // b == 0 and disc == 0: a double root at 0 when a != 0, no information otherwise.
    if (a == 0) return 0;
    t0 = t1 = 0;
    return 1;
  }
  const double r0 = c / q;
  if (a == 0) {
    t0 = t1 = r0;
    return 1;
  }
  const double r1 = q / a;
  t0 = r0 < r1 ? r0 : r1;
  t1 = r0 < r1 ? r1 : r0;
  return 2;
}

/// Index of the largest-magnitude component (the first one on ties).
inline int dominant_axis(const vec3& v) {
  const double ax = std::abs(v.x), ay = std::abs(v.y), az = std::abs(v.z);
  return ax >= ay ? (ax >= az ? 0 : 2) : (ay >= az ? 1 : 2);
}

/// Newell's normal of a polygon: twice its vector area, oriented by the vertex order.
/// Computed about the first vertex, which keeps it accurate for polygons far from the origin.
inline vec3 newell_normal(const vec3* v, std::size_t n) {
  vec3 s(0);
  const vec3 o = v[0];
  for (std::size_t i = 0; i < n; ++i) {
    const vec3 a = v[i] - o;
    const vec3 b = v[i + 1 == n ? 0 : i + 1] - o;
    s.x += (a.y - b.y) * (a.z + b.z);
    s.y += (a.z - b.z) * (a.x + b.x);
    s.z += (a.x - b.x) * (a.y + b.y);
  }
  return s;
}

/// Whether the edge from (x0, y0) to (x1, y1), relative to a point and straddling the line
/// through it (exactly one end with y >= 0), crosses that line strictly to the point's right:
/// crossings_inside's decision for one edge.
RAYPROBE_ALWAYS_INLINE bool crosses_right(double x0, double y0, double x1, double y1) {
  // The edge meets the line at x = px + cross / (y1 - y0): right of the point when cross has
  // the sign of y1 - y0 (positive for an upward edge, whose end is above). The products are
  // taken with the smaller end (by x, then y) first, so the edge walked either way gives
  // exactly opposite values even when the compiler fuses a multiply and a subtraction.
  const bool swapped = x1 < x0 || (x1 == x0 && y1 < y0);
  const double cross = swapped ? -(x1 * y0 - x0 * y1) : x0 * y1 - x1 * y0;
  return cross != 0 && (cross > 0) == (y1 >= 0);
}

/// Crossings test (even-odd rule) of the point (px, py) against a 2D polygon of n vertices,
/// vertex i being (x(i), y(i)).
///
/// Each edge that straddles the line y = py (half-open: an end with y >= py counts as above)
/// toggles the state when it crosses strictly to the right of px; the side is decided by the sign
/// of a 2D cross product, with no division (crosses_right). The decision does not depend on the
/// direction the edge is walked in, so two polygons sharing an edge in the same projection claim
/// a point exactly on it exactly once.
template <class X, class Y>
RAYPROBE_ALWAYS_INLINE bool crossings_inside(std::size_t n, X x, Y y, double px, double py) {
  bool inside = false;
  double x0 = x(n - 1) - px, y0 = y(n - 1) - py;
  bool above0 = y0 >= 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double x1 = x(i) - px, y1 = y(i) - py;
    const bool above1 = y1 >= 0;
    if (above0 != above1 && crosses_right(x0, y0, x1, y1)) inside = !inside;
    x0 = x1;
    y0 = y1;
    above0 = above1;
  }
  return inside;
}

/// v scaled to unit length, or fallback when v is zero or not finite.
inline vec3 normalized_or(const vec3& v, const vec3& fallback) {
  const double l2 = v.x * v.x + v.y * v.y + v.z * v.z;
  if (!(l2 > 0) || !(l2 <= std::numeric_limits<double>::max())) return fallback;
  return v * (1.0 / std::sqrt(l2));
}

}  // namespace rayprobe::scene
