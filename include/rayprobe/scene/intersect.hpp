#pragma once
/// \file scene/intersect.hpp
/// Reference ray-object tests, one per shape kind, straight from the shape description.
///
/// These recompute everything on every call (frames, planes, projections) and favour clarity over
/// speed; prepared_scene (prepared.hpp) answers the same queries from precomputed data and is
/// checked against these. All tests find a surface from either side, return the smallest t in
/// [tmin, tmax], never return NaN, and give no hit for a ray with a zero direction or a non-finite
/// origin or direction.
///
/// Boundary cases, as computed in double precision:
/// * a ray tangent to a sphere or cone (discriminant exactly 0) hits once, at the point of contact;
///   a ray within rounding of tangency may go either way;
/// * a ray in the plane of a polygon, or parallel to a cylinder's axis, misses;
/// * a point exactly on a polygon edge is inside for one of the two polygons sharing that edge in
///   the same projection (half-open crossings rule); prepared_scene's triangle test instead counts
///   edges and vertices as inside and is watertight, so the two may differ on exact edge hits;
/// * a ray starting on a surface with tmin = 0 may hit that surface at t ≈ 0 (|t| within
///   rounding); a small positive tmin skips it.

#include <optional>
#include <variant>

#include "intersect_math.hpp"
#include "ray.hpp"
#include "scene.hpp"

namespace rayprobe::scene {

namespace detail {

/// Orthonormal u, v completing the unit vector w to a right-handed frame (Duff et al. 2017).
inline void complete_frame(const vec3& w, vec3& u, vec3& v) {
  const double sign = std::copysign(1.0, w.z);
  const double a = -1.0 / (sign + w.z);
  const double b = w.x * w.y * a;
  u = vec3(1.0 + sign * w.x * w.x * a, sign * b, -sign * w.x);
  v = vec3(b, sign + w.y * w.y * a, -w.y);
}

/// Weights of the three corners a, b, c of a triangle for a point p of its plane with normal n
/// (the sign of each weight tells the side; they sum to 1). False for a zero-area triangle.
inline bool plane_barycentric(const vec3& a, const vec3& b, const vec3& c, const vec3& p,
                              const vec3& n, double& wa, double& wb, double& wc) {
  const double area = glm::dot(glm::cross(b - a, c - a), n);
  if (!(area != 0)) return false;
  wb = glm::dot(glm::cross(p - a, c - a), n) / area;
  wc = glm::dot(glm::cross(b - a, p - a), n) / area;
  wa = 1.0 - wb - wc;
  return true;
}

/// Shading normal of a patch at p: unit vertex normals interpolated over the fan of triangles from
/// vertex 0 (the first fan triangle holding p, else the one p is closest to inside), normalised;
/// the geometric normal n when the interpolation vanishes.
inline vec3 fan_shading_normal(const patch& s, const vec3& p, const vec3& n) {
  const std::size_t count = s.vertices.size();
  double best = -infinity;
  vec3 best_n = n;
  for (std::size_t i = 1; i + 1 < count; ++i) {
    double w0, w1, w2;
    if (!plane_barycentric(s.vertices[0], s.vertices[i], s.vertices[i + 1], p, n, w0, w1, w2))
      continue;
    const double lowest = std::min(w0, std::min(w1, w2));
    if (lowest > best) {
      best = lowest;
      auto unit = [&](std::size_t j) { return normalized_or(s.normals[j], n); };
      best_n = w0 * unit(0) + w1 * unit(i) + w2 * unit(i + 1);
      if (lowest >= 0) break;
    }
  }
  return normalized_or(best_n, n);
}

/// Plane-and-crossings test of a polygon given by its vertices; p receives the hit point.
inline std::optional<hit> intersect_vertices(const std::vector<vec3>& v, const ray& r, vec3& p) {
  if (v.size() < 3 || !finite_ray(r)) return std::nullopt;
  const vec3 n = normalized_or(newell_normal(v.data(), v.size()), vec3(0));
  if (n == vec3(0)) return std::nullopt;
  const double den = glm::dot(n, r.dir);
  if (den == 0) return std::nullopt;
  const double t = glm::dot(n, v[0] - r.origin) / den;
  if (!in_interval(t, r)) return std::nullopt;
  p = r.at(t);
  const int drop = dominant_axis(n);
  const int i0 = drop == 0 ? 1 : 0;
  const int i1 = drop == 2 ? 1 : 2;
  const bool inside = crossings_inside(
      v.size(), [&](std::size_t i) { return v[i][i0]; }, [&](std::size_t i) { return v[i][i1]; },
      p[i0], p[i1]);
  if (!inside) return std::nullopt;
  return hit{t, n, n};
}

}  // namespace detail

/// Reference test of a sphere: the textbook quadratic, solved without cancellation.
inline std::optional<hit> intersect(const sphere& s, const ray& r) {
  if (!finite_ray(r)) return std::nullopt;
  const vec3 oc = r.origin - s.center;
  const double a = glm::dot(r.dir, r.dir);
  if (!(a > 0)) return std::nullopt;
  double t[2];
  const int roots =
      solve_quadratic(a, glm::dot(oc, r.dir), glm::dot(oc, oc) - s.radius * s.radius, t[0], t[1]);
  for (int i = 0; i < roots; ++i) {
    if (!in_interval(t[i], r)) continue;
    const vec3 n = normalized_or(oc + t[i] * r.dir, vec3(0, 0, 1));
    return hit{t[i], n, n};
  }
  return std::nullopt;
}

/// Reference test of an open cone or cylinder, in a local frame whose z axis runs base → apex.
inline std::optional<hit> intersect(const cone& c, const ray& r) {
  if (!finite_ray(r)) return std::nullopt;
  const vec3 axis = c.apex - c.base;
  const double h = glm::length(axis);
  if (!(h > 0)) return std::nullopt;
  const vec3 w = axis / h;
  vec3 u, v;
  detail::complete_frame(w, u, v);
  const vec3 oc = r.origin - c.base;
  const vec3 o(glm::dot(oc, u), glm::dot(oc, v), glm::dot(oc, w));
  const vec3 d(glm::dot(r.dir, u), glm::dot(r.dir, v), glm::dot(r.dir, w));
  // Radius r(z) = r0 + k·z; the surface is x² + y² = r(z)² for 0 <= z <= h.
  const double k = (c.apex_radius - c.base_radius) / h;
  const double rz = c.base_radius + k * o.z;
  const double qa = d.x * d.x + d.y * d.y - k * k * d.z * d.z;
  const double qb = o.x * d.x + o.y * d.y - k * rz * d.z;
  const double qc = o.x * o.x + o.y * o.y - rz * rz;
  double t[2];
  const int roots = solve_quadratic(qa, qb, qc, t[0], t[1]);
  for (int i = 0; i < roots; ++i) {
    if (!in_interval(t[i], r)) continue;
    const double z = o.z + t[i] * d.z;
    if (!(z >= 0 && z <= h)) continue;
    const double x = o.x + t[i] * d.x, y = o.y + t[i] * d.y;
    const double radius = c.base_radius + k * z;
    const vec3 tip = k < 0 ? w : -w;  // outward at a pointed end, where the radius is 0
    const vec3 n = normalized_or(x * u + y * v - (radius * k) * w, tip);
    return hit{t[i], n, n};
  }
  return std::nullopt;
}

/// Reference test of a planar polygon: plane, then crossings in the projection that drops the
/// dominant axis of the Newell normal (any number of vertices, convex or not).
inline std::optional<hit> intersect(const polygon& s, const ray& r) {
  vec3 p;
  return detail::intersect_vertices(s.vertices, r, p);
}

/// Reference test of a patch: the polygon test, and the shading normal interpolated over the fan
/// of triangles from vertex 0 (barycentric for a triangle).
inline std::optional<hit> intersect(const patch& s, const ray& r) {
  if (s.normals.size() != s.vertices.size()) return std::nullopt;
  vec3 p;
  std::optional<hit> h = detail::intersect_vertices(s.vertices, r, p);
  if (h) h->shading_normal = detail::fan_shading_normal(s, p, h->geometric_normal);
  return h;
}

/// Reference test of any shape: the nearest hit with t in [r.tmin, r.tmax], if any.
inline std::optional<hit> intersect(const shape& s, const ray& r) {
  return std::visit([&](const auto& g) { return intersect(g, r); }, s);
}

}  // namespace rayprobe::scene
