#pragma once
/// \file tp/detail/adversarial_distance.hpp
/// How far a piece of a ray passes from an object's surface, for the adversarial check's rule
/// that an RSA with its own (float) tests may name an object the ray only grazes: segment to
/// segment, segment to planar polygon and segment to sphere surface distances.

#include <algorithm>
#include <cmath>
#include <limits>
#include <variant>
#include <vector>

#include "../../scene/aabb.hpp"
#include "../../scene/intersect_math.hpp"
#include "../../scene/ray.hpp"
#include "../../scene/scene.hpp"

namespace rayprobe::tp::detail {

using scene::vec3;

/// Squared distance from p to the segment [a, b].
inline double point_segment_distance2(const vec3& p, const vec3& a, const vec3& b) {
  const vec3 d = b - a;
  const double len2 = glm::dot(d, d);
  double s = len2 > 0 ? glm::dot(p - a, d) / len2 : 0.0;
  s = std::min(1.0, std::max(0.0, s));
  const vec3 w = p - (a + s * d);
  return glm::dot(w, w);
}

/// Squared distance between the segments [p0, p1] and [q0, q1]: the least of the stationary
/// point of the two lines (when it lies on both segments) and of the four end points' distances
/// to the other segment (the minimum over the parameter square is inside it or on its border).
inline double segment_distance2(const vec3& p0, const vec3& p1, const vec3& q0, const vec3& q1) {
  double best =
      std::min({point_segment_distance2(p0, q0, q1), point_segment_distance2(p1, q0, q1),
                point_segment_distance2(q0, p0, p1), point_segment_distance2(q1, p0, p1)});
  const vec3 u = p1 - p0, v = q1 - q0, w = p0 - q0;
  const double a = glm::dot(u, u), b = glm::dot(u, v), c = glm::dot(v, v);
  const double d = glm::dot(u, w), e = glm::dot(v, w);
  const double den = a * c - b * b;
  if (den > 0) {
    const double s = (b * e - c * d) / den, t = (a * e - b * d) / den;
    if (s >= 0 && s <= 1 && t >= 0 && t <= 1) {
      const vec3 x = (p0 + s * u) - (q0 + t * v);
      best = std::min(best, glm::dot(x, x));
    }
  }
  return best;
}

/// Whether the point q of a polygon's plane lies inside the polygon `v`: the scene's crossings
/// test in the plane's projection along its dominant axis `drop`.
inline bool inside_polygon(const vec3& q, const std::vector<vec3>& v, int drop) {
  const int i0 = drop == 0 ? 1 : 0, i1 = drop == 2 ? 1 : 2;
  return scene::crossings_inside(
      v.size(), [&](std::size_t i) { return v[i][i0]; }, [&](std::size_t i) { return v[i][i1]; },
      q[i0], q[i1]);
}

/// Distance between the segment [p0, p1] and the planar polygon `v` (its face, not only its
/// border): 0 when the segment crosses the face; otherwise the least of the end points' distances
/// to the face (where their foot lies inside it) and of the segment's distances to the edges.
inline double segment_polygon_distance(const vec3& p0, const vec3& p1, const std::vector<vec3>& v) {
  if (v.size() < 3) return std::numeric_limits<double>::infinity();
  const vec3 n = scene::normalized_or(scene::newell_normal(v.data(), v.size()), vec3(0, 0, 1));
  const int drop = scene::dominant_axis(n);
  const double off = glm::dot(n, v[0]);
  const double s0 = glm::dot(n, p0) - off, s1 = glm::dot(n, p1) - off;
  if (((s0 <= 0 && s1 >= 0) || (s0 >= 0 && s1 <= 0)) && s0 != s1) {
    const vec3 q = p0 + (p1 - p0) * (s0 / (s0 - s1));
    if (inside_polygon(q, v, drop)) return 0;
  }
  double best2 = std::numeric_limits<double>::infinity();
  if (inside_polygon(p0 - s0 * n, v, drop)) best2 = s0 * s0;
  if (inside_polygon(p1 - s1 * n, v, drop)) best2 = std::min(best2, s1 * s1);
  for (std::size_t k = 0; k < v.size(); ++k)
    best2 = std::min(best2, segment_distance2(p0, p1, v[k], v[(k + 1) % v.size()]));
  return std::sqrt(best2);
}

/// Distance between the segment [p0, p1] and the surface of the sphere s: the segment's
/// distances from the centre run over [nearest, farthest end]; 0 when the radius is among them.
inline double segment_sphere_distance(const vec3& p0, const vec3& p1, const scene::sphere& s) {
  const double near = std::sqrt(point_segment_distance2(s.center, p0, p1));
  const double far = std::max(glm::length(p0 - s.center), glm::length(p1 - s.center));
  if (s.radius < near) return near - s.radius;
  if (s.radius > far) return s.radius - far;
  return 0;
}

/// Whether the ray r, over [t0, t1] (clipped to the object's box grown by delta), passes within
/// delta of the surface of `shape`, whose box is `box`. Cones and cylinders are not measured
/// (false): every RSA here tests them with the toolkit's own exact test.
inline bool passes_near(const scene::shape& shape, const scene::aabb& box, const scene::ray& r,
                        double t0, double t1, double delta) {
  if (!(delta >= 0) || box.empty() || std::holds_alternative<scene::cone>(shape)) return false;
  scene::aabb grown = box;
  for (int k = 0; k < 3; ++k) {
    grown.lo[k] -= delta;
    grown.hi[k] += delta;
  }
  // The direction scaled to a largest component of 1 (and the distances with it), so that tiny
  // and subnormal directions clip without overflow.
  const double m = std::max({std::abs(r.dir.x), std::abs(r.dir.y), std::abs(r.dir.z)});
  if (!(m > 0) || !std::isfinite(m)) return false;
  scene::ray q = r;
  q.dir = r.dir / m;
  q.tmin = t0 * m;
  q.tmax = t1 * m;
  double a = 0, b = 0;
  if (!scene::clip(grown, q, a, b) || !std::isfinite(a) || !std::isfinite(b)) return false;
  const vec3 p0 = q.origin + a * q.dir, p1 = q.origin + b * q.dir;
  double d = std::numeric_limits<double>::infinity();
  if (const auto* sp = std::get_if<scene::sphere>(&shape))
    d = segment_sphere_distance(p0, p1, *sp);
  else if (const auto* pg = std::get_if<scene::polygon>(&shape))
    d = segment_polygon_distance(p0, p1, pg->vertices);
  else if (const auto* pp = std::get_if<scene::patch>(&shape))
    d = segment_polygon_distance(p0, p1, pp->vertices);
  return d <= delta;
}

/// Whether the ray r lies in the plane of the polygon or patch `shape`, within the tolerance: the
/// sine of its angle to the plane at most tol and its origin within delta of the plane. On such a
/// ray a float test's distance is a ratio of two rounding errors (false for other shapes).
inline bool in_face_plane(const scene::shape& shape, const scene::ray& r, double tol,
                          double delta) {
  const std::vector<vec3>* v = nullptr;
  if (const auto* pg = std::get_if<scene::polygon>(&shape))
    v = &pg->vertices;
  else if (const auto* pp = std::get_if<scene::patch>(&shape))
    v = &pp->vertices;
  if (!v || v->size() < 3) return false;
  const vec3 n = scene::normalized_or(scene::newell_normal(v->data(), v->size()), vec3(0, 0, 1));
  const double m = std::max({std::abs(r.dir.x), std::abs(r.dir.y), std::abs(r.dir.z)});
  if (!(m > 0) || !std::isfinite(m)) return false;
  const vec3 u = glm::normalize(r.dir / m);
  return std::abs(glm::dot(n, u)) <= tol && std::abs(glm::dot(n, r.origin - (*v)[0])) <= delta;
}

}  // namespace rayprobe::tp::detail
