#pragma once
/// \file tp/detail/adversarial_rays.hpp
/// The ray makers of the adversarial generator, one per class, each drawing from a per-query
/// SplitMix64 state with integer arithmetic and <cmath> only (the same rays on every platform).

#include <cmath>
#include <cstdint>
#include <limits>

#include <glm/geometric.hpp>

#include "../../scene/ray.hpp"
#include "../random_rays.hpp"
#include "adversarial_geometry.hpp"

namespace rayprobe::tp::detail {

/// A per-query random source.
struct adv_rng {
  std::uint64_t state;
  std::uint64_t next() { return splitmix64(state); }
  double uniform() { return unit_double(state); }
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  /// An index in [0, n); n > 0.
  std::size_t pick(std::size_t n) { return static_cast<std::size_t>(next() % n); }
  /// True with probability 1/2.
  bool coin() { return (next() & 1u) != 0; }
  /// +0.0 or -0.0.
  double zero() { return coin() ? 0.0 : -0.0; }
  /// A uniform unit vector.
  vec3 direction() {
    const double z = uniform(-1, 1);
    const double phi = 6.283185307179586 * uniform();
    const double s = std::sqrt(std::fmax(0.0, 1 - z * z));
    return vec3(s * std::cos(phi), s * std::sin(phi), z);
  }
  /// A uniform point of the box.
  vec3 in_box(const scene::aabb& b) {
    vec3 p;
    for (int k = 0; k < 3; ++k) p[k] = uniform(b.lo[k], b.hi[k]);
    return p;
  }
};

/// A unit vector perpendicular to the unit vector w (one of the many, chosen by the generator).
inline vec3 perpendicular(const vec3& w, adv_rng& g) {
  for (;;) {
    const vec3 c = glm::cross(w, g.direction());
    const double l = glm::length(c);
    if (l > 1e-3) return c / l;
  }
}

/// The generator's view of a scene: its features and what it aims from.
struct adv_context {
  const adv_geometry* geo;
  vec3 eye;  ///< the camera's position
};

/// The box grown by `f` of its diagonal on every side.
inline scene::aabb adv_grown(const adv_geometry& g, double f) {
  const double e = f * g.diagonal;
  return scene::aabb{g.box.lo - vec3(e), g.box.hi + vec3(e)};
}

/// An origin to aim from: the eye, or a point of the grown box.
inline vec3 adv_origin(const adv_context& c, adv_rng& g) {
  return g.pick(4) == 0 ? c.eye : g.in_box(adv_grown(*c.geo, 0.2));
}

/// A point on the surface of a random object (rounded: within rounding of the surface).
inline vec3 adv_surface_point(const adv_geometry& geo, adv_rng& g) {
  const std::size_t ns = geo.spheres.size(), nc = geo.cones.size(), nf = geo.faces.size();
  const std::size_t n = ns + nc + nf;
  if (n == 0) return g.in_box(geo.box);
  std::size_t k = g.pick(n);
  if (k < ns) {
    const scene::sphere& s = geo.spheres[k];
    return s.center + s.radius * g.direction();
  }
  k -= ns;
  if (k < nc) {
    const scene::cone& c = geo.cones[k];
    const vec3 axis = c.apex - c.base;
    const double h = glm::length(axis);
    const vec3 w = axis / h;
    const vec3 e = perpendicular(w, g);
    const double z = g.uniform();
    return c.base + z * axis + (c.base_radius + z * (c.apex_radius - c.base_radius)) * e;
  }
  k -= nc;
  const adv_face& f = geo.faces[k];
  // A point of a fan triangle, or a vertex, or an edge midpoint.
  const std::size_t i = 1 + g.pick(f.v.size() - 2);
  switch (g.pick(4)) {
    case 0:
      return f.v[g.pick(f.v.size())];
    case 1:
      return 0.5 * (f.v[i] + f.v[i + 1]);
    default: {
      double u = g.uniform(), v = g.uniform();
      if (u + v > 1) {
        u = 1 - u;
        v = 1 - v;
      }
      return f.v[0] + u * (f.v[i] - f.v[0]) + v * (f.v[i + 1] - f.v[0]);
    }
  }
}

/// A ray from `o` through `p` (dir = p - o, or its unit vector), [0, inf]; a random direction
/// when the two coincide.
inline scene::ray adv_through(const vec3& o, const vec3& p, adv_rng& g) {
  scene::ray r;
  r.origin = o;
  r.dir = p - o;
  const double l = glm::length(r.dir);
  if (!(l > 0))
    r.dir = g.direction();
  else if (g.coin())
    r.dir /= l;
  return r;
}

/// Axis-parallel: one or two non-zero direction components, the others +0.0 or -0.0, through
/// an object's point (the zero axes keep that point's coordinates exactly).
inline scene::ray ray_axis(const adv_context& c, adv_rng& g) {
  const adv_geometry& geo = *c.geo;
  scene::ray r;
  const int a = static_cast<int>(g.pick(3));
  const int two = g.pick(3) == 0 ? static_cast<int>((a + 1 + g.pick(2)) % 3) : -1;
  for (int k = 0; k < 3; ++k) r.dir[k] = g.zero();
  r.dir[a] = g.coin() ? 1.0 : -1.0;
  if (g.coin()) r.dir[a] *= g.uniform(0.01, 100);
  if (two >= 0) r.dir[two] = g.uniform(-1, 1);
  vec3 p;
  switch (g.pick(3)) {
    case 0:
      p = geo.points[g.pick(geo.points.size())];
      break;
    case 1:
      p = adv_surface_point(geo, g);
      break;
    default:
      p = g.in_box(geo.box);
      break;
  }
  const double back = g.uniform(0, 1.5) * geo.diagonal;
  r.origin = p - back * r.dir / glm::length(r.dir);
  // The zero axes hold p's coordinates exactly.
  for (int k = 0; k < 3; ++k)
    if (r.dir[k] == 0) r.origin[k] = p[k];
  return r;
}

/// Through a point of a shared edge (an end, the midpoint or a point between), from the eye, a
/// random origin, or from the point itself outward.
inline scene::ray ray_edge(const adv_context& c, adv_rng& g) {
  const adv_edge& e = c.geo->shared_edges[g.pick(c.geo->shared_edges.size())];
  const double u = g.pick(3) == 0 ? 0.5 : g.uniform();
  const vec3 p = e.a + u * (e.b - e.a);
  return adv_through(adv_origin(c, g), p, g);
}

/// Along a shared edge: in the planes of the faces that share it, from before its start, from
/// its start exactly, or the segment of the edge itself ([0, 1]).
inline scene::ray ray_along_edge(const adv_context& c, adv_rng& g) {
  const adv_edge& e = c.geo->shared_edges[g.pick(c.geo->shared_edges.size())];
  scene::ray r;
  const bool flip = g.coin();
  const vec3 a = flip ? e.b : e.a, b = flip ? e.a : e.b;
  r.dir = b - a;
  switch (g.pick(3)) {
    case 0:
      r.origin = a - g.uniform(0.1, 2.0) * r.dir;
      break;
    case 1:
      r.origin = a;
      break;
    default:
      r.origin = a;
      r.tmax = 1;
      break;
  }
  return r;
}

/// Through a shared vertex exactly, or from it.
inline scene::ray ray_vertex(const adv_context& c, adv_rng& g) {
  const vec3 v = c.geo->shared_vertices[g.pick(c.geo->shared_vertices.size())];
  if (g.pick(3) == 0) {
    scene::ray r;
    r.origin = v;
    r.dir = g.direction();
    return r;
  }
  return adv_through(adv_origin(c, g), v, g);
}

/// Tangent to a sphere: through a point of its surface in a direction perpendicular to the
/// radius there (or within 1e-12 of tangency, inside or out).
inline scene::ray ray_graze_sphere(const adv_context& c, adv_rng& g) {
  const scene::sphere& s = c.geo->spheres[g.pick(c.geo->spheres.size())];
  const vec3 d = g.direction();
  const vec3 u = perpendicular(d, g);
  double rho = 1;
  if (g.pick(3) == 0) rho += (g.coin() ? 1e-12 : -1e-12);
  const vec3 p = s.center + (s.radius * rho) * u;
  scene::ray r;
  r.dir = g.coin() ? d : d * g.uniform(0.1, 10);
  r.origin = p - g.uniform(1.0, 3.0) * s.radius * d;
  if (g.pick(4) == 0) r.origin = p;  // from the point of contact
  return r;
}

/// Tangent to a cone or cylinder at a surface point (a rim point one time in four): across the
/// ruling, along the ruling (in the surface), or any direction of the tangent plane.
inline scene::ray ray_graze_cone(const adv_context& c, adv_rng& g) {
  const scene::cone& k = c.geo->cones[g.pick(c.geo->cones.size())];
  const vec3 axis = k.apex - k.base;
  const double h = glm::length(axis);
  const vec3 w = axis / h;
  const vec3 e = perpendicular(w, g);
  const std::size_t where = g.pick(4);
  const double z = where == 0 ? 0.0 : where == 1 ? 1.0 : g.uniform();
  const vec3 p = k.base + z * axis + (k.base_radius + z * (k.apex_radius - k.base_radius)) * e;
  const vec3 across = glm::cross(w, e);
  const vec3 ruling = glm::normalize(axis + (k.apex_radius - k.base_radius) * e);
  vec3 d;
  switch (g.pick(3)) {
    case 0:
      d = across;
      break;
    case 1:
      d = ruling;
      break;
    default: {
      const double phi = 6.283185307179586 * g.uniform();
      d = std::cos(phi) * across + std::sin(phi) * ruling;
    }
  }
  if (g.coin()) d = -d;
  scene::ray r;
  r.dir = d;
  r.origin = g.coin() ? p : p - g.uniform(0.5, 2.0) * h * d;
  return r;
}

/// From a point on a surface (within rounding), in a random direction, tmin 0 (sometimes 1e-9).
inline scene::ray ray_on_surface(const adv_context& c, adv_rng& g) {
  scene::ray r;
  r.origin = adv_surface_point(*c.geo, g);
  r.dir = g.direction();
  if (g.pick(4) == 0) r.tmin = 1e-9 * c.geo->diagonal;
  return r;
}

/// From a point on one (or two, or three) candidate split planes: in the plane (a ±0 component
/// across it), aimed at an object, or in a random direction.
inline scene::ray ray_on_plane(const adv_context& c, adv_rng& g) {
  const adv_geometry& geo = *c.geo;
  scene::ray r;
  r.origin = g.in_box(adv_grown(geo, 0.05));
  const int a = static_cast<int>(g.pick(3));
  const std::size_t many = g.pick(4);
  for (int k = 0; k < 3; ++k) {
    const bool on = k == a || (many == 1 && k == (a + 1) % 3) || many == 2;
    if (on && !geo.planes[k].empty()) r.origin[k] = geo.planes[k][g.pick(geo.planes[k].size())];
  }
  switch (g.pick(3)) {
    case 0:
      r.dir = g.direction();
      r.dir[a] = g.zero();
      break;
    case 1:
      r.dir = adv_through(r.origin, geo.points[g.pick(geo.points.size())], g).dir;
      break;
    default:
      r.dir = g.direction();
      break;
  }
  return r;
}

/// From inside a sphere (its centre sometimes), a cone (on its axis or off it), or an object's
/// box.
inline scene::ray ray_inside(const adv_context& c, adv_rng& g) {
  const adv_geometry& geo = *c.geo;
  scene::ray r;
  r.dir = g.direction();
  const std::size_t ns = geo.spheres.size(), nc = geo.cones.size();
  const std::size_t k = g.pick(ns + nc + 1);
  if (k < ns) {
    const scene::sphere& s = geo.spheres[k];
    r.origin = g.pick(4) == 0 ? s.center : s.center + s.radius * g.uniform() * g.direction();
  } else if (k < ns + nc) {
    const scene::cone& q = geo.cones[k - ns];
    const double z = g.uniform();
    const vec3 e = perpendicular(glm::normalize(q.apex - q.base), g);
    const double rad = q.base_radius + z * (q.apex_radius - q.base_radius);
    r.origin = q.base + z * (q.apex - q.base) + (g.coin() ? 0.0 : g.uniform() * rad) * e;
  } else {
    r.origin = adv_surface_point(geo, g) + (1e-3 * geo.diagonal) * g.direction();
  }
  return r;
}

/// Aimed at a surface point (t about 1 there) with a very long interval: tmin down to -inf,
/// tmax up to +inf or the largest double.
inline scene::ray ray_long(const adv_context& c, adv_rng& g) {
  scene::ray r = adv_through(adv_origin(c, g), adv_surface_point(*c.geo, g), g);
  constexpr double big = std::numeric_limits<double>::max();
  const double lows[] = {0.0, -1e30, -1e300, -big, -scene::infinity};
  const double highs[] = {scene::infinity, big, 1e300, 1e30};
  r.tmin = lows[g.pick(5)];
  r.tmax = highs[g.pick(4)];
  if (g.pick(4) == 0) r.dir *= g.coin() ? 1e-6 : 1e6;
  return r;
}

/// Aimed at a surface point p with dir = p - origin, so the hit is at t ≈ 1, with an interval
/// around 1 from 1e-3 wide to empty: [1 - e, 1 + e], [1, 1], [1, next double], [1, 1 - e]
/// (tmax < tmin), [0, tiny].
inline scene::ray ray_short(const adv_context& c, adv_rng& g) {
  scene::ray r;
  r.origin = adv_origin(c, g);
  const vec3 p = adv_surface_point(*c.geo, g);
  r.dir = p - r.origin;
  if (!(glm::length(r.dir) > 0)) r.dir = g.direction();
  const double eps[] = {1e-3, 1e-9, 1e-15, 0.0};
  const double e = eps[g.pick(4)];
  switch (g.pick(5)) {
    case 0:
      r.tmin = 1 - e;
      r.tmax = 1 + e;
      break;
    case 1:
      r.tmin = r.tmax = 1;
      break;
    case 2:
      r.tmin = 1;
      r.tmax = std::nextafter(1.0, 2.0);
      break;
    case 3:
      r.tmin = 1;
      r.tmax = 1 - (e > 0 ? e : 1e-3);
      break;
    default:
      r.tmin = 0;
      r.tmax = 1e-300;
      break;
  }
  return r;
}

/// Huge coordinates: an origin 1e6 to 1e300 scene diagonals away aimed at an object, or a
/// direction of magnitude up to 1e300.
inline scene::ray ray_huge(const adv_context& c, adv_rng& g) {
  const adv_geometry& geo = *c.geo;
  const double scales[] = {1e6, 1e12, 1e15, 1e20, 1e100, 1e300};
  const double s = scales[g.pick(6)];
  const vec3 p = adv_surface_point(geo, g);
  scene::ray r;
  if (g.pick(3) == 0) {
    r.origin = adv_origin(c, g);
    r.dir = glm::normalize(p - r.origin) * (s > 1e300 / geo.diagonal ? 1e300 : s);
    if (!(glm::length(r.dir) > 0)) r.dir = vec3(s, 0, 0);
    return r;
  }
  const vec3 away = g.direction();
  // Far enough to be huge, near enough to stay finite.
  const double dist = std::fmin(s * geo.diagonal, 1e300);
  r.origin = p + dist * away;
  r.dir = g.coin() ? -away : p - r.origin;
  return r;
}

/// Tiny numbers: directions of magnitude 1e-150 down to subnormal, components as small as 1e-300
/// beside normal ones, origins displaced from a surface point by 1e-300.
inline scene::ray ray_tiny(const adv_context& c, adv_rng& g) {
  const adv_geometry& geo = *c.geo;
  const vec3 p = adv_surface_point(geo, g);
  scene::ray r = adv_through(adv_origin(c, g), p, g);
  switch (g.pick(4)) {
    case 0: {
      const double mags[] = {1e-150, 1e-300, 1e-310, 4.9406564584124654e-324};
      r.dir = glm::normalize(r.dir) * mags[g.pick(4)];
      if (r.dir == vec3(0)) r.dir = vec3(4.9406564584124654e-324, 0, 0);
      break;
    }
    case 1: {
      const int k = static_cast<int>(g.pick(3));
      r.dir = glm::normalize(r.dir);
      r.dir[k] = g.coin() ? 1e-300 : -1e-300;
      break;
    }
    case 2:
      r.origin = p + 1e-300 * g.direction();
      r.dir = g.direction();
      break;
    default:
      r.origin = vec3(g.coin() ? 1e-300 : -1e-300, g.zero(), 1e-310);
      r.dir = adv_through(r.origin, p, g).dir;
      break;
  }
  return r;
}

/// Not a valid query: a NaN or an infinity in the origin or direction, a zero direction (±0
/// components), or a NaN bound of the interval; otherwise an ordinary aimed ray.
inline scene::ray ray_invalid(const adv_context& c, adv_rng& g) {
  scene::ray r = adv_through(adv_origin(c, g), adv_surface_point(*c.geo, g), g);
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  const double bad[] = {nan, scene::infinity, -scene::infinity};
  const int k = static_cast<int>(g.pick(3));
  switch (g.pick(5)) {
    case 0:
      r.origin[k] = bad[g.pick(3)];
      break;
    case 1:
      r.dir[k] = bad[g.pick(3)];
      break;
    case 2:
      r.dir = vec3(g.zero(), g.zero(), g.zero());
      break;
    case 3:
      if (g.coin())
        r.tmin = nan;
      else
        r.tmax = nan;
      break;
    default:
      r.origin = vec3(bad[g.pick(3)], bad[g.pick(3)], bad[g.pick(3)]);
      r.dir = vec3(bad[g.pick(3)], g.zero(), bad[g.pick(3)]);
      break;
  }
  return r;
}

}  // namespace rayprobe::tp::detail
